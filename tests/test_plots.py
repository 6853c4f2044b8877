"""plots.py: each function draws onto the given ax and returns what it added."""

import numpy as np
import pytest
from matplotlib.collections import PatchCollection
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch

from uavirl_edu import PRESETS, SimConfig, World
from uavirl_edu.plots import (draw_path, draw_world, feature_bars, plot_los_probability,
                              plot_path_loss, plot_power_sweep, power_radius_m)


@pytest.fixture
def ax():
    return Figure().add_subplot()


def test_draw_world_adds_hexes_bss_and_ues(ax, world):
    artists = draw_world(ax, world)
    hexes = [a for a in artists if isinstance(a, PatchCollection)]
    assert len(hexes) == 1 and len(hexes[0].get_paths()) == 25
    np.testing.assert_array_equal(hexes[0].get_array(), world.tables.neighbour_ue_counts)
    offsets = [a.get_offsets() for a in ax.collections if a not in hexes]
    assert sorted(len(o) for o in offsets) == [25, 75]  # BSs and UEs
    assert len(ax.texts) == 25 and ax.get_aspect() == 1.0
    x0, x1 = ax.get_xlim()
    assert x0 < world.grid.centres_m[:, 0].min() and x1 > world.grid.centres_m[:, 0].max()


def test_draw_world_options(ax):
    world = World(SimConfig(ue_layout="random", n_ues=0))
    artists = draw_world(ax, world, shade=False, labels=False, show_ues=True)
    assert not ax.texts and all(a in artists for a in ax.collections)
    assert len(ax.collections) == 2  # hexes and BSs; no UEs to draw


def test_draw_path_arrows_stays_and_power_circles(ax, world):
    cells, powers = [0, 0, 6, 11], [0, 5, 2, 3]
    artists = draw_path(ax, world, cells, powers, label="path")
    arrows = [a for a in artists if isinstance(a, FancyArrowPatch)]
    circles = [a for a in artists if isinstance(a, Circle)]
    assert len(arrows) == 2  # 0 -> 6 -> 11; the stay in cell 0 is a dotted loop
    assert len(circles) == 1 + len(cells)
    radii = [c.get_radius() for c in circles[1:]]
    assert radii == [power_radius_m(world, p) for p in powers]
    assert arrows[0].get_label() == "path"
    assert len(draw_path(ax, world, [3], show_uav=False)) == 0


def test_power_radius_grows_with_power(world):
    radii = [power_radius_m(world, p) for p in range(world.config.n_powers)]
    assert np.all(np.diff(radii) > 0)
    assert radii[-1] == pytest.approx(0.9 * world.grid.radius_m)


def test_feature_bars(ax):
    phi = np.array([0.1, 0.5, 0.0, 1.0, 0.3])
    bars = feature_bars(ax, phi, ["a", "b", "c", "d", "e"])
    assert [b.get_height() for b in bars] == list(phi)
    assert ax.get_ylim() == (0.0, 1.0)


def test_draw_world_shades_by_given_values(ax, world):
    values = world.tables.interference_mw[:, 0]
    hexes = draw_world(ax, world, values=values, cmap="Reds")[0]
    np.testing.assert_array_equal(hexes.get_array(), values)
    assert hexes.get_cmap().name == "Reds"
    with pytest.raises(ValueError, match=r"values has shape \(3,\).*\(25,\)"):
        draw_world(ax, world, values=[1.0, 2.0, 3.0])


def test_plot_los_probability_one_curve_per_preset(ax):
    lines = plot_los_probability(ax, highlight="urban", marks_deg=[45.0])
    assert len(lines) == len(PRESETS) + 1
    assert [line.get_label() for line in lines[:4]] == [n.replace("_", " ") for n in PRESETS]
    widths = {line.get_label(): line.get_linewidth() for line in lines[:4]}
    assert widths["urban"] > widths["suburban"]
    for line in lines[:4]:
        y = line.get_ydata()
        assert np.all(np.diff(y) >= 0) and 0 <= y.min() and y.max() <= 1


def test_plot_path_loss_orders_los_mix_nlos(ax):
    los, nlos, mix, mark = plot_path_loss(ax, SimConfig(), marks_m=[17.3])
    assert np.all(los.get_ydata() <= mix.get_ydata())
    assert np.all(mix.get_ydata() <= nlos.get_ydata())
    assert np.all(np.diff(mix.get_ydata()) > 0)


def test_plot_power_sweep(ax, world):
    line, dots = plot_power_sweep(ax, world, cell=6)
    assert np.all(np.diff(line.get_ydata()) > 0)
    np.testing.assert_allclose(dots.get_offsets()[:, 1], world.tables.throughput_bps[6] / 1e6)
    line, dots = plot_power_sweep(ax, world, quantity="snr", power_range_mw=(1.0, 10.0))
    assert line.get_xdata()[0] == 1.0 and line.get_xdata()[-1] == 10.0
    np.testing.assert_allclose(dots.get_offsets()[:, 1], world.tables.snr_db[0])
    with pytest.raises(ValueError, match="quantity = 'rate' is invalid"):
        plot_power_sweep(ax, world, quantity="rate")
