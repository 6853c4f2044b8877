"""End to end in headless Chromium (Playwright): the app page that ``python -m uavirl_edu app``
serves, and the app inside JupyterLab.

Chromium is Debian's (``/usr/bin/chromium``, or ``UAVIRL_CHROMIUM``), driven through Playwright's
``executable_path``; ``pytest -m "not browser"`` deselects these tests. Every server runs in its
own process group, killed at teardown; every wait is bounded (at most :data:`WAIT_MS`).
Screenshots go to ``UAVIRL_TEST_OUTPUT`` (default: pytest's temp folder, ``browser/``); the app's
screenshot replaces ``figures/app_screenshot.png`` when its pixels change.
"""

from __future__ import annotations

import io
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from urllib.parse import urlparse

import numpy as np
import pytest

pytestmark = pytest.mark.browser

ROOT = Path(__file__).resolve().parents[1]
WAIT_MS = 60_000
"""The longest any single wait of these tests lasts."""
LOCAL_HOSTS = {"127.0.0.1", "localhost"}
README_SCREENSHOT = ROOT / "figures" / "app_screenshot.png"


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _wait_http(url: str, process: subprocess.Popen, log: Path) -> float:
    """Poll ``url`` until it answers (returns the seconds it took); fail after WAIT_MS or if
    ``process`` ends."""
    start = time.monotonic()
    while time.monotonic() - start < WAIT_MS / 1000:
        if process.poll() is not None:
            pytest.fail(f"the server ended with status {process.returncode}:\n"
                        f"{log.read_text()[-3000:]}")
        try:
            with urllib.request.urlopen(url, timeout=5):
                return time.monotonic() - start
        except (urllib.error.URLError, OSError):
            time.sleep(0.2)
    pytest.fail(f"{url} did not answer within {WAIT_MS / 1000:.0f} s:\n{log.read_text()[-3000:]}")


def _stop_group(process: subprocess.Popen) -> None:
    """SIGTERM the process group, SIGKILL it if still up after 15 s."""
    for sig, wait_s in ((signal.SIGTERM, 15), (signal.SIGKILL, 15)):
        if process.poll() is not None:
            break
        try:
            os.killpg(process.pid, sig)
        except ProcessLookupError:
            break
        try:
            process.wait(wait_s)
        except subprocess.TimeoutExpired:
            pass
    try:  # the kernels, should any outlive their server
        os.killpg(process.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


@pytest.fixture(scope="module")
def out_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Where the screenshots and server logs go."""
    chosen = os.environ.get("UAVIRL_TEST_OUTPUT")
    folder = Path(chosen) / "browser" if chosen else tmp_path_factory.mktemp("browser")
    folder.mkdir(parents=True, exist_ok=True)
    return folder


@pytest.fixture(scope="module")
def browser() -> Iterator[object]:
    """Headless Debian Chromium through Playwright."""
    chromium = os.environ.get("UAVIRL_CHROMIUM", "/usr/bin/chromium")
    if not Path(chromium).is_file():
        pytest.fail(f"no Chromium at {chromium}: apt-get install chromium (or set "
                    "UAVIRL_CHROMIUM), or deselect these tests with -m 'not browser'")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=chromium, headless=True,
                                              args=["--no-sandbox"], timeout=WAIT_MS)
        try:
            yield launched
        finally:
            launched.close()


@pytest.fixture(scope="module")
def app_url(out_dir: Path) -> Iterator[str]:
    """``python -m uavirl_edu app`` on a free localhost port; its URL."""
    port = _free_port()
    log = out_dir / "app_server.log"
    with open(log, "wb") as handle:
        start = time.monotonic()
        process = subprocess.Popen(
            [sys.executable, "-m", "uavirl_edu", "app", "--port", str(port), "--no-browser"],
            stdout=handle, stderr=subprocess.STDOUT, start_new_session=True, cwd=out_dir)
        try:
            _wait_http(f"http://127.0.0.1:{port}/voila/static/voila.js", process, log)
            print(f"app server up in {time.monotonic() - start:.1f} s")
            yield f"http://127.0.0.1:{port}/"
        finally:
            _stop_group(process)


class PageLog:
    """Every request, websocket and console error of a page."""

    def __init__(self, page: object) -> None:
        self.urls: list[str] = []
        self.errors: list[str] = []
        page.on("request", lambda request: self.urls.append(request.url))
        page.on("websocket", lambda socket_: self.urls.append(socket_.url))
        page.on("console", lambda message: message.type == "error"
                and self.errors.append(message.text))
        page.on("pageerror", lambda error: self.errors.append(str(error)))

    def foreign(self) -> list[str]:
        """The URLs that left localhost (``data:`` URLs stay in the page; a ``blob:`` URL
        carries its origin)."""
        bad = []
        for url in self.urls:
            parsed = urlparse(url)
            if parsed.scheme == "data":
                continue
            if parsed.scheme == "blob":
                parsed = urlparse(url[len("blob:"):])
            if parsed.scheme not in {"http", "https", "ws", "wss"} \
                    or parsed.hostname not in LOCAL_HOSTS:
                bad.append(url)
        return bad


def _open_app(browser: object, url: str) -> tuple[object, object, PageLog]:
    context = browser.new_context(viewport={"width": 1500, "height": 1000})
    context.set_default_timeout(WAIT_MS)
    page = context.new_page()
    log = PageLog(page)
    page.goto(url, wait_until="domcontentloaded", timeout=WAIT_MS)
    page.locator("img.widget-image").first.wait_for(state="visible", timeout=WAIT_MS)
    return context, page, log


def _panel(page: object, row: str) -> str:
    """The value of one row of the live panel (``step``, ``cell``, ``power``...)."""
    return page.locator(f"xpath=//td[normalize-space()='{row}']/following-sibling::td[1]") \
        .first.inner_text(timeout=WAIT_MS).strip()


def _button(page: object, name: str) -> object:
    """The button labelled ``name`` (its icon aside)."""
    return page.locator("button").filter(has_text=re.compile(rf"^\s*{re.escape(name)}\s*$"))


def _map_png(page: object) -> bytes:
    return page.locator("img.widget-image").first.screenshot(timeout=WAIT_MS)


def _pixels(png: bytes) -> np.ndarray:
    from matplotlib.image import imread

    return imread(io.BytesIO(png), format="png")


def _dropdown(page: object, label: str) -> object:
    return page.locator(".widget-dropdown", has=page.locator(f"label:text-is('{label}')")) \
        .locator("select")


def _wait_for(predicate, what: str) -> None:
    deadline = time.monotonic() + WAIT_MS / 1000
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.2)
    pytest.fail(f"{what} within {WAIT_MS / 1000:.0f} s")


def _replace_readme_screenshot(png: bytes) -> bool:
    """Write ``png`` over the README's picture if its pixels differ; True if it did."""
    from uavirl_edu._internal.atomic_files import atomic_write

    if README_SCREENSHOT.is_file():
        old = _pixels(README_SCREENSHOT.read_bytes())
        new = _pixels(png)
        if old.shape == new.shape and np.array_equal(old, new):
            return False
    atomic_write(README_SCREENSHOT, lambda handle: handle.write(png))
    return True


def test_the_app_page_loads_offline_and_shows_the_map(browser: object, app_url: str,
                                                      out_dir: Path) -> None:
    from uavirl_edu.widgets import SimulatorController

    context, page, log = _open_app(browser, app_url)
    try:
        html = page.content()  # the code stays hidden
        assert "SimulatorApp(" not in html and "import" not in page.inner_text("body")
        assert page.locator(".jp-CodeMirrorEditor, .jp-InputPrompt").count() == 0
        for label in ("policy", "channel", "preset", "model", "power"):
            assert _dropdown(page, label).count() == 1, label
        for name in ("reset", "step", "play", "replay as animation", "N", "NE", "S"):
            assert _button(page, name).count() >= 1, name
        assert page.locator(".widget-slider").count() >= 4  # start cell, wind, speed, every N
        assert _panel(page, "step") == "0 of 8"
        size = page.locator("img.widget-image").first.bounding_box()
        assert size is not None and size["width"] > 300 and size["height"] > 200

        # the README's picture: the shortest path flown to its end
        expected = SimulatorController(random_state=0)
        expected.play()
        _button(page, "play").click()
        final = f"{expected.info['hops']} of {expected.config.hop_limit}"
        _wait_for(lambda: _panel(page, "step") == final, f"the step counter did not reach {final}")
        assert _panel(page, "cell") == str(expected.info["cell"])
        page.wait_for_timeout(500)  # the last redraw
        app = page.locator(".widget-vbox").first
        shot = app.screenshot(timeout=WAIT_MS)
        (out_dir / "app.png").write_bytes(shot)
        page.screenshot(path=str(out_dir / "app_page.png"), full_page=True, timeout=WAIT_MS)
        changed = _replace_readme_screenshot(shot)
        print(f"README screenshot {'replaced' if changed else 'unchanged'}")
        assert log.errors == []
        assert log.foreign() == []
        assert any(url.startswith(app_url) for url in log.urls)
    finally:
        context.close()


def test_the_controls_change_the_map_and_the_step_counter(browser: object, app_url: str,
                                                          out_dir: Path) -> None:
    from uavirl_edu.sim.world import MOVE_NAMES
    from uavirl_edu.widgets import SimulatorController

    context, page, log = _open_app(browser, app_url)
    try:
        before = _map_png(page)
        assert _panel(page, "step") == "0 of 8"
        _button(page, "step").click()
        _wait_for(lambda: _panel(page, "step") == "1 of 8", "the step counter did not move")
        _wait_for(lambda: _map_png(page) != before, "the map did not change after a step")
        after_step = _map_png(page)

        # the policy control: a human pilot, a fresh episode
        _dropdown(page, "policy").select_option("human")
        _wait_for(lambda: _panel(page, "policy") == "human", "the policy did not change")
        assert _panel(page, "step") == "0 of 8"
        _wait_for(lambda: _map_png(page) != after_step, "the map did not show the new policy")

        # the power control and a move button, then a step: the UAV flies that move and power
        power = _dropdown(page, "power")
        _wait_for(lambda: power.is_enabled(), "the power control stayed disabled")
        options = [text.replace("\xa0", " ").strip()
                   for text in power.locator("option").all_inner_texts()]
        power.select_option(label=options[3])
        start = _panel(page, "cell")
        model = SimulatorController(random_state=0)
        model.step()
        model.set_policy("human")
        for move in MOVE_NAMES:  # the first move that leaves the start cell
            trial = SimulatorController(random_state=0)
            trial.step()
            trial.set_policy("human")
            trial.set_human(move, 3)
            trial.step()
            if str(trial.info["cell"]) != start:
                break
        _button(page, move).click()
        before_move = _map_png(page)
        _button(page, "step").click()
        _wait_for(lambda: _panel(page, "step") == "1 of 8", "the human step did not count")
        assert _panel(page, "cell") == str(trial.info["cell"]) != start
        assert _panel(page, "power") == options[3] == f"{trial.info['power_mw']:.0f} mW"
        _wait_for(lambda: _map_png(page) != before_move, "the map did not show the move")
        page.screenshot(path=str(out_dir / "app_controls.png"), full_page=True,
                        timeout=WAIT_MS)
        assert log.errors == []
        assert log.foreign() == []
    finally:
        context.close()


def test_other_paths_serve_no_file(app_url: str) -> None:
    """Only the app's notebook is served: no tree, no contents API, no other file."""
    for path in ("voila/render/simulator_app.ipynb", "voila/tree", "api/contents",
                 "voila/files/simulator_app.ipynb", "voila/files/ues_reference_code.csv",
                 "voila/files/../app_server.py", "tree"):
        try:
            with urllib.request.urlopen(app_url + path, timeout=30) as response:
                body = response.read().decode(errors="replace")
        except urllib.error.HTTPError as error:
            assert error.code in {403, 404}, (path, error.code)
            continue
        assert "import" not in body and "SimulatorApp" not in body, path


@pytest.fixture
def lab(tmp_path: Path, out_dir: Path) -> Iterator[str]:
    """JupyterLab on a free localhost port over a temp copy of ``notebooks/``'s chapter 00, its
    application exposed to the page as ``window.jupyterapp``; the notebook's URL (with its
    token)."""
    notebooks = tmp_path / "notebooks"
    notebooks.mkdir()
    shutil.copy(ROOT / "notebooks" / "00_overview.ipynb", notebooks)
    port, token = _free_port(), "uavirl-browser-test"
    env = dict(os.environ, JUPYTER_CONFIG_DIR=str(tmp_path / "config"),
               JUPYTER_RUNTIME_DIR=str(tmp_path / "runtime"))
    log = out_dir / "jupyterlab.log"
    with open(log, "wb") as handle:
        process = subprocess.Popen(
            [sys.executable, "-m", "jupyterlab", "--no-browser", f"--port={port}",
             "--ServerApp.ip=127.0.0.1", f"--IdentityProvider.token={token}",
             f"--ServerApp.root_dir={notebooks}", "--ServerApp.port_retries=0",
             f"--LabApp.workspaces_dir={tmp_path / 'workspaces'}",
             f"--LabApp.user_settings_dir={tmp_path / 'settings'}",
             "--LabApp.expose_app_in_browser=True",  # window.jupyterapp: its command registry
             *(["--allow-root"] if os.geteuid() == 0 else [])],
            stdout=handle, stderr=subprocess.STDOUT, start_new_session=True, env=env,
            cwd=notebooks)
        try:
            _wait_http(f"http://127.0.0.1:{port}/api/status?token={token}", process, log)
            yield f"http://127.0.0.1:{port}/lab/tree/00_overview.ipynb?token={token}"
        finally:
            _stop_group(process)


NOTEBOOK_READY = """(path) => {
    const app = window.jupyterapp;
    if (app === undefined) {
        return "JupyterLab's application (window.jupyterapp) not found";
    }
    if (app.commands === undefined || !app.commands.hasCommand("notebook:run-all-cells")) {
        return "JupyterLab's command registry has no notebook:run-all-cells";
    }
    const panel = app.shell.currentWidget;
    if (!panel || !panel.context || panel.context.path !== path) {
        return `the current widget is not the notebook ${path}`;
    }
    const kernel = panel.sessionContext && panel.sessionContext.session
        && panel.sessionContext.session.kernel;
    if (!kernel) {
        return "the notebook has no kernel yet";
    }
    return kernel.status === "idle" ? "ready" : `the kernel is ${kernel.status}`;
}"""
"""A JavaScript function of a notebook's path: ``"ready"`` once JupyterLab's application, its
command registry, that notebook as the current widget and its idle kernel are all there, else
what is missing. It reads only JupyterLab's public objects (``JupyterFrontEnd.commands``,
``shell.currentWidget``, ``NotebookPanel.sessionContext``), no label of the page."""


def _wait_for_lab_state(page: object, script: str, wanted: str, argument: object) -> None:
    """Poll ``script(argument)`` in the page until it returns ``wanted``; fail with the last
    answer (what was missing) after WAIT_MS."""
    deadline = time.monotonic() + WAIT_MS / 1000
    answer = "the page did not answer"
    while time.monotonic() < deadline:
        try:
            answer = page.evaluate(script, argument)
        except Exception as error:  # the page navigating or not yet scripted
            answer = f"the page could not run the check: {error}"
        if answer == wanted:
            return
        time.sleep(0.25)
    pytest.fail(f"JupyterLab was not ready within {WAIT_MS / 1000:.0f} s: {answer}")


def _run_lab_command(page: object, command: str) -> None:
    """Start one of JupyterLab's commands by its id through the application's command registry
    (what its menus and shortcuts call), without waiting for it to finish; its rejection, if
    any, is kept in ``window.uavirlCommandErrors`` for :func:`_lab_command_errors`."""
    page.evaluate("""(command) => {
        window.uavirlCommandErrors = window.uavirlCommandErrors || [];
        window.jupyterapp.commands.execute(command).catch(
            (error) => window.uavirlCommandErrors.push(`${command}: ${error}`));
    }""", command)


def _lab_command_errors(page: object) -> list[str]:
    """The rejections of the commands that :func:`_run_lab_command` started."""
    return page.evaluate("() => window.uavirlCommandErrors || []")


def test_jupyterlab_renders_the_app_as_widgets(browser: object, lab: str, out_dir: Path) -> None:
    from playwright.sync_api import TimeoutError as PlaywrightTimeoutError

    stored = (ROOT / "notebooks" / "00_overview.ipynb").read_bytes()
    context = browser.new_context(viewport={"width": 1500, "height": 1000})
    context.set_default_timeout(WAIT_MS)
    page = context.new_page()
    log = PageLog(page)
    try:
        page.goto(lab, wait_until="domcontentloaded", timeout=WAIT_MS)
        _wait_for_lab_state(page, NOTEBOOK_READY, "ready", "00_overview.ipynb")
        _run_lab_command(page, "notebook:run-all-cells")
        widget = page.locator(".jp-OutputArea-output .widget-button", has_text="step")
        try:
            page.locator(".jp-InputPrompt", has_text=re.compile(r"\[(\*|\d+)\]")).first \
                .wait_for(state="attached", timeout=WAIT_MS)  # it runs
            widget.first.wait_for(state="attached", timeout=WAIT_MS)
        except PlaywrightTimeoutError:
            pytest.fail("notebook:run-all-cells did not show the app's widgets within "
                        f"{WAIT_MS / 1000:.0f} s; the command's errors: "
                        f"{_lab_command_errors(page) or 'none'}")
        finally:  # also when it fails: what the page showed
            page.screenshot(path=str(out_dir / "jupyterlab.png"), timeout=WAIT_MS)
        assert _lab_command_errors(page) == []
        app_output = page.locator(".jp-OutputArea-output",
                                  has=page.locator(".widget-button", has_text="step"))
        assert app_output.locator("img.widget-image").count() >= 2  # the map, the training view
        assert app_output.locator(".widget-dropdown select").count() >= 5
        app_output.first.scroll_into_view_if_needed()
        page.screenshot(path=str(out_dir / "jupyterlab.png"), timeout=WAIT_MS)
        outputs = page.locator(".jp-OutputArea-output").all_inner_texts()
        assert not any(re.search(r"\bVBox\(", text) for text in outputs)
        assert not any("Error displaying widget" in text for text in outputs)
        assert "jupyter-widgets" in (app_output.first.inner_html() or "")
        assert log.foreign() == []
    finally:
        context.close()
    assert (ROOT / "notebooks" / "00_overview.ipynb").read_bytes() == stored
