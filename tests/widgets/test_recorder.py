"""The fly-it-yourself recorder: its controller, and the view driven by Button.click()."""

from __future__ import annotations

import numpy as np
import pytest

from uavirl_edu import SimConfig, UAVEnv, encode_action, load_trajectories, rollout
from uavirl_edu.widgets.recorder import (AUTO_POWER, DemonstrationRecorder, RecorderApp,
                                         suggested_power_mw)


@pytest.fixture
def recorder(env) -> DemonstrationRecorder:
    return DemonstrationRecorder(env)


# -- the hint -------------------------------------------------------------------------------
def test_suggested_power_formula():
    powers = (50.0, 80.0, 110.0, 140.0, 170.0, 200.0)
    assert suggested_power_mw(4, [4, 29, 10], powers) == 200.0  # sparsest: full range
    assert suggested_power_mw(29, [4, 29, 10], powers) == 50.0  # densest: minimum
    assert suggested_power_mw(10, [4, 29, 10], powers) == pytest.approx(50 + 19 / 25 * 150)
    assert suggested_power_mw(7, [7, 7], powers) == 200.0  # no spread: P_max


def test_suggested_power_index_shrinks_as_neighbour_ues_grow(recorder, env):
    counts = env.world.tables.neighbour_ue_counts
    hints = np.array([recorder.suggested_power_index(c) for c in range(env.config.n_cells)])
    order = np.argsort(counts, kind="stable")
    assert np.all(np.diff(hints[order]) <= 0)
    assert hints[counts.argmin()] == 5 and hints[counts.argmax()] == 0
    # cell 6 has 17 neighbour UEs: 50 + 12/25 * 150 = 122 mW, nearest 110 mW
    assert recorder.suggested_power_mw(6) == pytest.approx(122.0)
    assert recorder.suggested_power_index(6) == 2
    with pytest.raises(ValueError, match="cell = 25 is invalid"):
        recorder.suggested_power_index(25)


# -- the controller -------------------------------------------------------------------------
def test_step_uses_the_suggested_power_by_default(recorder):
    info = recorder.step("NE")
    assert info["cell"] == 6 and info["hops"] == 1
    assert info["power_index"] == recorder.suggested_power_index(6)
    info = recorder.step(0, power_index=4)
    assert (info["cell"], info["power_index"]) == (7, 4)
    assert recorder.actions == (encode_action(1, 2), encode_action(0, 4))


def test_undo_replays_exactly(recorder):
    recorder.step("N", 1)
    first = recorder.to_trajectory()
    recorder.step("NE", 5)
    assert recorder.undo() is True
    assert recorder.to_trajectory() == first and recorder.cell == 1
    assert recorder.undo() is True and recorder.undo() is False
    assert recorder.cell == 0 and recorder.actions == ()


def test_undo_is_exact_with_moving_ues():
    mobile = DemonstrationRecorder(UAVEnv(SimConfig(ue_mobility=True)), seed=3)
    mobile.play_script([("N", 0), ("NE", 3), ("SE", 5)])
    before = mobile.to_trajectory()
    mobile.step("N", 2)
    mobile.undo()
    assert mobile.to_trajectory() == before
    assert tuple(mobile.infos) == before.infos


def test_play_script_of_the_expert_plan_gives_its_trajectory(env, expert):
    recorder = DemonstrationRecorder(env).play_script(expert.plan().actions)
    assert recorder.done and recorder.terminated
    assert recorder.to_trajectory() == rollout(env, expert)
    with pytest.raises(RuntimeError, match="the flight has ended"):
        recorder.step("N")


def test_hop_limit_ends_the_flight(recorder, env):
    recorder.play_script([("S", 0)] * env.config.hop_limit)  # off the grid: stays in cell 0
    assert recorder.done and not recorder.terminated and recorder.truncated
    assert recorder.cell == 0 and not recorder.to_trajectory().terminal


def test_reset_and_start_cell(recorder):
    recorder.step("N")
    recorder.reset(5)
    assert recorder.cell == 5 and recorder.actions == () and recorder.start_cell == 5
    with pytest.raises(ValueError, match="start_cell = 30 is invalid"):
        recorder.reset(30)


def test_save_demonstration(tmp_path, recorder):
    with pytest.raises(ValueError, match="no steps yet"):
        recorder.save_demonstration()
    recorder.play_script([("N", 0), ("NE", 1)])
    first = recorder.save_demonstration()
    recorder.reset()
    recorder.step("NE", 2)
    path = tmp_path / "demos.npz"
    second = recorder.save_demonstration(path)
    assert recorder.demonstrations == [first, second]
    assert load_trajectories(path) == [first, second]


@pytest.mark.parametrize("call, match", [
    (lambda r: r.step("UP"), "move = 'UP' is invalid"),
    (lambda r: r.step(6), "move = 6 is invalid"),
    (lambda r: r.step("N", 9), "power_index = 9 is invalid"),
])
def test_bad_input_raises(recorder, call, match):
    with pytest.raises(ValueError, match=match):
        call(recorder)
    assert recorder.actions == ()


def test_bad_seed_raises(env):
    with pytest.raises(ValueError, match="seed = -1 is invalid"):
        DemonstrationRecorder(env, seed=-1)


# -- the view -------------------------------------------------------------------------------
def test_buttons_fly_undo_and_save(tmp_path, env):
    app = RecorderApp(DemonstrationRecorder(env), save_path=tmp_path / "mine.npz")
    r = app.recorder
    assert app.move_buttons[1].description.startswith("NE → 6")
    app.move_buttons[1].click()  # NE with the suggested power
    assert r.cell == 6 and r.info["power_index"] == r.suggested_power_index(6)
    app.power.value = 3
    app.move_buttons[0].click()  # N at 140 mW
    assert r.cell == 7 and r.info["power_index"] == 3
    app.undo_button.click()
    assert r.cell == 6 and len(r.actions) == 1
    app.power.value = AUTO_POWER
    app.save_button.click()
    assert len(r.demonstrations) == 1 and app.last_saved == r.demonstrations[0]
    assert load_trajectories(tmp_path / "mine.npz") == r.demonstrations
    assert "saved demonstration 1" in app.message.value
    app.reset_button.click()
    assert r.actions == () and app.undo_button.disabled


def test_view_plays_a_script_and_reports_refused_clicks(env, expert):
    app = RecorderApp(DemonstrationRecorder(env), script=expert.plan().actions)
    assert app.recorder.terminated and all(b.disabled for b in app.move_buttons)
    assert "reached the destination" in app.status.value
    app.move_buttons[0].click()  # disabled, but click() still fires: the controller refuses
    assert "the flight has ended" in app.message.value
    assert len(app.recorder.actions) == len(expert.plan().actions)
    app.save_button.click()
    assert app.last_saved == rollout(env, expert)
    assert app.metrics.value.count("<tr>") == len(expert.plan().actions) + 2  # header + states
