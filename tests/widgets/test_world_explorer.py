"""widgets/world_explorer.py: the chapter 1 and 2 controllers, and their views driven by
``Button.click()`` and ``.value``."""

import math

import numpy as np
import pytest
from matplotlib.figure import Figure

from uavirl_edu import SimConfig, World
from uavirl_edu.widgets.world_explorer import (ChannelExplorer, ChannelExplorerView, WorldExplorer,
                                               WorldExplorerView)
from uavirl_edu.sim.world import reference_ue_positions

SHORTEST = ["NE", "NE", "NE", "NE", "N", "N"]


# -- WorldExplorer ---------------------------------------------------------------------------
def test_world_explorer_starts_on_the_papers_world():
    c = WorldExplorer()
    assert c.config == SimConfig()
    np.testing.assert_array_equal(c.world.ue_positions_m, reference_ue_positions())
    assert c.info["cell"] == 0 and c.path == [0] and not c.done


def test_seed_and_ue_count_switch_between_reference_and_random_layouts():
    c = WorldExplorer()
    c.set_seed(3)
    assert c.config.ue_layout == "random" and c.config.ue_seed == 3
    np.testing.assert_array_equal(
        c.world.ue_positions_m,
        World(SimConfig(ue_layout="random", ue_seed=3)).ue_positions_m)
    c.set_n_ues(40)
    assert c.world.ue_positions_m.shape == (40, 2) and c.world.ue_counts()[[0, 24]].sum() == 0
    c.set_seed(0)
    assert c.config.ue_layout == "random"  # 40 UEs: not the reference
    c.set_n_ues(75)
    assert c.config.ue_layout == "reference"
    np.testing.assert_array_equal(c.world.ue_positions_m, reference_ue_positions())


def test_random_base_config_stays_random():
    c = WorldExplorer(SimConfig(ue_layout="random", ue_seed=0))
    assert c.config.ue_layout == "random"


def test_altitude_rebuilds_the_world_and_restarts_the_flight():
    c = WorldExplorer()
    c.fly("NE")
    before = c.world.tables.throughput_bps.copy()
    c.set_altitude(120.0)
    assert c.config.altitude_m == 120.0 and c.path == [0] and c.info["hops"] == 0
    assert np.all(c.world.tables.throughput_bps < before)  # farther from every BS


@pytest.mark.parametrize("call, match", [
    (lambda c: c.set_altitude(0.0), r"altitude_m = 0.0"),
    (lambda c: c.set_n_ues(-1), r"n_ues = -1"),
    (lambda c: c.set_seed(-2), r"ue_seed = -2"),
    (lambda c: c.set_power(6), r"power_index = 6 is invalid: expected 0\.\.5"),
    (lambda c: c.fly("UP"), r"move = 'UP' is invalid"),
    (lambda c: c.fly(6), r"move = 6 is invalid"),
])
def test_world_explorer_errors_leave_the_state_unchanged(call, match):
    c = WorldExplorer()
    c.fly("N")
    config, path = c.config, c.path
    with pytest.raises(ValueError, match=match):
        call(c)
    assert c.config == config and c.path == path


def test_fly_the_shortest_path_at_a_chosen_power():
    c = WorldExplorer(power_index=2)
    seen = []
    c.on_change.append(lambda ctrl: seen.append(ctrl.info["cell"]))
    for move in SHORTEST:
        assert c.fly(move)
    assert c.path == [0, 6, 11, 17, 22, 23, 24] and seen == c.path[1:]
    assert c.terminated and not c.truncated and c.done
    assert all(info["power_mw"] == 110.0 for info in c.infos[1:])
    assert "destination reached" in c.status()
    assert not c.fly("N") and c.path[-1] == 24  # the flight is over
    c.reset()
    assert c.path == [0] and not c.done


def test_off_grid_move_and_hop_limit():
    c = WorldExplorer()
    c.fly("S")  # off the grid: stays, uses a hop
    assert c.path == [0, 0] and c.info["hops"] == 1
    for _ in range(7):
        c.fly("N")
    assert c.truncated and c.info["hops"] == 8 and "hop limit" in c.status()


def test_power_changes_apply_to_the_next_move():
    c = WorldExplorer()
    c.fly(1)
    c.set_power(5)
    c.fly(1)
    assert [info["power_index"] for info in c.infos] == [0, 0, 5]


def test_world_explorer_draws_the_map_and_path():
    c = WorldExplorer()
    c.fly("NE")
    fig = Figure()
    c.draw(fig)
    (ax,) = fig.axes
    assert "75 UEs" in ax.get_title() and len(ax.patches) > 3


def test_world_explorer_view_buttons_and_controls():
    view = WorldExplorerView()
    c = view.controller
    assert set(view.moves) == {"N", "NE", "SE", "S", "SW", "NW"}
    view.power.value = 4
    assert c.power_index == 4
    for move in ("NE", "NE", "SE"):
        view.moves[move].click()
    assert c.path == [0, 6, 11, 16] and c.info["power_index"] == 4
    view.reset_button.click()
    assert c.path == [0]
    view.seed.value = 7
    assert c.config.ue_layout == "random" and c.config.ue_seed == 7
    view.n_ues.value = 20
    assert c.world.ue_positions_m.shape == (20, 2)
    view.altitude.value = 100.0
    assert c.config.altitude_m == 100.0
    view.moves["N"].click()
    assert c.path == [0, 1] and c.info["power_index"] == 4


# -- ChannelExplorer -------------------------------------------------------------------------
def test_channel_explorer_defaults_match_the_world():
    c = ChannelExplorer()
    assert (c.altitude_m, c.power_mw, c.frequency_hz, c.preset, c.channel) == (
        50.0, 200.0, 2e9, "dense_urban", "probabilistic")
    paper = World().tables
    np.testing.assert_allclose(c.world.tables.throughput_bps[:, 0], paper.throughput_bps[:, -1])
    np.testing.assert_allclose(c.world.tables.interference_mw[:, 0],
                               paper.interference_mw[:, -1])
    assert c.neighbour_elevation_deg == pytest.approx(math.degrees(math.atan(50 / (10 * 3**0.5))))


def test_channel_explorer_setters_change_the_link():
    c = ChannelExplorer()
    seen = []
    c.on_change.append(lambda ctrl: seen.append(ctrl.summary()["throughput_bps"]))
    base = c.summary()
    c.set_power(50.0)
    low = c.summary()
    assert low["throughput_bps"] < base["throughput_bps"]
    assert low["interference_mw"] == pytest.approx(base["interference_mw"] / 4)  # eq. (7)
    c.set_frequency(5e9)
    assert c.summary()["snr_db"] == pytest.approx(low["snr_db"] - 20 * math.log10(2.5))
    c.set_altitude(150.0)
    assert c.summary()["neighbour_elevation_deg"] > low["neighbour_elevation_deg"]
    c.set_preset("high_rise_urban")
    assert c.config.environment.c1 == 27.23
    c.set_channel("los")
    assert c.channel == "los" and len(seen) == 5
    assert (c.altitude_m, c.power_mw, c.frequency_hz) == (150.0, 50.0, 5e9)  # all kept


@pytest.mark.parametrize("call, match", [
    (lambda c: c.set_power(-1.0), r"power_mw = -1.0 is invalid"),
    (lambda c: c.set_power(float("nan")), r"power_mw = nan is invalid"),
    (lambda c: c.set_altitude(-3.0), r"altitude_m = -3.0"),
    (lambda c: c.set_frequency(0.0), r"frequency_hz = 0.0"),
    (lambda c: c.set_preset("desert"), r"preset = 'desert'"),
    (lambda c: c.set_channel("nlos"), r"channel = 'nlos'"),
])
def test_channel_explorer_errors_leave_the_state_unchanged(call, match):
    c = ChannelExplorer()
    config = c.config
    with pytest.raises(ValueError, match=match):
        call(c)
    assert c.config == config


def test_channel_explorer_draws_four_panels():
    c = ChannelExplorer()
    fig = Figure()
    c.draw(fig)
    assert len(fig.axes) == 5  # four panels and the interference colour bar


def test_channel_explorer_view_sliders():
    view = ChannelExplorerView()
    c = view.controller
    view.altitude.value = 80.0
    view.power.value = 120.0
    view.frequency.value = 3.5
    view.preset.value = "suburban"
    view.channel.value = "los"
    assert (c.altitude_m, c.power_mw, c.preset, c.channel) == (80.0, 120.0, "suburban", "los")
    assert c.frequency_hz == pytest.approx(3.5e9)
