"""Chapter 9 in the notebook: a gust of wind where and when you choose (section 4.6).

Section 4.6 of the paper pushes the UAV from the source cell into cell 5 before its first step
and flies every method from there (Fig. 12 the paths, Fig. 13 the metrics). :class:`WindGust`
is the plain controller: it holds an :class:`~uavirl_edu.evaluation.ExperimentResult` with its
trained policies and a gust (the cell the UAV starts in, the step after which the gust
strikes, the direction it blows), flies the chosen method of every run through it
(:func:`gust_rollout`) and draws the paths on the map beside the exact expert's, with the
distance per step. :class:`WindGustView` is the thin ipywidgets adapter.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .._internal.checks import is_integer
from ..sim.env import UAVEnv
from ..evaluation import METHOD_LABELS, Episode, ExperimentResult, episode_from_trajectory
from ..plots.labels import CHANNEL_LABELS
from ..plots.section4 import plot_gust_paths, plot_step_metric
from ..sim.policies import Policy
from ..reproduce import arrival_summary, count_text
from ..sim.trajectories import Trajectory, rollout
from ..sim.wind import Gust
from ..sim.world import MOVE_NAMES, MOVES
from .playback import figure_png
from .view import WidgetView

__all__ = ["GustFlight", "gust_rollout", "WindGust", "WindGustView"]


@dataclass(frozen=True)
class GustFlight:
    """One run's flight through the gust: the run's ``seed``, the measured ``episode``, the
    cell the gust struck in (``hit``) and the cell it pushed the UAV into (``landed``; equal
    to ``hit`` when the push would leave the map), both None when the flight had ended before
    the gust came; ``step`` is the number of steps flown when it struck."""

    seed: int
    episode: Episode
    hit: int | None
    landed: int | None
    step: int

    def drawn_segments(self) -> tuple[tuple[list[int], list[int]], tuple[list[int], list[int]]]:
        """The path before the gust (ending in the cell it struck in) and after it (starting in
        the cell it landed in), as (cells, power indices) pairs; no gust: all of it after."""
        cells, powers = list(self.episode.cells), list(self.episode.powers)
        if self.hit is None:
            return ([], []), (cells, powers)
        k = self.step
        return ((cells[:k] + [self.hit], powers[:k + 1]), (cells[k:], powers[k:]))


def gust_rollout(env: UAVEnv, policy: Policy, *, start_cell: int, gust_step: int,
                 direction: str, seed: int | None = None
                 ) -> tuple[Trajectory, int | None, int | None]:
    """Fly ``policy`` from ``start_cell``; after ``gust_step`` steps (0: before the first) a
    gust pushes the UAV one cell towards ``direction`` (:meth:`~uavirl_edu.sim.env.UAVEnv.push`:
    no hop is used; off the map the UAV stays), then the policy flies on to the end.

    Returns the trajectory (the pushed state replaces the state the gust struck in, as in
    :func:`~uavirl_edu.expert.demonstrate`), the cell struck and the cell landed in (both
    None when the episode ended before the gust). ``start_cell`` = source, ``gust_step`` = 0
    and the direction of cell 5 is the paper's wind scenario.
    """
    gusty = Gust(env, gust_step, direction)
    trajectory = rollout(gusty, policy, start_cell=int(start_cell), seed=seed)
    return trajectory, gusty.hit, gusty.landed


class WindGust:
    """A gust and a method of ``result`` (an experiment with its trained policies, from
    :func:`~uavirl_edu.evaluation.run_experiment`), flown in every run of one channel.

    The default gust is the paper's (section 4.6): from the source cell, before the first
    step, into ``result.config.wind_cell``.
    """

    def __init__(self, result: ExperimentResult, method: str = "irl_dqn",
                 channel: str | None = None) -> None:
        self.result = result
        runs = next(iter(result.runs.values()))
        self.methods = tuple(m for m in result.config.methods
                             if all(m in run.policies for run in runs))
        if not self.methods:
            raise ValueError("result is invalid: it holds no trained policies (expected the "
                             "result of run_experiment, not one read from results.json)")
        self.method = self.channel = ""
        self.start_cell = self.gust_step = 0
        self.direction = MOVE_NAMES[0]
        self.set_method(method)
        self.set_channel(channel if channel is not None else next(iter(result.runs)))
        self.paper_gust()

    # -- settings ------------------------------------------------------------------------------
    @property
    def channels(self) -> tuple[str, ...]:
        return tuple(self.result.runs)

    @property
    def env(self) -> UAVEnv:
        return self.result.setups[self.channel].env

    @property
    def start_cells(self) -> tuple[int, ...]:
        """Every cell the UAV can start in (all but the destination)."""
        cfg = self.result.config.base_config
        return tuple(c for c in range(cfg.n_cells) if c != cfg.destination_cell)

    def set_method(self, name: str) -> None:
        """One of :attr:`methods`, the methods of the experiment with a trained policy."""
        if name not in self.methods:
            raise ValueError(f"method = {name!r} is invalid: expected one of "
                             f"{list(self.methods)}")
        self.method = name

    def set_channel(self, name: str) -> None:
        """One of the channels the experiment ran."""
        if name not in self.channels:
            raise ValueError(f"channel = {name!r} is invalid: expected one of "
                             f"{list(self.channels)}")
        self.channel = name

    def set_start_cell(self, cell: int) -> None:
        """The cell the UAV starts in: any of :attr:`start_cells`."""
        if not is_integer(cell) or int(cell) not in self.start_cells:
            n = self.result.config.base_config.n_cells
            raise ValueError(f"start_cell = {cell!r} is invalid: expected a cell id in "
                             f"0..{n - 1} other than the destination "
                             f"{self.result.config.base_config.destination_cell}")
        self.start_cell = int(cell)

    def set_gust_step(self, step: int) -> None:
        """The steps flown before the gust strikes: 0 (before the first) .. hop_limit - 1."""
        limit = self.result.config.base_config.hop_limit
        if not is_integer(step) or not 0 <= int(step) < limit:
            raise ValueError(f"gust_step = {step!r} is invalid: expected an integer in "
                             f"0..{limit - 1} (steps flown before the gust; hop_limit = "
                             f"{limit})")
        self.gust_step = int(step)

    def set_direction(self, name: str) -> None:
        """Where the gust blows, a move name of :data:`~uavirl_edu.sim.world.MOVE_NAMES`."""
        if name not in MOVE_NAMES:
            raise ValueError(f"direction = {name!r} is invalid: expected one of "
                             f"{list(MOVE_NAMES)}")
        self.direction = name

    def paper_gust(self) -> None:
        """Section 4.6's gust: from the source, before the first step, into the wind cell."""
        cfg = self.result.config
        source = cfg.base_config.source_cell
        neighbours = self.env.world.grid.neighbours(source)
        self.start_cell, self.gust_step = source, 0
        self.direction = next(m for m, c in neighbours.items() if c == cfg.wind_cell)

    # -- flying --------------------------------------------------------------------------------
    def flights(self, method: str | None = None) -> list[GustFlight]:
        """Every run's flight of ``method`` (default: the chosen one) through the gust."""
        method = self.method if method is None else method
        if method not in self.methods:
            raise ValueError(f"method = {method!r} is invalid: expected one of "
                             f"{list(self.methods)}")
        setup = self.result.setups[self.channel]
        out = []
        for run in self.result.runs[self.channel]:
            trajectory, hit, landed = gust_rollout(
                setup.env, run.policies[method], start_cell=self.start_cell,
                gust_step=self.gust_step, direction=self.direction, seed=run.seed)
            out.append(GustFlight(run.seed, episode_from_trajectory(setup.env, trajectory,
                                                                    setup.scoring),
                                  hit, landed, self.gust_step))
        return out

    def gusted_result(self, flown: dict[str, Sequence[GustFlight]]) -> ExperimentResult:
        """The experiment (this channel only) with its wind scenario replaced by the flights
        ``flown[method]`` of :meth:`flights`, so the drawing functions of
        :mod:`uavirl_edu.plots.section4` apply to them."""
        runs = [replace(run, episodes={**run.episodes,
                                       "wind": {m: f[k].episode for m, f in flown.items()}})
                for k, run in enumerate(self.result.runs[self.channel])]
        return replace(self.result, runs={self.channel: runs})

    def describe(self) -> str:
        """The gust in words."""
        target = self.env.world.grid.move(self.start_cell, MOVES[self.direction])
        when = ("before the first step" if self.gust_step == 0 else
                f"after step {self.gust_step}")
        where = (f"from cell {self.start_cell} into cell {target}" if self.gust_step == 0 else
                 "into the neighbour on that side of wherever the UAV is")
        return (f"start in cell {self.start_cell}; a gust towards {self.direction} {when}, "
                f"{where} ({CHANNEL_LABELS[self.channel]})")

    def rows(self, flights: Sequence[GustFlight] | None = None) -> list[tuple[int, str, str]]:
        """Per run: the seed, what the gust did, and where the flight ended."""
        flights = self.flights() if flights is None else flights
        out = []
        for f in flights:
            gust = ("none (the flight had ended)" if f.hit is None else
                    f"cell {f.hit} -> cell {f.landed}" if f.hit != f.landed else
                    f"cell {f.hit}: off the map, stayed")
            arrival = ("never" if f.episode.arrival_step is None else
                       f"step {f.episode.arrival_step}")
            out.append((f.seed, gust, arrival))
        return out

    def summary(self, flights: Sequence[GustFlight] | None = None) -> str:
        """How many runs reach the destination, with the 95 % Wilson interval, and when."""
        flights = self.flights() if flights is None else flights
        k = sum(f.episode.reached for f in flights)
        _, when = arrival_summary([f.episode.arrival_step for f in flights])
        return (f"{METHOD_LABELS[self.method]} reaches the destination in "
                f"{count_text(k, len(flights))} runs ({when})")

    def table_html(self, flights: Sequence[GustFlight] | None = None) -> str:
        """:meth:`summary` and :meth:`rows` as HTML."""
        flights = self.flights() if flights is None else flights
        body = "".join(f"<tr><td>{seed}</td><td>{gust}</td><td>{arrival}</td></tr>"
                       for seed, gust, arrival in self.rows(flights))
        return (f"<p>{self.summary(flights)}</p><table><tr><th>run (seed)</th><th>gust</th>"
                "<th>reaches the destination</th></tr>" + body + "</table>")

    def draw(self, fig: Figure, flights: Sequence[GustFlight] | None = None) -> list[Axes]:
        """The chosen method's paths, the exact expert's, and the distance to the destination
        per step of both (mean and std over runs), on ``fig`` (cleared first)."""
        fig.clear()
        axes = fig.subplots(1, 3, width_ratios=(1, 1, 1.2))
        flown = {self.method: list(self.flights() if flights is None else flights)}
        if self.method != "expert":
            flown["expert"] = self.flights("expert")
        world = self.env.world
        for ax, method in zip(axes[:2], (self.method, "expert")):
            plot_gust_paths(ax, world, flown[method], method)
        plot_step_metric(axes[2], self.gusted_result(flown), self.channel, "wind",
                         "distance_to_destination", tuple(flown))
        axes[2].set_title(f"distance after this gust, {CHANNEL_LABELS[self.channel]}",
                          fontsize=9)
        axes[2].legend(fontsize=7)
        fig.suptitle(self.describe(), fontsize=10)
        return list(axes)


class WindGustView(WidgetView):
    """``display(WindGustView(WindGust(result)))``: the method, channel, start cell, gust step
    and direction, a button for the paper's gust, the map and the table of arrivals."""

    def __init__(self, controls: WindGust) -> None:
        import ipywidgets as W

        c = self.controls = controls
        self.figure = Figure(figsize=(14, 4.8), layout="constrained")
        self.method = W.Dropdown(options=[(METHOD_LABELS[m], m) for m in c.methods],
                                 value=c.method, description="method")
        self.channel = W.ToggleButtons(options=c.channels, value=c.channel,
                                       description="channel")
        self.start_cell = W.Dropdown(options=c.start_cells, value=c.start_cell,
                                     description="start cell")
        limit = c.result.config.base_config.hop_limit
        self.gust_step = W.IntSlider(value=c.gust_step, min=0, max=limit - 1,
                                     description="gust after step")
        self.direction = W.ToggleButtons(options=MOVE_NAMES, value=c.direction,
                                         description="gust towards")
        self.paper = W.Button(description="the paper's gust", tooltip="section 4.6: from the "
                              "source, before the first step, into the wind cell")
        self.image = W.Image(format="png")
        self.table = W.HTML()
        self.message = W.HTML()
        self._syncing = False
        for widget, setter in ((self.method, c.set_method), (self.channel, c.set_channel),
                               (self.start_cell, c.set_start_cell),
                               (self.gust_step, c.set_gust_step),
                               (self.direction, c.set_direction)):
            widget.observe(lambda ch, setter=setter: self._then_redraw(setter, ch),
                           names="value")
        self.paper.on_click(lambda _: self._paper())
        self.widget = W.VBox([W.HBox([W.VBox([self.method, self.start_cell, self.gust_step]),
                                      W.VBox([self.channel, self.direction, self.paper])]),
                              self.message, self.image, self.table])
        self.redraw()

    def _then_redraw(self, setter: Any, change: dict) -> None:
        if self._syncing:
            return
        try:
            setter(change["new"])
        except ValueError as err:
            self.message.value = f"<b>{err}</b>"
            return
        self.message.value = ""
        self.redraw()

    def _paper(self) -> None:
        self.controls.paper_gust()
        self._syncing = True
        try:
            self.start_cell.value = self.controls.start_cell
            self.gust_step.value = self.controls.gust_step
            self.direction.value = self.controls.direction
        finally:
            self._syncing = False
        self.message.value = ""
        self.redraw()

    def redraw(self) -> None:
        flights = self.controls.flights()
        self.controls.draw(self.figure, flights)
        self.image.value = figure_png(self.figure)
        self.table.value = self.controls.table_html(flights)
