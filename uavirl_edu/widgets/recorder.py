"""Fly it yourself: record a demonstration by hand, as the paper's expert did.

The authors' code asked a person for each move and power at a console ``input()`` prompt and
printed a "suggested power" for the next cell. Here:

- :class:`DemonstrationRecorder` is the plain controller (no widgets): ``step``, ``undo``,
  ``suggested_power_index``, ``play_script``, ``to_trajectory`` and ``save_demonstration``.
  Tests and scripts drive it directly.
- :class:`RecorderApp` is the ipywidgets view: six direction buttons, a power selector that
  shows the suggestion, the live map in an ``Output`` widget, the per-step metrics, undo and
  "save demonstration". Every callback is a one-line adapter over a controller method.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ..sim.env import UAVEnv, decode_action, encode_action
from ..sim.trajectories import Trajectory, save_trajectories
from ..sim.world import MOVE_NAMES
from ..plots.flight import draw_trajectory_frame
from ..plots.labels import PANEL_METRICS
from .playback import figure_png
from .view import WidgetView

__all__ = ["AUTO_POWER", "DemonstrationRecorder", "RecorderApp", "suggested_power_mw"]

AUTO_POWER = -1
"""Power choice meaning "the suggested power of the cell the move leads to"."""

Listener = Callable[["DemonstrationRecorder"], None]


def suggested_power_mw(neighbour_ues: int, counts: Sequence[int],
                       powers_mw: Sequence[float]) -> float:
    """The authors' hint: ``P_min + (N_max - n) / (N_max - N_min) * (P_max - P_min)``.

    ``n`` is the neighbour-UE count of the cell, ``N_min``/``N_max`` the smallest and largest
    count over all cells: the full range over the sparsest neighbourhood, the minimum power over
    the densest. When every cell has the same count the hint is ``P_max`` (nothing to spare).
    """
    lo, hi = float(min(counts)), float(max(counts))
    p_min, p_max = float(min(powers_mw)), float(max(powers_mw))
    share = 1.0 if hi <= lo else (hi - float(neighbour_ues)) / (hi - lo)
    return p_min + share * (p_max - p_min)


class DemonstrationRecorder:
    """A hand-flown episode in ``env`` (default: the paper's world) with undo.

    ``start_cell`` defaults to the source; ``seed`` seeds every reset (and so the UE moves when
    ``config.ue_mobility`` is on), which makes :meth:`undo` an exact replay of the remaining
    actions. Listeners in :attr:`on_change` are called after every change (the view redraws).
    :attr:`demonstrations` collects the trajectories saved with :meth:`save_demonstration`.
    """

    def __init__(self, env: UAVEnv | None = None, *, start_cell: int | None = None,
                 seed: int = 0) -> None:
        self.env = env if env is not None else UAVEnv()
        if not (isinstance(seed, (int, np.integer)) and seed >= 0):
            raise ValueError(f"seed = {seed!r} is invalid: expected an integer >= 0")
        self.seed = int(seed)
        self.on_change: list[Listener] = []
        self.demonstrations: list[Trajectory] = []
        self.reset(start_cell)

    # -- the flight ---------------------------------------------------------------------------
    def reset(self, start_cell: int | None = None) -> None:
        """Start a new flight from ``start_cell`` (default: the source cell)."""
        cfg = self.env.config
        start = cfg.source_cell if start_cell is None else start_cell
        if not (isinstance(start, (int, np.integer)) and 0 <= start < cfg.n_cells):
            raise ValueError(f"start_cell = {start_cell!r} is invalid: expected a cell id in "
                             f"0..{cfg.n_cells - 1}")
        self.start_cell = int(start)
        self._replay([])

    def _replay(self, actions: Sequence[int]) -> None:
        obs, info = self.env.reset(seed=self.seed, options={"start_cell": self.start_cell})
        self._obs, self._infos, self._acts = [obs], [info], []
        self.terminated = self.truncated = False
        for action in actions:
            self._apply(action)
        self._notify()

    def _apply(self, action: int) -> None:
        obs, _, self.terminated, self.truncated, info = self.env.step(action)
        self._obs.append(obs)
        self._infos.append(info)
        self._acts.append(int(action))

    @property
    def done(self) -> bool:
        """True once the UAV reached the destination or used up the hop limit."""
        return self.terminated or self.truncated or \
            self.cell == self.env.config.destination_cell

    @property
    def cell(self) -> int:
        return int(self._infos[-1]["cell"])

    @property
    def info(self) -> dict[str, Any]:
        """The environment's info of the current state (metrics of section 4)."""
        return dict(self._infos[-1])

    @property
    def infos(self) -> list[dict[str, Any]]:
        """One info per state so far (T + 1): the per-step metrics."""
        return [dict(info) for info in self._infos]

    @property
    def actions(self) -> tuple[int, ...]:
        return tuple(self._acts)

    def _move_index(self, move: int | str) -> int:
        if isinstance(move, str):
            if move not in MOVE_NAMES:
                raise ValueError(f"move = {move!r} is invalid: expected one of "
                                 f"{list(MOVE_NAMES)} or 0..{len(MOVE_NAMES) - 1}")
            return MOVE_NAMES.index(move)
        if not (isinstance(move, (int, np.integer)) and 0 <= move < len(MOVE_NAMES)):
            raise ValueError(f"move = {move!r} is invalid: expected one of {list(MOVE_NAMES)} "
                             f"or 0..{len(MOVE_NAMES) - 1}")
        return int(move)

    def target_cell(self, move: int | str) -> int:
        """The cell ``move`` leads to from the current cell (the same cell off the grid)."""
        return self.env.world.grid.move(self.cell, self._move_index(move))

    def step(self, move: int | str, power_index: int = AUTO_POWER) -> dict[str, Any]:
        """Fly ``move`` (0..5 or a name of ``MOVE_NAMES``) with ``power_index`` (default: the
        suggested power of the cell it leads to); returns the new state's info."""
        if self.done:
            raise RuntimeError("the flight has ended: undo() the last step or reset()")
        move = self._move_index(move)
        if power_index == AUTO_POWER:
            power_index = self.suggested_power_index(self.target_cell(move))
        action = encode_action(move, power_index, self.env.config.n_powers)
        self._apply(action)
        self._notify()
        return self.info

    def undo(self) -> bool:
        """Take back the last step (replays the others exactly); False if there is none."""
        if not self._acts:
            return False
        self._replay(self._acts[:-1])
        return True

    def play_script(self,
                    actions: Iterable[int | tuple[int | str, int]]) -> "DemonstrationRecorder":
        """Fly a scripted list of joint action ids or ``(move, power_index)`` pairs from the
        current state (e.g. ``recorder.play_script(expert.plan().actions)``)."""
        for item in actions:
            if isinstance(item, tuple):
                self.step(*item)
            else:
                move, power = decode_action(int(item), self.env.config.n_powers)
                self.step(move, power)
        return self

    # -- the hint -----------------------------------------------------------------------------
    def suggested_power_mw(self, cell: int) -> float:
        """The authors' suggested power for ``cell`` (:func:`suggested_power_mw`)."""
        counts = self.env.world.tables.neighbour_ue_counts
        if not (isinstance(cell, (int, np.integer)) and 0 <= cell < counts.size):
            raise ValueError(f"cell = {cell!r} is invalid: expected a cell id in "
                             f"0..{counts.size - 1}")
        return suggested_power_mw(int(counts[cell]), counts.tolist(),
                                  self.env.config.powers_mw)

    def suggested_power_index(self, cell: int) -> int:
        """Index of the available power nearest to the suggestion (lower power on ties)."""
        powers = np.asarray(self.env.config.powers_mw)
        return int(np.argmin(np.abs(powers - self.suggested_power_mw(cell))))

    # -- results ------------------------------------------------------------------------------
    def to_trajectory(self) -> Trajectory:
        """The flight so far as a :class:`~uavirl_edu.Trajectory`."""
        return Trajectory(np.array(self._obs), np.array(self._acts, dtype=np.int64),
                          tuple(self.infos), terminal=bool(self.terminated))

    def save_demonstration(self, path: str | os.PathLike | None = None) -> Trajectory:
        """Add the flight to :attr:`demonstrations`; with ``path``, write them all there
        (:func:`~uavirl_edu.save_trajectories`, atomic). Returns the new trajectory."""
        trajectory = self.to_trajectory()
        if len(trajectory) == 0:
            raise ValueError("the flight has no steps yet: nothing to save")
        self.demonstrations.append(trajectory)
        if path is not None:
            save_trajectories(path, self.demonstrations)
        self._notify()
        return trajectory

    def _notify(self) -> None:
        for listener in self.on_change:
            listener(self)


# -- drawing and the view ---------------------------------------------------------------------
def draw_recorder_figure(fig: Figure, recorder: DemonstrationRecorder) -> None:
    """The map with the flight so far (clears ``fig`` first)."""
    fig.clear()
    ax = fig.add_subplot()
    trajectory = recorder.to_trajectory()
    draw_trajectory_frame(ax, recorder.env.world, trajectory, len(trajectory))


def metrics_table_html(recorder: DemonstrationRecorder) -> str:
    """Per-step metrics of the flight as an HTML table (one row per state)."""
    head = ["step", "cell", "power (mW)", "neighbour UEs"] + [
        label for label, _ in PANEL_METRICS.values()]
    rows = []
    for t, info in enumerate(recorder.infos):
        power = f"{info['power_mw']:.0f}" if t else "-"
        values = [str(t), str(info["cell"]), power, str(info["neighbour_ues"])]
        values += [f"{info[key] * scale:.3f}" for key, (_, scale) in PANEL_METRICS.items()]
        rows.append("".join(f"<td>{v}</td>" for v in values))
    header = "".join(f"<th>{h}</th>" for h in head)
    body = "".join(f"<tr>{row}</tr>" for row in rows)
    return f"<table style='font-size:11px'><tr>{header}</tr>{body}</table>"


class RecorderApp(WidgetView):
    """The recorder in the notebook: ``display(RecorderApp())``.

    ``script`` (joint actions or ``(move, power)`` pairs) is flown at start;
    ``save_path`` pre-fills the file the "save demonstration" button writes to (empty: keep the
    demonstration in memory only). Other keyword arguments go to the controller.
    """

    def __init__(self, recorder: DemonstrationRecorder | None = None, *,
                 script: Iterable[int | tuple[int | str, int]] = (),
                 save_path: str | os.PathLike | None = None, **kwargs: Any) -> None:
        import ipywidgets as W

        r = self.recorder = recorder if recorder is not None else DemonstrationRecorder(**kwargs)
        powers = r.env.config.powers_mw
        self.figure = Figure(figsize=(5.2, 5.2))
        self.move_buttons = [W.Button(description=name, layout=W.Layout(width="150px"))
                             for name in MOVE_NAMES]
        self.power = W.Dropdown(options=[("suggested", AUTO_POWER)]
                                + [(f"{p:.0f} mW", i) for i, p in enumerate(powers)],
                                value=AUTO_POWER, description="power")
        self.hint = W.HTML()
        self.undo_button = W.Button(description="undo", icon="undo")
        self.reset_button = W.Button(description="new flight", icon="refresh")
        self.path = W.Text(value="" if save_path is None else str(save_path),
                           description="file", placeholder="demos.npz (optional)")
        self.save_button = W.Button(description="save demonstration", icon="save")
        self.status = W.HTML()
        self.message = W.HTML()
        self.map = W.Image(format="png")
        self.metrics = W.HTML()
        self.last_saved: Trajectory | None = None

        for index, button in enumerate(self.move_buttons):  # thin adapters
            button.on_click(lambda _, m=index: self._guard(r.step, m, self.power.value))
        self.undo_button.on_click(lambda _: self._guard(r.undo))
        self.reset_button.on_click(lambda _: self._guard(r.reset, r.start_cell))
        self.save_button.on_click(lambda _: self._guard(self.save))
        self._guard(r.play_script, script)  # before listening: one redraw at the end
        r.on_change.append(lambda _: self.redraw())

        self.widget = W.VBox([
            W.HBox([W.VBox([W.HBox(self.move_buttons[5:] + self.move_buttons[:2]),
                            W.HBox(self.move_buttons[4:1:-1])]), W.VBox([self.power, self.hint])]),
            W.HBox([self.undo_button, self.reset_button, self.path, self.save_button]),
            W.HBox([self.status, self.message]),
            W.HBox([self.map, self.metrics]),
        ])
        self.redraw()

    def _guard(self, method: Callable[..., Any], *args: Any) -> None:
        """Call a controller method; show a refused action in the message line."""
        self.message.value = ""
        try:
            method(*args)
        except (RuntimeError, ValueError) as error:
            self.message.value = f"<span style='color:#b00'>{error}</span>"

    def save(self) -> None:
        """Save the flight (to the file in the text box, if any)."""
        path = self.path.value.strip() or None
        self.last_saved = self.recorder.save_demonstration(path)
        where = f" to {path}" if path else ""
        self.message.value = (f"saved demonstration {len(self.recorder.demonstrations)}"
                              f" ({len(self.last_saved)} steps){where}")

    def redraw(self) -> None:
        """Refresh the buttons' hints, the map and the metrics from the controller."""
        r = self.recorder
        powers = r.env.config.powers_mw
        for index, button in enumerate(self.move_buttons):
            target = r.target_cell(index)
            hint = powers[r.suggested_power_index(target)]
            button.description = f"{MOVE_NAMES[index]} → {target} ({hint:.0f} mW)"
            button.disabled = r.done
        counts = r.env.world.tables.neighbour_ue_counts
        self.hint.value = (f"cell {r.cell}: {counts[r.cell]} neighbour UEs, suggested "
                           f"{powers[r.suggested_power_index(r.cell)]:.0f} mW "
                           f"({r.suggested_power_mw(r.cell):.0f} mW before rounding)")
        self.undo_button.disabled = not r.actions
        state = ("reached the destination" if r.terminated else
                 "hop limit used up" if r.done else "flying")
        self.status.value = f"step {len(r.actions)} of {r.env.config.hop_limit}: {state}"
        draw_recorder_figure(self.figure, r)
        self.map.value = figure_png(self.figure)
        self.metrics.value = metrics_table_html(r)

