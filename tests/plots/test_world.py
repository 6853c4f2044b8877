"""plots.world: the map, a path and a gust, each drawn onto the given ax (what it added is
returned)."""

import numpy as np
import pytest
from matplotlib.collections import PatchCollection
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch

from uavirl_edu import SimConfig, World
from uavirl_edu.plots import draw_gust, draw_path, draw_world, power_radius_m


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


def test_draw_world_shades_by_given_values(ax, world):
    values = world.tables.interference_mw[:, 0]
    hexes = draw_world(ax, world, values=values, cmap="Reds")[0]
    np.testing.assert_array_equal(hexes.get_array(), values)
    assert hexes.get_cmap().name == "Reds"
    with pytest.raises(ValueError, match=r"values has shape \(3,\).*\(25,\)"):
        draw_world(ax, world, values=[1.0, 2.0, 3.0])


def test_draw_gust_is_a_dashed_arrow_between_two_cells(ax, world):
    gust = draw_gust(ax, world, 0, 5, zorder=5)
    assert isinstance(gust, FancyArrowPatch) and gust in ax.patches
    assert gust.get_linestyle() == "--" and gust.get_linewidth() == 1.5
    assert gust.get_zorder() == 5 and gust.get_edgecolor() == to_rgba("tab:purple")
    cyan = draw_gust(ax, world, 5, 6, colour="tab:cyan", linewidth=2.2)
    assert cyan.get_linewidth() == 2.2 and cyan.get_edgecolor() == to_rgba("tab:cyan")


def test_draw_world_labels_cells_only_on_grids_small_enough_to_read():
    from uavirl_edu.plots.world import MAX_LABELLED_CELLS
    big = World(SimConfig(n_rows=21, n_cols=20, destination_cell=419, ue_layout="random",
                          n_ues=0))
    assert big.grid.n_cells > MAX_LABELLED_CELLS
    artists = draw_world(Figure().add_subplot(), big)
    hexes = [a for a in artists if isinstance(a, PatchCollection)]
    assert len(hexes) == 1 and len(hexes[0].get_paths()) == 420  # the cells: one collection
    assert not [a for a in artists if hasattr(a, "get_text")]
    ax = Figure().add_subplot()
    draw_world(ax, big, labels=True)  # asked for: every cell labelled
    assert len(ax.texts) == 420
    ax = Figure().add_subplot()
    draw_world(ax, World(SimConfig()))  # the default grid: labelled
    assert len(ax.texts) == 25
