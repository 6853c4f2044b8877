"""The ``app`` command without a browser: the Voila command line it builds, its arguments'
errors, the packaged notebook and template, and the real server's answers to foreign hosts and
origins, to page loads beyond its kernel limit and to odd paths (the page itself:
tests/test_browser.py)."""

from __future__ import annotations

import base64
import contextlib
import http.client
import json
import os
import re
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import pytest

import uavirl_edu
from uavirl_edu.cli import app_server, main as cli


class _FakeServer:
    """Stands in for the Voila process: records its command line, ends at once."""

    commands: list[list[str]] = []

    def __init__(self, argv: list[str], env: dict[str, str]) -> None:
        self.commands.append(list(argv))
        self.env = env
        self.returncode = 0

    def wait(self, timeout: float | None = None) -> int:
        return 0

    def poll(self) -> int:
        return 0


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


@pytest.fixture
def served(monkeypatch: pytest.MonkeyPatch) -> list[list[str]]:
    """Run ``main(["app", ...])`` against :class:`_FakeServer`; the command lines it started."""
    _FakeServer.commands = []
    monkeypatch.setattr(app_server, "_start", _FakeServer)
    return _FakeServer.commands


def _option(argv: list[str], name: str) -> list[str]:
    return [arg.split("=", 1)[1] for arg in argv if arg.startswith(f"--{name}=")]


def test_the_app_listens_on_localhost_only_by_default(served: list[list[str]]) -> None:
    port = _free_port()
    assert cli.main(["app", "--port", str(port), "--no-browser"]) == 0
    (argv,) = served
    assert argv[:3] == [sys.executable, "-m", "uavirl_edu.cli.app_server"]
    assert _option(argv, "Voila.ip") == ["127.0.0.1"]
    assert _option(argv, "Voila.port") == [str(port)]
    assert _option(argv, "Voila.port_retries") == ["0"]
    assert _option(argv, "Voila.open_browser") == ["False"]


def test_ip_changes_the_address(served: list[list[str]]) -> None:
    assert cli.main(["app", "--port", str(_free_port()), "--ip", "0.0.0.0"]) == 0
    (argv,) = served
    assert _option(argv, "Voila.ip") == ["0.0.0.0"]
    assert _option(argv, "Voila.open_browser") == ["True"]


def test_the_served_notebook_is_the_packaged_one(served: list[list[str]]) -> None:
    assert cli.main(["app", "--port", str(_free_port()), "--no-browser"]) == 0
    (argv,) = served
    positional = [arg for arg in argv[3:] if not arg.startswith("-")]
    packaged = resources.files("uavirl_edu") / "data" / "simulator_app.ipynb"
    assert positional == [str(packaged)] == [str(app_server.APP_NOTEBOOK)]
    assert Path(positional[0]).is_file()  # one notebook, not a folder (a folder serves a tree)
    assert Path(positional[0]).is_relative_to(Path(uavirl_edu.__file__).parent)
    cells = json.loads(Path(positional[0]).read_text())["cells"]
    code = "\n".join("".join(cell["source"]) for cell in cells if cell["cell_type"] == "code")
    assert "from uavirl_edu.widgets import SimulatorApp" in code
    assert "display(app)" in code and "SimulatorApp(" in code


def test_the_package_data_ships_the_notebook_and_the_template() -> None:
    import tomllib

    pyproject = Path(__file__).resolve().parents[2] / "pyproject.toml"
    globs = tomllib.loads(pyproject.read_text())["tool"]["setuptools"]["package-data"]
    package = Path(uavirl_edu.__file__).parent
    shipped = {path for pattern in globs["uavirl_edu"] for path in package.glob(pattern)}
    template = app_server.TEMPLATE_ROOT / "voila" / "templates" / app_server.TEMPLATE
    assert {app_server.APP_NOTEBOOK, template / "conf.json", template / "index.html.j2"} \
        <= shipped


def test_voila_finds_the_offline_template(monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("voila")
    from voila.paths import collect_template_paths

    env = app_server.voila_environment({"JUPYTER_PATH": "/elsewhere"})
    assert env["JUPYTER_PATH"].split(":") == [str(app_server.TEMPLATE_ROOT), "/elsewhere"]
    monkeypatch.setenv("JUPYTER_PATH", env["JUPYTER_PATH"])
    paths = collect_template_paths(["voila", "nbconvert"], app_server.TEMPLATE, prune=True)
    assert paths[0] == str(app_server.TEMPLATE_ROOT / "voila" / "templates" / app_server.TEMPLATE)
    assert any(Path(p).parts[-2:] == ("templates", "lab") for p in paths[1:])
    source = (Path(paths[0]) / "index.html.j2").read_text()
    assert "https://" in source  # the CDN links it strips, and nothing it adds
    assert "<link" not in source.replace("'<link rel=", "")


def test_the_voila_config_serves_that_notebook_only() -> None:
    """Voila itself parses the command line: one notebook, every file of its folder refused,
    the port asked for or none, no tracebacks, no sources, the kernel limits, no /logout."""
    pytest.importorskip("voila")
    from voila.app import Voila

    argv = app_server.voila_command(8866, "127.0.0.1")
    voila = Voila()
    voila.parse_command_line(argv[3:])
    assert voila.extra_args == [str(app_server.APP_NOTEBOOK)]
    config = voila.config
    assert config.Voila.ip == "127.0.0.1" and config.Voila.port == 8866
    assert config.Voila.port_retries == 0 and config.Voila.open_browser is False
    assert config.VoilaConfiguration.file_denylist == [".*"]
    assert config.VoilaConfiguration.template == app_server.TEMPLATE
    assert config.VoilaConfiguration.strip_sources is True
    assert config.VoilaConfiguration.show_tracebacks is False
    kernels = config.MappingKernelManager
    assert int(config.AppKernelManager.max_kernels) == app_server.MAX_KERNELS
    assert int(kernels.cull_idle_timeout) == app_server.IDLE_TIMEOUT_S
    assert 0 < int(kernels.cull_interval) <= app_server.IDLE_TIMEOUT_S
    assert config.IdentityProvider.logout_handler_class.endswith("Template404")
    assert issubclass(app_server._server_classes(), Voila)  # the server process's application


def test_importing_the_module_imports_no_voila() -> None:
    script = ("import sys, uavirl_edu.cli.app_server; "
              "print({'voila', 'jupyter_server'} & {*sys.modules})")
    assert subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          check=True, timeout=60).stdout.strip() == "set()"


def test_bad_kernel_limits_are_refused() -> None:
    for name, value in (("max_kernels", 0), ("max_kernels", 2.5), ("idle_timeout_s", True)):
        with pytest.raises(ValueError, match=f"{name} = {value!r} is invalid"):
            app_server.voila_command(8866, "127.0.0.1", **{name: value})


@pytest.mark.parametrize("port", ["0", "65536", "eighty", "-1"])
def test_a_bad_port_is_a_one_line_error(port: str) -> None:
    result = subprocess.run([sys.executable, "-m", "uavirl_edu", "app", "--port", port,
                             "--no-browser"], capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1
    assert "--port" in lines[0] and repr(port) in lines[0] and "1..65535" in lines[0]


def test_a_port_in_use_is_a_one_line_error(served: list[list[str]],
                                           capsys: pytest.CaptureFixture[str]) -> None:
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        assert cli.main(["app", "--port", str(port), "--no-browser"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"--port = {port} is invalid" in err[0]
    assert served == []  # nothing started


@pytest.mark.parametrize("ip", ["lab-network", "300.1.1.1", ""])
def test_a_bad_ip_is_a_one_line_error(ip: str, served: list[list[str]],
                                      capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["app", "--ip", ip, "--no-browser"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"--ip = {ip!r} is invalid" in err[0]
    assert served == []


def test_a_missing_voila_names_the_extra(served: list[list[str]],
                                         monkeypatch: pytest.MonkeyPatch,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    real = app_server.importlib.util.find_spec
    monkeypatch.setattr(app_server.importlib.util, "find_spec",
                        lambda name, *a: None if name == "voila" else real(name, *a))
    assert cli.main(["app", "--no-browser"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and ".[app]" in err
    assert served == []


def test_ctrl_c_stops_the_server_and_exits_0() -> None:
    """A stand-in server that ignores nothing: SIGINT to the process group ends both."""
    # Ctrl-C's handlers set explicitly: a shell that runs this suite in the background
    # starts it with SIGINT ignored, and children inherit that
    script = ("import signal, sys; from uavirl_edu.cli import app_server\n"
              "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
              "sys.exit(app_server.serve(int(sys.argv[1]), command=[sys.executable, '-c', "
              "'import signal, time; signal.signal(signal.SIGINT, signal.default_int_handler); "
              "time.sleep(60)']))")
    process = subprocess.Popen([sys.executable, "-c", script, str(_free_port())],
                               stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 30
        line = process.stderr.readline()  # "serving the simulator app at ..."
        assert "serving the simulator app at http://127.0.0.1:" in line
        time.sleep(0.5)
        os.killpg(process.pid, signal.SIGINT)
        _, err = process.communicate(timeout=max(1.0, deadline - time.monotonic()))
        assert process.returncode == 0
        assert "stopped the simulator app" in err
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()


@pytest.mark.parametrize("ip, hosts, allowed", [  # port 8866 served; ":" adds it to a name
    ("127.0.0.1", "127.0.0.1: localhost: LOCALHOST: [::1]:", True),
    ("localhost", "127.0.0.1: localhost:", True), ("::1", "[::1]: localhost:", True),
    ("192.168.1.5", "192.168.1.5:", True), ("0.0.0.0", f"10.0.0.7: {socket.gethostname()}:", True),
    ("127.0.0.1", "attacker.example: localhost.: evil@127.0.0.1: 127.0.0.1:1 127.0.0.1", False),
    ("192.168.1.5", "localhost: attacker.example:", False),
    ("0.0.0.0", "attacker.example: 10.0.0.7:80", False),
])
def test_the_host_and_origin_must_name_the_address_served(ip: str, hosts: str,
                                                          allowed: bool) -> None:
    for host in hosts.split():
        host = host + "8866" if host.endswith(":") else host
        assert app_server.host_allowed(host, ip, 8866) is allowed, host
        assert app_server.origin_allowed(f"http://{host}", ip, 8866) is allowed, host
    for origin in ("", "null", "https://127.0.0.1:8866", "http://127.0.0.1:8866/path"):
        assert not app_server.origin_allowed(origin, ip, 8866), origin


@pytest.mark.parametrize("ip, reach", [("0.0.0.0", "every network"), ("::", "every network"),
                                       ("192.168.1.5", "the network of 192.168.1.5"),
                                       ("127.0.0.1", None), ("localhost", None)])
def test_an_address_beyond_this_machine_warns(ip: str, reach: str | None, served: list,
                                              monkeypatch: pytest.MonkeyPatch,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setattr(app_server, "check_port_free", lambda ip, port: None)
    assert cli.main(["app", "--port", "8866", "--ip", ip, "--no-browser"]) == 0
    warnings = [line for line in capsys.readouterr().err.splitlines() if "warning" in line]
    assert len(warnings) == (reach is not None)
    for line in warnings:  # one line: the address, whom it reaches, the port, the safe default
        assert line.startswith(f"warning: --ip {ip} ") and reach in line
        assert "8866" in line and "127.0.0.1" in line


SERVER_WAIT_S, ZERO_KERNEL = 60.0, "00000000-0000-0000-0000-000000000000"


@dataclass
class _App:
    """The real server (Voila), in its own process group, killed at teardown."""
    process: subprocess.Popen
    port: int

    def request(self, path: str, host: str | None = None, origin: str | None = None,
                headers: dict[str, str] | None = None) -> tuple[int, str]:
        """GET ``path`` with these ``Host`` / ``Origin`` headers: (status, body)."""
        connection = http.client.HTTPConnection("127.0.0.1", self.port, timeout=SERVER_WAIT_S)
        headers = {"Host": host or f"127.0.0.1:{self.port}", "Origin": origin, **(headers or {})}
        try:
            connection.putrequest("GET", path, skip_host=True, skip_accept_encoding=True)
            for header in filter(lambda header: header[1] is not None, headers.items()):
                connection.putheader(*header)
            connection.endheaders()
            response = connection.getresponse()
            body = b"" if response.status == 101 else response.read()  # 101: an open websocket
            return response.status, body.decode(errors="replace")
        finally:
            connection.close()

    def websocket(self, kernel_id: str, host: str | None = None, origin: str | None = None) -> int:
        """The status of a websocket upgrade to the kernel's channels (101: accepted)."""
        key = base64.b64encode(os.urandom(16)).decode()
        return self.request(f"/api/kernels/{kernel_id}/channels?session_id=test", host, origin,
                            {"Upgrade": "websocket", "Connection": "Upgrade",
                             "Sec-WebSocket-Version": "13", "Sec-WebSocket-Key": key})[0]

    def kernels(self) -> int:
        """How many kernel processes the server runs."""
        psutil = pytest.importorskip("psutil")
        return sum(child.status() != psutil.STATUS_ZOMBIE
                   and "ipykernel_launcher" in child.cmdline()
                   for child in psutil.Process(self.process.pid).children())


def _start_app(folder: Path, **options: int) -> _App:
    pytest.importorskip("voila")
    port = _free_port()
    log = folder / f"app_server_{port}.log"
    with open(log, "wb") as handle:
        process = subprocess.Popen(app_server.voila_command(port, "127.0.0.1", **options),
                                   env=app_server.voila_environment(), stdout=handle,
                                   stderr=subprocess.STDOUT, start_new_session=True, cwd=folder)
    app, deadline = _App(process, port), time.monotonic() + SERVER_WAIT_S
    while time.monotonic() < deadline and process.poll() is None:
        try:
            if app.request("/voila/static/voila.js")[0] == 200:
                return app
        except OSError:
            time.sleep(0.2)
    _stop_app(app)
    pytest.fail(f"the server did not start ({process.returncode}): {log.read_text()[-3000:]}")


def _stop_app(app: _App) -> None:
    """SIGTERM the process group (Voila shuts its kernels down), then SIGKILL what is left."""
    for sig, wait_s in ((signal.SIGTERM, 15), (signal.SIGKILL, 0)):
        with contextlib.suppress(ProcessLookupError, PermissionError, subprocess.TimeoutExpired):
            os.killpg(app.process.pid, sig)
            app.process.wait(wait_s)


@pytest.fixture(scope="module")
def app(tmp_path_factory: pytest.TempPathFactory) -> Iterator[_App]:
    """The app's server, as ``app`` starts it, on a free localhost port."""
    yield (started := _start_app(tmp_path_factory.mktemp("app")))
    _stop_app(started)


@pytest.fixture(scope="module")
def page_kernel(app: _App) -> str:
    """The kernel of one page load (through the name ``localhost``)."""
    status, body = app.request("/", host=f"localhost:{app.port}")
    assert status == 200, body[-2000:]
    return re.search(r'"kernelId": *"([0-9a-f-]{36})"', body)[1]


def test_a_foreign_host_is_refused(app: _App) -> None:
    """DNS rebinding: a page of attacker.example renamed to this address sends its own name."""
    before = app.kernels()
    for host in ("attacker.example", f"attacker.example:{app.port}", "127.0.0.1:1"):
        for path in ("/", f"/api/kernels/{ZERO_KERNEL}", "/voila/files/x", "/login"):
            status, body = app.request(path, host=host)
            assert status == 403 and re.search("Forbidden|not the address served", body), body
            assert "https://" not in body  # the error page loads nothing from outside
    assert app.kernels() == before  # and none was started


def test_localhost_drives_the_kernel_a_foreign_origin_cannot(app: _App, page_kernel: str) -> None:
    for host in (f"127.0.0.1:{app.port}", f"localhost:{app.port}"):
        assert app.request(f"/api/kernels/{ZERO_KERNEL}", host=host)[0] == 404  # no such
        assert app.request(f"/api/kernels/{page_kernel}", host=host,
                           origin=f"http://{host}")[0] == 200
        assert app.websocket(page_kernel, host, f"http://{host}") == 101
    rebound = f"attacker.example:{app.port}"
    assert app.websocket(page_kernel, rebound, f"http://{rebound}") == 403
    for origin in (f"http://{rebound}", "http://localhost:1", "null"):
        assert app.websocket(page_kernel, origin=origin) == 403
        assert app.request(f"/api/kernels/{page_kernel}", origin=origin)[0] == 403


def test_logout_and_odd_template_paths_are_not_errors(app: _App) -> None:
    for path in ("/logout", "/voila/templates/lab/static/", "/voila/templates/",
                 "/voila/templates/lab", "/voila/templates/lab/x/y",
                 "/voila/templates/lab/static/../../../x", "/voila/templates/nope/static/a.js"):
        status, body = app.request(path)
        assert status in {403, 404}, (path, status)
        assert "https://" not in body
    assert app.request("/voila/templates/lab/static/voila.js")[0] == 200


def test_seven_page_loads_leave_at_most_three_kernels(app: _App, page_kernel: str) -> None:
    with ThreadPoolExecutor(7) as pool:
        answers = list(pool.map(lambda _: app.request("/"), range(7)))
    statuses = sorted(status for status, _ in answers)
    assert set(statuses) <= {200, 503} and statuses.count(200) <= app_server.MAX_KERNELS - 1
    assert 1 <= app.kernels() <= app_server.MAX_KERNELS
    assert all("already runs 3 kernels" in body for status, body in answers if status == 503)


def test_a_kernel_no_page_connects_to_is_shut_down(tmp_path: Path) -> None:
    app = _start_app(tmp_path, idle_timeout_s=4)  # more than a kernel takes to start
    try:
        assert app.request("/")[0] == 200 and app.kernels() == 1
        deadline = time.monotonic() + 30
        while app.kernels() and time.monotonic() < deadline:
            time.sleep(0.5)
        assert app.kernels() == 0
    finally:
        _stop_app(app)
