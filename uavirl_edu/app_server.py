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
  found through ``JUPYTER_PATH`` (:func:`voila_environment`).

Voila is the ``app`` extra (``pip install -e ".[app]"``); it is imported by the server process
only, never by this module.
"""

from __future__ import annotations

import importlib.util
import ipaddress
import os
import socket
import subprocess
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path

__all__ = ["APP_NOTEBOOK", "TEMPLATE", "TEMPLATE_ROOT", "FILE_DENYLIST", "DEFAULT_IP",
           "DEFAULT_PORT", "check_ip", "check_port_free", "voila_command", "voila_environment",
           "serve"]

_DATA = Path(__file__).resolve().parent / "data"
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


def voila_command(port: int = DEFAULT_PORT, ip: str = DEFAULT_IP, *,
                  open_browser: bool = False, notebook: Path = APP_NOTEBOOK,
                  python: str = sys.executable) -> list[str]:
    """The command line that serves ``notebook`` on ``ip:port`` with Voila (see the module
    docstring for what each option restricts)."""
    return [
        python, "-m", "voila", str(notebook),
        f"--Voila.ip={ip}",
        f"--Voila.port={port}",
        "--Voila.port_retries=0",  # the port asked for, or an error: never another one
        f"--Voila.open_browser={open_browser}",
        f"--VoilaConfiguration.template={TEMPLATE}",
        "--VoilaConfiguration.theme=light",
        "--VoilaConfiguration.strip_sources=True",
        "--VoilaConfiguration.show_tracebacks=False",
        *(f"--VoilaConfiguration.file_denylist={pattern}" for pattern in FILE_DENYLIST),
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


def serve(port: int = DEFAULT_PORT, ip: str = DEFAULT_IP, *, open_browser: bool = True,
          command: Sequence[str] | None = None) -> int:
    """Serve the app until Ctrl-C (returns 0) or until the server fails (returns its status).

    Raises ``ValueError`` for a bad ``ip`` or a port in use, and ``RuntimeError`` when Voila is
    not installed, before anything starts. SIGTERM (``SystemExit`` via
    :func:`uavirl_edu.atomic_files.exit_on_sigterm`) stops the server too.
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
