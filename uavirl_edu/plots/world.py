"""The hex map of section 4.1 and what flies over it: the cells, BSs and UEs, a path as arrows
with its power circles, and a gust of wind as a dashed arrow. Each function takes an ``ax`` and
returns the artists it added."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import PatchCollection
from matplotlib.patches import Circle, FancyArrowPatch, RegularPolygon
from numpy.typing import ArrayLike

from ..sim.world import World

__all__ = ["draw_world", "draw_path", "draw_gust", "power_radius_m"]

MAX_LABELLED_CELLS = 400
"""The most cells :func:`draw_world` labels with their ids unless told to: on a larger grid
the labels overlap, and drawing one text per cell dominates the time of a frame."""


def draw_world(ax: Axes, world: World, *, shade: bool = True, labels: bool | None = None,
               show_ues: bool = True, values: ArrayLike | None = None,
               cmap: str = "Oranges") -> list:
    """The hex map: cells shaded by neighbour-UE density, BSs, UEs, source and destination.

    The cells are one collection. ``labels``: write each cell's id (True), not (False), or
    (None) only on grids of at most :data:`MAX_LABELLED_CELLS` cells. ``values`` (one number
    per cell) shades the cells by something else, e.g. the interference of a UAV above each
    cell; the first artist returned is the hexagons' collection, ready for ``fig.colorbar``.
    """
    grid, cfg = world.grid, world.config
    artists: list = []
    hexes = [RegularPolygon((x, y), numVertices=6, radius=grid.radius_m, orientation=math.pi / 6)
             for x, y in grid.centres_m]
    coll = PatchCollection(hexes, edgecolor="0.4", linewidth=0.8)
    if shade:
        shading = world.tables.neighbour_ue_counts if values is None else values
        shading = np.asarray(shading, dtype=float)
        if shading.shape != (grid.n_cells,):
            raise ValueError(f"values has shape {shading.shape}: expected one value per cell, "
                             f"({grid.n_cells},)")
        coll.set_array(shading)
        coll.set_cmap(cmap)
        coll.set_alpha(0.55)
    else:
        coll.set_facecolor("white")
    ax.add_collection(coll)
    artists.append(coll)
    for special, colour in ((cfg.source_cell, "tab:green"), (cfg.destination_cell, "tab:red")):
        x, y = grid.centres_m[special]
        patch = RegularPolygon((x, y), 6, radius=grid.radius_m, orientation=math.pi / 6,
                               fill=False, edgecolor=colour, linewidth=2.5)
        ax.add_patch(patch)
        artists.append(patch)
    artists.append(ax.scatter(*grid.centres_m.T, marker="^", s=40, c="k", zorder=3,
                              label="BS"))
    if show_ues and len(world.ue_positions_m):
        artists.append(ax.scatter(*world.ue_positions_m.T, s=8, c="tab:blue", zorder=3,
                                  label="UE"))
    if labels is None:
        labels = grid.n_cells <= MAX_LABELLED_CELLS
    if labels:
        for c, (x, y) in enumerate(grid.centres_m):
            artists.append(ax.annotate(str(c), (x, y), xytext=(0, -11),
                                       textcoords="offset points", ha="center", fontsize=7))
    pad = grid.radius_m * 1.2
    ax.set_xlim(grid.centres_m[:, 0].min() - pad, grid.centres_m[:, 0].max() + pad)
    ax.set_ylim(grid.centres_m[:, 1].min() - pad, grid.centres_m[:, 1].max() + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return artists


def power_radius_m(world: World, power_index: int) -> float:
    """Radius of the power circle: grows with the transmit power, up to 0.9 R at P_max."""
    powers = world.config.powers_mw
    return 0.9 * world.grid.radius_m * math.sqrt(powers[power_index] / powers[-1])


def draw_path(ax: Axes, world: World, cells: Sequence[int],
              power_indices: Sequence[int] | None = None, *, colour: str = "k",
              label: str | None = None, show_uav: bool = True, offset_m: float = 0.0) -> list:
    """The UAV's path as arrows, a circle per visited cell whose radius grows with the power,
    and the UAV at its last cell. ``power_indices[t]`` is the power used in ``cells[t]``;
    ``offset_m`` moves the whole path by that many metres along both axes (to draw paths that
    overlap side by side)."""
    centres = world.grid.centres_m + offset_m
    artists: list = []
    for a, b in zip(cells[:-1], cells[1:]):
        start, end = centres[a], centres[b]
        if a == b:  # a move off the grid: the UAV stayed
            loop = Circle(start, 0.25 * world.grid.radius_m, fill=False, edgecolor=colour,
                          linestyle=":")
            ax.add_patch(loop)
            artists.append(loop)
            continue
        arrow = FancyArrowPatch(start, end, arrowstyle="-|>", mutation_scale=14, color=colour,
                                linewidth=1.8, zorder=4, label=label)
        label = None  # only the first arrow carries the legend label
        ax.add_patch(arrow)
        artists.append(arrow)
    if power_indices is not None:
        for cell, p in zip(cells, power_indices):
            circle = Circle(centres[cell], power_radius_m(world, int(p)), fill=False,
                            edgecolor=colour, alpha=0.6, linewidth=1.2, zorder=4)
            ax.add_patch(circle)
            artists.append(circle)
    if show_uav and len(cells):
        artists.append(ax.scatter(*centres[cells[-1]], marker="X", s=120, c=colour, zorder=5))
    return artists


def draw_gust(ax: Axes, world: World, origin: int, target: int, *, colour: str = "tab:purple",
              linewidth: float = 1.5, **style: Any) -> FancyArrowPatch:
    """A gust of wind (section 4.6) as a dashed arrow from the cell it struck the UAV in to the
    cell it pushed the UAV into; ``style`` goes to the arrow (e.g. ``zorder``)."""
    centres = world.grid.centres_m
    gust = FancyArrowPatch(centres[origin], centres[target], arrowstyle="-|>", mutation_scale=14,
                           color=colour, linestyle="--", linewidth=linewidth, **style)
    ax.add_patch(gust)
    return gust
