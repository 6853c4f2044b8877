"""The simulator as a standalone web page: ``python -m uavirl_edu app`` runs Voila on one notebook.

Voila executes :data:`APP_NOTEBOOK` (it displays :class:`uavirl_edu.widgets.SimulatorApp`) in a
fresh kernel per visitor and sends the page its widgets only, never its code. The command line
built by :func:`voila_command` pins down what the page can reach:

- the server listens on 127.0.0.1 unless ``ip`` says otherwise, so a lab network does not reach a
  student's kernel by accident;
- Voila serves a single notebook path (no directory tree, no ``/voila/render/<file>``, no
  contents API), its kernels accept widget messages only (Voila refuses ``execute_request``), and
  :data:`FILE_DENYLIST` refuses every file of the notebook's folder under ``/voila/files/``;
- the page loads nothing from outside localhost: :data:`TEMPLATE` is Voila's lab template without
  the Font Awesome stylesheets it links from a CDN (Voila's bundle carries the same CSS and fonts),
  found through ``JUPYTER_PATH`` (:func:`voila_environment`), and so do its error pages;
- no other web page can drive a kernel: a request to the page, the kernels' API and websocket or
  ``/voila/files/`` must name the address served in its ``Host`` header, and in its ``Origin``
  header when it has one (:func:`host_allowed`, :func:`origin_allowed`), else it gets 403, so a
  site that renames itself to this address (DNS rebinding) is refused. On a loopback address
  Jupyter Server's own check is on too (``allow_remote_access=False``, ``local_hostnames``).
  Voila's static files (its JavaScript, CSS and fonts) are served whatever the ``Host``;
- at most :data:`MAX_KERNELS` kernels run at once (a page load beyond that gets 503), and a
  kernel no page is connected to is shut down after :data:`IDLE_TIMEOUT_S` idle seconds (Jupyter
  Server's culling: ``MappingKernelManager.cull_idle_timeout``);
- ``/logout`` and malformed template paths answer 404, never 500.

Voila is the ``app`` extra (``pip install -e ".[app]"``). This module imports it only when it runs
as the server process (``python -m uavirl_edu.cli.app_server NOTEBOOK [Voila options]``, the command
:func:`voila_command` builds): :func:`main` runs Voila's application with the classes above.
"""

from __future__ import annotations

import importlib.util
import ipaddress
import os
import re
import socket
import subprocess
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path

__all__ = ["APP_NOTEBOOK", "TEMPLATE", "TEMPLATE_ROOT", "FILE_DENYLIST", "DEFAULT_IP",
           "DEFAULT_PORT", "MAX_KERNELS", "IDLE_TIMEOUT_S", "check_ip", "check_port_free",
           "host_allowed", "origin_allowed", "voila_command", "voila_environment", "serve",
           "main"]

_DATA = Path(__file__).resolve().parents[1] / "data"
APP_NOTEBOOK = _DATA / "simulator_app.ipynb"
"""The notebook the app serves: it displays ``SimulatorApp()`` (shipped as package data)."""
TEMPLATE_ROOT = _DATA / "jupyter"
"""A Jupyter data folder holding :data:`TEMPLATE` under ``voila/templates/``."""
TEMPLATE = "uavirl-offline"
"""Voila's lab template, minus its CDN stylesheets."""
FILE_DENYLIST = (".*",)
"""Regular expressions of the files Voila refuses under ``/voila/files/``: all of them."""
DEFAULT_IP = "127.0.0.1"
DEFAULT_PORT = 8866
"""Voila's usual port."""
STOP_TIMEOUT_S = 10.0
"""How long :func:`serve` waits for the server to stop before it kills it."""
MAX_KERNELS = 3
"""The most kernels (one per open page) the server runs at once."""
IDLE_TIMEOUT_S = 120
"""Seconds after which a kernel with no page connected, and idle, is shut down."""
CULL_INTERVAL_S = 30
"""How often the server looks for such kernels (at most; never less often than the timeout)."""
LOCAL_NAMES = frozenset({"localhost", "127.0.0.1", "::1"})
"""The names a loopback address is also reached by."""
_HOST = re.compile(r"(?P<name>[a-z0-9.-]+|\[[0-9a-f:.]+\])(?::(?P<port>[0-9]{1,5}))?")
_ORIGIN = re.compile(r"http://(?P<host>[^/?#@\\]+)")


def check_ip(ip: str) -> str:
    """``ip`` if it is an IP address literal or ``localhost``, else a ``ValueError`` naming it."""
    if ip != "localhost":
        try:
            ipaddress.ip_address(ip)
        except ValueError:
            raise ValueError(f"--ip = {ip!r} is invalid: expected an IP address such as "
                             f"{DEFAULT_IP} (this machine only) or 0.0.0.0 (every network), "
                             "or 'localhost'") from None
    return ip


def check_port_free(ip: str, port: int) -> str | None:
    """Why the server cannot listen on ``ip:port`` (a one-line message naming ``--port``), or
    None. Binds a socket and closes it at once."""
    family = socket.AF_INET6 if ":" in ip else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as probe:
        # as the server will: a port left in TIME_WAIT is free, one that something listens on
        # is not
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind((ip, port))
        except OSError as error:
            return (f"--port = {port} is invalid: cannot listen on {ip}:{port} "
                    f"({error.strerror}); expected a free port, e.g. --port {DEFAULT_PORT + 1}")
    return None


def _normal_name(name: str) -> str:
    """``name`` lower-cased, without IPv6 brackets, an IP address in its compressed form."""
    name = name.lower().removeprefix("[").removesuffix("]")
    try:
        return ipaddress.ip_address(name).compressed
    except ValueError:
        return name


def _is_ip(name: str) -> bool:
    """Whether ``name`` is an IP address literal."""
    try:
        ipaddress.ip_address(name)
    except ValueError:
        return False
    return True


def host_allowed(host: str, ip: str, port: int) -> bool:
    """Whether a request's ``Host`` header (``name[:port]``) names the server on ``ip:port``.

    Allowed: ``ip`` itself; for a loopback ``ip`` (or ``localhost``) also :data:`LOCAL_NAMES`;
    for every address (``0.0.0.0``, ``::``) any IP address and this machine's names. The port
    must be ``port`` (80 when the header has none). Any other name, as a page on another site
    sends after DNS rebinding, is refused.
    """
    match = _HOST.fullmatch(host.strip().lower())
    if match is None or int(match["port"] or 80) != port:
        return False
    name = _normal_name(match["name"])
    if ip == "localhost" or ipaddress.ip_address(ip).is_loopback:
        return name in LOCAL_NAMES or name == _normal_name(ip)
    if ipaddress.ip_address(ip).is_unspecified:
        return _is_ip(name) or name in {"localhost", socket.gethostname().lower(),
                                        socket.getfqdn().lower()}
    return name == _normal_name(ip)


def origin_allowed(origin: str, ip: str, port: int) -> bool:
    """Whether a request's ``Origin`` header is a page of the server on ``ip:port`` (``http://``
    and a host :func:`host_allowed` allows); ``null`` and other sites are refused."""
    match = _ORIGIN.fullmatch(origin.strip().lower())
    return match is not None and host_allowed(match["host"], ip, port)


def _check_positive(name: str, value: object) -> int:
    """``value`` if it is an integer >= 1, else a ``ValueError`` naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{name} = {value!r} is invalid: expected an integer >= 1")
    return value


def voila_command(port: int = DEFAULT_PORT, ip: str = DEFAULT_IP, *,
                  open_browser: bool = False, notebook: Path = APP_NOTEBOOK,
                  python: str = sys.executable, max_kernels: int = MAX_KERNELS,
                  idle_timeout_s: int = IDLE_TIMEOUT_S) -> list[str]:
    """The command line that serves ``notebook`` on ``ip:port`` with Voila, through :func:`main`
    (see the module docstring for what each option restricts): at most ``max_kernels`` kernels,
    one no page is connected to shut down after ``idle_timeout_s`` idle seconds."""
    _check_positive("max_kernels", max_kernels)
    _check_positive("idle_timeout_s", idle_timeout_s)
    return [
        python, "-m", "uavirl_edu.cli.app_server", str(notebook),
        f"--Voila.ip={ip}",
        f"--Voila.port={port}",
        "--Voila.port_retries=0",  # the port asked for, or an error: never another one
        f"--Voila.open_browser={open_browser}",
        f"--VoilaConfiguration.template={TEMPLATE}",
        "--VoilaConfiguration.theme=light",
        "--VoilaConfiguration.strip_sources=True",
        "--VoilaConfiguration.show_tracebacks=False",
        *(f"--VoilaConfiguration.file_denylist={pattern}" for pattern in FILE_DENYLIST),
        f"--AppKernelManager.max_kernels={max_kernels}",
        f"--MappingKernelManager.cull_idle_timeout={idle_timeout_s}",
        f"--MappingKernelManager.cull_interval={min(CULL_INTERVAL_S, idle_timeout_s)}",
        "--MappingKernelManager.cull_connected=False",
        "--MappingKernelManager.cull_busy=False",
        "--IdentityProvider.logout_handler_class=jupyter_server.base.handlers.Template404",
    ]


def voila_environment(base: Mapping[str, str] | None = None) -> dict[str, str]:
    """``base`` (default: this process's environment) with :data:`TEMPLATE_ROOT` first on
    ``JUPYTER_PATH``, where Voila looks for :data:`TEMPLATE`."""
    env = dict(os.environ if base is None else base)
    env["JUPYTER_PATH"] = os.pathsep.join(
        [str(TEMPLATE_ROOT), *filter(None, env.get("JUPYTER_PATH", "").split(os.pathsep))])
    return env


def _stop(process: subprocess.Popen, grace_s: float = 0.0) -> None:
    """Stop the server: let it end by itself for ``grace_s`` seconds, then SIGTERM (Voila shuts
    its kernels down), then SIGKILL if it is still up after :data:`STOP_TIMEOUT_S`."""
    for signal_name in (None, "terminate", "kill"):
        if process.poll() is not None:
            return
        if signal_name is not None:
            getattr(process, signal_name)()
        try:
            process.wait(grace_s if signal_name is None else STOP_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            pass
    process.wait()


def _start(argv: Sequence[str], env: Mapping[str, str]) -> subprocess.Popen:
    """Start the server process (in this process group: Ctrl-C in the terminal reaches it)."""
    return subprocess.Popen(list(argv), env=dict(env))


def _exposure_warning(ip: str, port: int) -> str | None:
    """One line naming the risk when ``ip`` is not a loopback address, else None."""
    if ip == "localhost" or ipaddress.ip_address(ip).is_loopback:
        return None
    reach = ("every network this machine is on" if ipaddress.ip_address(ip).is_unspecified
             else f"the network of {ip}")
    return (f"warning: --ip {ip} serves the app to {reach}: anyone who can reach port {port} "
            "can open it and drive its Python kernels, with no password (--ip 127.0.0.1, the "
            "default, serves this machine only)")


def serve(port: int = DEFAULT_PORT, ip: str = DEFAULT_IP, *, open_browser: bool = True,
          command: Sequence[str] | None = None) -> int:
    """Serve the app until Ctrl-C (returns 0) or until the server fails (returns its status).

    Raises ``ValueError`` for a bad ``ip`` or a port in use, and ``RuntimeError`` when Voila is
    not installed, before anything starts. SIGTERM (``SystemExit`` via
    :func:`uavirl_edu._internal.atomic_files.exit_on_sigterm`) stops the server too.
    """
    check_ip(ip)
    if importlib.util.find_spec("voila") is None:
        raise RuntimeError('the app needs Voila, which is not installed: pip install -e ".[app]" '
                           "(or pip install 'uavirl_edu[app]')")
    problem = check_port_free(ip, port)
    if problem is not None:
        raise ValueError(problem)
    argv = list(command) if command is not None else voila_command(port, ip,
                                                                   open_browser=open_browser)
    host = f"[{ip}]" if ":" in ip else ip
    warning = _exposure_warning(ip, port)
    if warning is not None:
        print(warning, file=sys.stderr, flush=True)
    process: subprocess.Popen | None = None
    try:
        process = _start(argv, voila_environment())
        print(f"serving the simulator app at http://{host}:{port}/ (Ctrl-C stops it)",
              file=sys.stderr, flush=True)
        return process.wait()
    except KeyboardInterrupt:  # the terminal sent SIGINT to the server too: it is stopping
        if process is not None:
            _stop(process, grace_s=STOP_TIMEOUT_S)
        print("stopped the simulator app", file=sys.stderr)
        return 0
    finally:
        if process is not None:
            _stop(process)


def _server_classes() -> type:
    """Voila's application with the checks of the module docstring (imports Voila)."""
    from jupyter_server import DEFAULT_STATIC_FILES_PATH
    from jupyter_server.services.kernels.kernelmanager import AsyncMappingKernelManager
    from tornado import web
    from traitlets import Integer
    from voila.app import Voila
    from voila.static_file_handler import TemplateStaticFileHandler
    from voila.voila_identity_provider import VoilaIdentityProvider

    class AppIdentityProvider(VoilaIdentityProvider):
        """Refuses (403) a request whose ``Host`` or ``Origin`` is not the address served."""

        def get_user(self, handler: web.RequestHandler) -> object:
            app, request = self.parent, handler.request
            origin = request.headers.get("Origin")
            if not host_allowed(request.host, app.ip, app.port):
                header, value = "Host", request.host
            elif origin is not None and not origin_allowed(origin, app.ip, app.port):
                header, value = "Origin", origin
            else:
                return super().get_user(handler)
            self.log.warning("refused %s %s: %s %r is not the address served",
                             request.method, request.path, header, value)
            handler.current_user = None  # no user: Jupyter's error page asks for one
            raise web.HTTPError(403, f"the {header} header is not the address served")

    class AppKernelManager(AsyncMappingKernelManager):
        """Jupyter Server's kernel manager, refusing (503) a kernel beyond ``max_kernels``."""

        max_kernels = Integer(MAX_KERNELS, min=1, config=True,
                              help="The most kernels running (or starting) at once.")
        _starting = 0

        async def start_kernel(self, *args: object, **kwargs: object) -> str:
            if len(self) + self._starting >= self.max_kernels:
                raise web.HTTPError(
                    503, "the app already runs %d kernels, its limit: close one of its pages, "
                    "or wait up to %d s for an abandoned one to be shut down",
                    self.max_kernels, self.cull_idle_timeout + self.cull_interval)
            self._starting += 1
            try:
                return await super().start_kernel(*args, **kwargs)
            finally:
                self._starting -= 1

    class AppTemplateStaticFileHandler(TemplateStaticFileHandler):
        """Voila's template files, a path not of the form ``<template>/static/<file>`` a 404."""

        def parse_url_path(self, url_path: str) -> str:
            parts = url_path.split("/", 2)
            if len(parts) != 3 or parts[1] != "static" or not parts[2]:
                raise web.HTTPError(404)
            return super().parse_url_path(url_path)

        @classmethod
        def get_absolute_path(cls, root: str, path: str) -> str:
            parts = os.path.normpath(path).split(os.path.sep, 2)
            if len(parts) != 3 or parts[1] != "static":
                raise web.HTTPError(404)
            return super().get_absolute_path(root, path)

    class AppVoila(Voila):
        """Voila with the classes above, and Jupyter Server's own Host check on loopback."""

        def init_settings(self) -> dict:
            self.identity_provider_class = AppIdentityProvider
            self.voila_configuration.multi_kernel_manager_class = AppKernelManager
            loopback = self.ip == "localhost" or ipaddress.ip_address(self.ip).is_loopback
            # applied once the Tornado application exists: static_path only lets Jupyter's
            # error pages render (it adds no route)
            self.tornado_settings = {**self.tornado_settings,
                                     "allow_remote_access": not loopback,
                                     "local_hostnames": ["localhost"],
                                     "static_path": DEFAULT_STATIC_FILES_PATH}
            return super().init_settings()

        def init_handlers(self) -> list:
            return [(route[0], AppTemplateStaticFileHandler, *route[2:])
                    if route[1] is TemplateStaticFileHandler else route
                    for route in super().init_handlers()]

    return AppVoila


def main(argv: Sequence[str] | None = None) -> None:
    """The server process: Voila's application (with :func:`_server_classes`' checks) on
    ``argv`` (default: this process's arguments), until it stops."""
    _server_classes().launch_instance(list(sys.argv[1:] if argv is None else argv))


if __name__ == "__main__":
    main()
