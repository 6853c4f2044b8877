"""Trajectory playback without Qt, Tk or ffmpeg: one frame function and a JavaScript animation.

:func:`draw_trajectory_frame` draws step ``t`` of any :class:`~uavirl_edu.Trajectory` on an
``ax`` (the hex map of section 4.1's simulator, the path so far as arrows, the power circles, the
UAV); :func:`trajectory_animation` turns it into a ``FuncAnimation`` and
:func:`trajectory_html` into self-contained HTML (``to_jshtml``) that a notebook displays.
Figures are plain :class:`matplotlib.figure.Figure` objects on the Agg canvas, so nothing here
depends on (or changes) the kernel's matplotlib backend.
"""

from __future__ import annotations

import io
import re
from collections.abc import Sequence

import numpy as np
from matplotlib.animation import FuncAnimation
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PatchCollection
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch
from numpy.typing import ArrayLike

from ..checks import is_integer, is_number
from ..plots import draw_path, draw_world, power_radius_m
from ..trajectories import Trajectory
from ..world import World

__all__ = ["draw_trajectory_frame", "trajectory_animation", "trajectory_html", "offline_html",
           "figure_png"]


def _check_frame(trajectory: Trajectory, t: int) -> None:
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
    _check_frame(trajectory, t)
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
    centres = world.grid.centres_m
    for step, origin, target in gusts:
        if step <= t:
            gust = FancyArrowPatch(centres[origin], centres[target], arrowstyle="-|>",
                                   mutation_scale=14, color="tab:cyan", linewidth=2.2,
                                   linestyle="--", zorder=5)
            ax.add_patch(gust)
            artists.append(gust)
    if t > 0:  # the circle of the power the UAV transmits with now (no power before step 1)
        current = Circle(world.grid.centres_m[cells[-1]], power_radius_m(world, powers[-1]),
                         facecolor="tab:purple", alpha=0.25, edgecolor="tab:purple", zorder=4)
        ax.add_patch(current)
        artists.append(current)
    info = trajectory.infos[t]
    power = f", {info['power_mw']:.0f} mW" if t else ""
    ax.set_title(f"step {t}/{len(trajectory)}: cell {info['cell']}{power}", fontsize=9)
    return artists


def trajectory_animation(world: World, trajectory: Trajectory, *, interval_ms: float = 500.0,
                         ue_positions_m: ArrayLike | None = None,
                         neighbour_ue_counts: ArrayLike | None = None,
                         gusts: Sequence[tuple[int, int, int]] = (),
                         figsize: tuple[float, float] = (5.0, 5.0),
                         dpi: int = 72) -> FuncAnimation:
    """A ``FuncAnimation`` with one frame per state of ``trajectory`` (T + 1 frames).

    ``ue_positions_m`` / ``neighbour_ue_counts`` may hold one entry per state (shape
    ``(T+1, n_ues, 2)`` / ``(T+1, n_cells)``) to replay moving UEs; ``gusts`` as in
    :func:`draw_trajectory_frame`.
    """
    _check_frame(trajectory, 0)
    if not (is_number(interval_ms) and interval_ms > 0):
        raise ValueError(f"interval_ms = {interval_ms!r} is invalid: expected a number > 0")
    n_frames = len(trajectory) + 1
    per_state = {}
    for name, value in (("ue_positions_m", ue_positions_m),
                        ("neighbour_ue_counts", neighbour_ue_counts)):
        if value is not None and len(value) != n_frames:
            raise ValueError(f"{name} has {len(value)} entries: expected one per state of "
                             f"the trajectory ({n_frames})")
        per_state[name] = value
    fig = Figure(figsize=figsize, dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()

    def update(t: int) -> list:
        ax.clear()
        return draw_trajectory_frame(
            ax, world, trajectory, t, gusts=gusts,
            **{k: (None if v is None else v[t]) for k, v in per_state.items()})

    return FuncAnimation(fig, update, frames=n_frames, interval=interval_ms, repeat=False)


_BUTTON_GLYPHS = {"fa-fast-backward": "\u23ee", "fa-step-backward": "\u23f4\u2759",
                  "fa-play fa-flip-horizontal": "\u25c0", "fa-pause": "\u23f8",
                  "fa-play": "\u25b6", "fa-step-forward": "\u2759\u23f5",
                  "fa-fast-forward": "\u23ed", "fa-minus": "\u2212", "fa-plus": "+"}
"""Unicode glyphs for the Font Awesome icons of matplotlib's player buttons."""


def offline_html(html: str) -> str:
    """``to_jshtml`` output that loads nothing from the internet: the Font Awesome stylesheet
    link (a CDN) is dropped and each button icon becomes a Unicode glyph."""
    html = re.sub(r"<link[^>]*font-awesome[^>]*>", "", html)
    return re.sub(r'<i class="fa ([a-z -]+)"></i>',
                  lambda m: _BUTTON_GLYPHS.get(m.group(1), m.group(1)), html)


def trajectory_html(world: World, trajectory: Trajectory, **kwargs: object) -> str:
    """Self-contained HTML + JavaScript player of ``trajectory`` (``to_jshtml``, no ffmpeg,
    nothing loaded from the internet: :func:`offline_html`).

    Keyword arguments go to :func:`trajectory_animation`.
    """
    animation = trajectory_animation(world, trajectory, **kwargs)  # type: ignore[arg-type]
    return offline_html(animation.to_jshtml())


def figure_png(fig: Figure, dpi: int = 80) -> bytes:
    """``fig`` rendered to PNG bytes on the Agg canvas (whatever the kernel's backend is)."""
    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()
