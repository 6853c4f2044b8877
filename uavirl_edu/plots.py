"""Matplotlib drawing functions: each takes an ``ax`` and returns the artists it added."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import PatchCollection
from matplotlib.patches import Circle, FancyArrowPatch, RegularPolygon
from numpy.typing import ArrayLike

from . import channel
from .config import PRESETS, SimConfig
from .world import World

__all__ = ["draw_world", "draw_path", "power_radius_m", "feature_bars", "plot_los_probability",
           "plot_path_loss", "plot_power_sweep"]


def draw_world(ax: Axes, world: World, *, shade: bool = True, labels: bool = True,
               show_ues: bool = True, values: ArrayLike | None = None,
               cmap: str = "Oranges") -> list:
    """The hex map: cells shaded by neighbour-UE density, BSs, UEs, source and destination.

    ``values`` (one number per cell) shades the cells by something else, e.g. the
    interference of a UAV above each cell; the first artist returned is the hexagons'
    collection, ready for ``fig.colorbar``.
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
              label: str | None = None, show_uav: bool = True) -> list:
    """The UAV's path as arrows, a circle per visited cell whose radius grows with the power,
    and the UAV at its last cell. ``power_indices[t]`` is the power used in ``cells[t]``."""
    centres = world.grid.centres_m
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


def feature_bars(ax: Axes, phi: np.ndarray, names: Sequence[str]) -> list:
    """Bar chart of one feature vector in [0, 1]."""
    bars = ax.bar(range(len(phi)), phi, color="tab:purple")
    ax.set_xticks(range(len(phi)), names, rotation=30)
    ax.set_ylim(0, 1)
    return list(bars)


def plot_los_probability(ax: Axes, presets: Sequence[str] | None = None, *,
                         highlight: str | None = None,
                         marks_deg: Sequence[float] = ()) -> list:
    """Eq. (3): LoS probability against the elevation angle, one curve per Al-Hourani preset.

    ``highlight`` draws one preset thicker; ``marks_deg`` adds vertical lines (e.g. the
    elevation of the links to the neighbour BSs).
    """
    elevation = np.linspace(0.0, 90.0, 181)
    artists: list = []
    for name in presets if presets is not None else PRESETS:
        env = PRESETS[name]
        (line,) = ax.plot(elevation, channel.los_probability(elevation, env.c1, env.c2),
                          label=name.replace("_", " "), linewidth=3 if name == highlight else 1.5)
        artists.append(line)
    artists += [ax.axvline(mark, color="0.5", linestyle=":") for mark in marks_deg]
    ax.set_xlabel("elevation angle θ (degrees)")
    ax.set_ylabel("P_LoS")
    ax.set_xlim(0, 90)
    ax.set_ylim(0, 1.02)
    return artists


def plot_path_loss(ax: Axes, config: SimConfig, max_horizontal_m: float = 200.0, *,
                   marks_m: Sequence[float] = ()) -> list:
    """Eq. (1), (2) and (4): path loss (dB) against the horizontal distance to a BS, for the
    UAV at ``config.altitude_m``, the config's frequency and Al-Hourani preset."""
    env = config.environment
    horizontal = np.linspace(0.0, max_horizontal_m, 201)
    distance = np.hypot(config.altitude_m, horizontal)
    curves = {
        "LoS, eq. (1)": channel.path_loss_los_db(distance, config.frequency_hz, env.eta_los_db),
        "NLoS, eq. (2)": channel.path_loss_nlos_db(distance, config.frequency_hz,
                                                   env.eta_nlos_db),
        "probabilistic, eq. (4)": channel.path_loss_db(
            config.altitude_m, horizontal, config.frequency_hz, env.c1, env.c2,
            env.eta_los_db, env.eta_nlos_db),
    }
    artists = [ax.plot(horizontal, loss, label=label, linestyle=style)[0]
               for (label, loss), style in zip(curves.items(), ("--", ":", "-"))]
    artists += [ax.axvline(mark, color="0.5", linestyle=":") for mark in marks_m]
    ax.set_xlabel("horizontal distance to the BS (m)")
    ax.set_ylabel("path loss (dB)")
    return artists


def plot_power_sweep(ax: Axes, world: World, cell: int | None = None,
                     quantity: str = "throughput",
                     power_range_mw: tuple[float, float] | None = None) -> list:
    """The UAV's eq. (6) throughput in Mbit/s (``quantity="throughput"``), or its per-RB SNR
    of eq. (5) in dB (``quantity="snr"``), above ``cell`` (default: the source) against its transmit
    power over ``power_range_mw`` (default: around the action set's powers, which dots mark)."""
    if quantity not in ("throughput", "snr"):
        raise ValueError(f"quantity = {quantity!r} is invalid: expected 'throughput' or 'snr'")
    cfg = world.config
    cell = cfg.source_cell if cell is None else cell
    low, high = power_range_mw or (min(cfg.powers_mw) / 2, max(cfg.powers_mw) * 1.25)
    powers = np.linspace(low, high, 100)
    snr = channel.snr_per_rb(powers, world.tables.serving_gain[cell], cfg.noise_dbm,
                             cfg.n_resource_blocks)
    if quantity == "snr":
        curve, dots, label = 10 * np.log10(snr), world.tables.snr_db[cell], "SNR per RB (dB)"
    else:
        curve = channel.throughput_bps(snr, cfg.rb_bandwidth_hz, cfg.n_resource_blocks) / 1e6
        dots, label = world.tables.throughput_bps[cell] / 1e6, "throughput (Mbit/s)"
    artists = [ax.plot(powers, curve, label=f"cell {cell}")[0],
               ax.scatter(cfg.powers_mw, dots, zorder=3)]
    ax.set_xlabel("UAV transmit power (mW)")
    ax.set_ylabel(label)
    return artists
