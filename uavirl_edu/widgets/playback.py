"""Trajectory playback without Qt, Tk or ffmpeg: one frame function and a JavaScript animation.

:func:`~uavirl_edu.plots.draw_trajectory_frame` draws step ``t`` of any
:class:`~uavirl_edu.Trajectory` on an ``ax`` (the hex map of section 4.1's simulator, the path so
far as arrows, the power circles, the UAV); :func:`trajectory_animation` turns it into a
``FuncAnimation`` and :func:`trajectory_html` into self-contained HTML (``to_jshtml``) that a
notebook displays.
Figures are plain :class:`matplotlib.figure.Figure` objects on the Agg canvas, so nothing here
depends on (or changes) the kernel's matplotlib backend.
"""

from __future__ import annotations

import io
import re
from collections.abc import Sequence

from matplotlib.animation import FuncAnimation
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from .._internal.checks import is_number
from ..plots.flight import check_frame, draw_trajectory_frame
from ..sim.trajectories import Trajectory
from ..sim.world import World

__all__ = ["trajectory_animation", "trajectory_html", "offline_html", "figure_png"]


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
    check_frame(trajectory, 0)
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
