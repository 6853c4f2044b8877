"""The ``app`` command without a browser: the Voila command line it builds, its arguments'
errors, the packaged notebook and template (the page itself: tests/test_browser.py)."""

from __future__ import annotations

import json
import socket
import subprocess
import sys
from importlib import resources
from pathlib import Path

import pytest

import uavirl_edu
from uavirl_edu import app_server, cli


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
    assert argv[:3] == [sys.executable, "-m", "voila"]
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

    pyproject = Path(__file__).resolve().parents[1] / "pyproject.toml"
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
    the port asked for or none, no tracebacks, no sources."""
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
    import os
    import signal
    import time

    # Ctrl-C's handlers set explicitly: a shell that runs this suite in the background
    # starts it with SIGINT ignored, and children inherit that
    script = ("import signal, sys; from uavirl_edu import app_server\n"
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
