"""Flights over the hex map: an exact plan, one step of a recorded trajectory (the frame the
simulator of section 4.1 and its playback draw), several flights at once, and the simulator's
picture of a flight beside its per-step metrics."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import PatchCollection
from matplotlib.figure import Figure
from matplotlib.patches import Circle
from numpy.typing import ArrayLike

from .._internal.checks import is_integer
from ..expert import Plan
from ..sim.trajectories import Trajectory
from ..sim.world import World
from .labels import PANEL_METRICS
from .world import draw_gust, draw_path, draw_world, power_radius_m

__all__ = ["draw_plan", "check_frame", "draw_trajectory_frame", "draw_trajectories",
           "draw_flight_figure"]


def draw_plan(ax: Axes, world: World, plan: Plan, *, colour: str = "k") -> list:
    """The map and ``plan``'s path, a circle per cell sized by the power used there (the start
    cell shows the reset power, index 0, as in the environment's state)."""
    artists = draw_world(ax, world)
    artists += draw_path(ax, world, plan.cells, (0, *plan.power_indices), colour=colour)
    powers = ", ".join(f"{p:.0f}" for p in plan.powers_mw)
    ax.set_title(f"{len(plan)} moves via {'-'.join(map(str, plan.cells))}\npowers (mW): "
                 f"{powers}", fontsize=9)
    return artists


def check_frame(trajectory: Trajectory, t: int) -> None:
    """Raise ``ValueError`` unless step ``t`` of ``trajectory`` can be drawn (it has infos and
    ``0 <= t <= len(trajectory)``)."""
    if not trajectory.infos:
        raise ValueError("trajectory has no infos: its cells and powers are unknown, so it "
                         "cannot be drawn (roll it out with uavirl_edu.rollout)")
    if not (is_integer(t) and 0 <= t <= len(trajectory)):
        raise ValueError(f"t = {t!r} is invalid: expected a step in 0..{len(trajectory)}")


def draw_trajectory_frame(ax: Axes, world: World, trajectory: Trajectory, t: int, *,
                          ue_positions_m: ArrayLike | None = None,
                          neighbour_ue_counts: ArrayLike | None = None,
                          gusts: Sequence[tuple[int, int, int]] = (),
                          colour: str = "k") -> list:
    """Step ``t`` of ``trajectory``: the map, the path of states 0..t, the current power circle.

    ``ue_positions_m`` (UE x, y in metres) and ``neighbour_ue_counts`` (one per cell, the
    shading) override the world's own, so moving UEs can be replayed; by default the world's
    current UEs are drawn. ``gusts`` lists wind pushes ``(step, cell blown from, cell blown
    into)``: the move of that step ends in the first cell, a dashed arrow shows the push.
    """
    check_frame(trajectory, t)
    artists = draw_world(ax, world, show_ues=False)
    if neighbour_ue_counts is not None:
        counts = np.asarray(neighbour_ue_counts, dtype=float)
        shading = next(a for a in artists if isinstance(a, PatchCollection))
        shading.set_array(counts)
        shading.set_clim(0.0, max(float(counts.max()), 1.0))
    ues = world.ue_positions_m if ue_positions_m is None else np.asarray(ue_positions_m)
    if len(ues):
        artists.append(ax.scatter(*np.asarray(ues).T, s=8, c="tab:blue", zorder=3, label="UE"))
    blown_from = {step: origin for step, origin, _ in gusts if step <= t}
    cells, powers = [], []
    for step, (cell, power) in enumerate(zip(trajectory.cells[: t + 1],
                                             trajectory.power_indices[: t + 1])):
        if step in blown_from:  # the move ended here, then the gust pushed the UAV on
            cells.append(blown_from[step])
            powers.append(power)
        cells.append(cell)
        powers.append(power)
    artists += draw_path(ax, world, cells, powers, colour=colour)
    artists += [draw_gust(ax, world, origin, target, colour="tab:cyan", linewidth=2.2, zorder=5)
                for step, origin, target in gusts if step <= t]
    if t > 0:  # the circle of the power the UAV transmits with now (no power before step 1)
        current = Circle(world.grid.centres_m[cells[-1]], power_radius_m(world, powers[-1]),
                         facecolor="tab:purple", alpha=0.25, edgecolor="tab:purple", zorder=4)
        ax.add_patch(current)
        artists.append(current)
    info = trajectory.infos[t]
    power = f", {info['power_mw']:.0f} mW" if t else ""
    ax.set_title(f"step {t}/{len(trajectory)}: cell {info['cell']}{power}", fontsize=9)
    return artists


def draw_trajectories(ax: Axes, world: World, trajectories: Sequence[Trajectory], *,
                      colour: str = "tab:purple") -> list:
    """The map with every trajectory's path and power circles in one colour."""
    artists = draw_world(ax, world)
    for trajectory in trajectories:
        artists += draw_path(ax, world, trajectory.cells, trajectory.power_indices,
                             colour=colour)
    return artists


def draw_flight_figure(fig: Figure, world: World, trajectory: Trajectory,
                       history: Mapping[str, ArrayLike], *, hop_limit: int,
                       gusts: Sequence[tuple[int, int, int]] = (), title: str = "",
                       metrics: Mapping[str, tuple[str, float]] = PANEL_METRICS) -> list[Axes]:
    """The simulator's picture (section 4.1): the map with ``trajectory`` so far (left) and a
    small running plot per metric of ``metrics`` (info key -> label, scale; right), each from
    ``history[key]`` (one value per state). Clears ``fig`` first; returns the axes, map first."""
    fig.clear()
    grid = fig.add_gridspec(len(metrics), 2, width_ratios=(1.6, 1.0), hspace=0.15,
                            left=0.07, right=0.98, top=0.93, bottom=0.08, wspace=0.28)
    ax_map = fig.add_subplot(grid[:, 0])
    draw_trajectory_frame(ax_map, world, trajectory, len(trajectory), gusts=gusts)
    ax_map.set_title(title, fontsize=9)
    axes = [ax_map]
    steps = np.arange(len(trajectory) + 1)
    for row, (key, (label, scale)) in enumerate(metrics.items()):
        ax = fig.add_subplot(grid[row, 1])
        ax.plot(steps, np.asarray(history[key]) * scale, marker="o", markersize=3,
                color="tab:purple")
        ax.set_xlim(-0.3, hop_limit + 0.3)
        ax.set_ylabel(label, fontsize=7)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
        if row < len(metrics) - 1:
            ax.tick_params(labelbottom=False)
        axes.append(ax)
    axes[-1].set_xlabel("step", fontsize=8)
    return axes
