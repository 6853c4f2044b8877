"""widgets.app: the simulator's ipywidgets view; every control drives the controller."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from uavirl_edu.widgets.app import SimulatorApp
from uavirl_edu.evaluation.budgets import Budget
from uavirl_edu.widgets.playback import figure_png

from .support import TINY_BUDGET, n_frames

TINY = Budget(**TINY_BUDGET)


@pytest.fixture(scope="module")
def app() -> SimulatorApp:
    return SimulatorApp(budget=TINY, random_state=0, speed=50.0)


# -- the view: every control drives the controller ------------------------------------------
def test_buttons_step_play_reset_and_replay(app):
    c = app.controller
    app.reset_button.click()
    app.step_button.click()
    assert len(c.trajectory) == 1
    app.play_button.click()
    assert c.done
    app.replay_button.click()
    assert n_frames(app.animation_html) == len(c.trajectory) + 1
    app.reset_button.click()
    assert len(c.trajectory) == 0


def test_dropdowns_and_checkboxes_change_the_controller(app):
    c = app.controller
    app.channel.value = "los"
    assert c.config.channel == "los"
    app.preset.value = "urban"
    assert c.config.preset == "urban"
    app.mobility.value = True
    assert c.config.ue_mobility
    app.mobility.value = False
    app.model.value = "reference-code"
    assert c.model == "reference-code"
    assert app.power.options[1] == ("60 mW", 1)  # the code's powers
    app.model.value = "paper"
    app.channel.value = "probabilistic"
    app.preset.value = "dense_urban"
    app.policy.value = "expert"
    assert c.policy_name == "expert" and c.is_cached("expert")
    app.policy.value = "shortest_path"
    assert c.policy_name == "shortest_path"


def test_sliders_change_start_cell_wind_speed_and_training_view(app):
    c = app.controller
    app.start_cell.value = 5
    assert c.start_cell == 5 and c.info["cell"] == 5
    app.start_cell.value = 0
    app.wind.value = 0.25
    assert c.wind == 0.25
    app.wind.value = 0.0
    app.speed.value = 10.0
    assert c.speed == 10.0
    app.live_training.value = False
    assert not c.live_training
    app.train_every.value = 50
    assert c.train_every == 50 and not c.live_training
    app.live_training.value = True
    assert c.live_training


def test_human_controls(app):
    c = app.controller
    app.policy.value = "human"
    assert not app.move.disabled
    app.move.value = "SE"
    app.power.value = 2
    assert (c.human.move, c.human.power_index) == (2, 2)
    app.step_button.click()
    assert c.trajectory.cells == [0, 5] and c.trajectory.power_indices == [0, 2]
    app.policy.value = "shortest_path"
    assert app.move.disabled


def test_view_draws_pngs_and_saves_a_screenshot(app, tmp_path):
    assert bytes(app.map_image.value).startswith(b"\x89PNG")
    assert bytes(app.training_image.value).startswith(b"\x89PNG")
    assert "throughput" in app.panel.value
    target = tmp_path / "figures" / "app.png"
    app.screenshot(target)
    assert target.read_bytes().startswith(b"\x89PNG")
    assert [p.name for p in target.parent.iterdir()] == ["app.png"]  # no temp file left
    assert figure_png(app.figure) == figure_png(app.figure)


def test_no_qt_no_tk_and_the_backend_is_left_alone():
    code = (
        "import sys, matplotlib\n"
        "before = matplotlib.get_backend()\n"
        "from uavirl_edu.evaluation.budgets import Budget\n"
        "from uavirl_edu.widgets.app import SimulatorApp\n"
        "app = SimulatorApp(budget=Budget(dqn_episodes=20, irl_max_iter=1))\n"
        "app.step_button.click(); app.replay_button.click(); app.policy.value = 'irl_dqn'\n"
        "bad = [m for m in sys.modules if m.split('.')[0].lower() in "
        "('pyqt5', 'pyqt6', 'pyside2', 'pyside6', 'tkinter', '_tkinter', 'ipympl') "
        "or 'backend_qt' in m or 'backend_tk' in m]\n"
        "assert not bad, bad\n"
        "assert matplotlib.get_backend() == before, (before, matplotlib.get_backend())\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)
    package = Path(__file__).resolve().parents[2] / "uavirl_edu" / "widgets"
    for source in package.glob("*.py"):
        assert "matplotlib.use(" not in source.read_text()
