"""The results of section 4 drawn from an experiment
(:class:`~uavirl_edu.evaluation.ExperimentResult`), one method a line or a panel in the
registry's labels and colours (:mod:`uavirl_edu.evaluation.methods`): the metrics per step (Figs.
10, 11, 13), the hyper distance over
runs (Fig. 6), the paths after the gust (Fig. 12), the optimality gaps and the learners' regret.
Each function takes an ``ax`` and returns the artists it added; :mod:`uavirl_edu.reproduce`
composes them into the figures."""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from typing import Protocol

import numpy as np
from matplotlib.axes import Axes
from matplotlib.ticker import MaxNLocator

from ..evaluation import methods as registry
from ..evaluation import SCENARIOS, Episode, ExperimentResult, step_statistics
from ..sim.world import World
from .labels import CHANNEL_LABELS, METRIC_LABELS, METRIC_SCALE, METRIC_SHORT
from .world import draw_gust, draw_path, draw_world

__all__ = ["plot_step_metric", "plot_regret", "plot_hyper_distance_runs", "plot_paths",
           "plot_optimality_gaps", "GustFlown", "plot_gust_paths"]

COLOURS, LABELS = registry.COLOURS, registry.LABELS


def plot_step_metric(ax: Axes, result: ExperimentResult, channel: str, scenario: str,
                     metric: str, methods: Sequence[str] | None = None) -> list:
    """Mean and std over runs of ``metric`` at every step, one line per method (Figs. 10,
    11, 13; default: every method that ran except the optional paper settings). Methods are
    shifted a little sideways so their error bars stay readable."""
    if methods is None:
        methods = [m for m in result.config.methods if not registry.get(m).optional]
    artists = []
    width = 0.5 / max(len(methods), 1)
    scale = METRIC_SCALE[metric]
    for k, method in enumerate(methods):
        stats = result.step_stats(channel, scenario, method, metric)
        steps = np.arange(1, stats.mean.size + 1) + (k - (len(methods) - 1) / 2) * width
        artists.append(ax.errorbar(steps, stats.mean * scale, yerr=stats.std * scale,
                                   marker="o", ms=3, capsize=2, color=COLOURS[method],
                                   label=LABELS[method]))
    ax.set_xlabel("step")
    ax.set_ylabel(METRIC_LABELS[metric])
    ax.set_xticks(range(1, result.config.base_config.hop_limit + 1))
    ax.set_title(f"{METRIC_SHORT[metric]}, {scenario}, {CHANNEL_LABELS[channel]}", fontsize=9)
    return artists


def plot_regret(ax: Axes, result: ExperimentResult, channel: str) -> list:
    """The normalised regret of every IRL iteration's learner on its own reward w_i
    (:mod:`uavirl_edu.regret`; 0 = optimal for w_i, 1 = no better than random), for every
    learner of the experiment: from the source, every run thin and the mean over runs bold;
    averaged over every start cell, mean over runs dashed. Where the hyper distance of Fig. 6
    says how far a policy is from the expert, this says how well the inner RL step solved the
    reward it was given."""
    artists = []
    for learner in result.config.learners:
        records = result.irl_records(channel, learner)
        longest = max(r.n_iterations for r in records)
        source = np.full((len(records), longest), np.nan)
        starts = np.full((len(records), longest), np.nan)
        for k, record in enumerate(records):
            source[k, :record.n_iterations] = record.regrets
            starts[k, :record.n_iterations] = record.mean_regrets
            artists += ax.plot(np.arange(1, record.n_iterations + 1), record.regrets,
                               color=COLOURS[learner], alpha=0.2, lw=0.8)
        x = np.arange(1, longest + 1)
        artists += ax.plot(x, step_statistics(source).mean, color=COLOURS[learner], lw=2,
                           marker="o", label=f"{LABELS[learner]}, from the source")
        artists += ax.plot(x, step_statistics(starts).mean, color=COLOURS[learner], lw=1.5,
                           ls="--", label=f"{LABELS[learner]}, mean over start cells")
    artists.append(ax.axhline(0.0, color="k", lw=0.6))
    artists.append(ax.axhline(1.0, color="tab:gray", lw=0.8, ls=":", label="uniform random"))
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("IRL iteration")
    ax.set_ylabel("normalised regret on w_i")
    ax.set_title(f"Regret of each iteration's learner, {CHANNEL_LABELS[channel]}", fontsize=9)
    return artists


def plot_hyper_distance_runs(ax: Axes, result: ExperimentResult, channel: str) -> list:
    """Fig. 6: D per IRL iteration of every learner of the experiment (the paper settings
    too), every run thin and the mean over runs bold."""
    artists = []
    for learner in result.config.learners:
        records = result.irl_records(channel, learner)
        longest = max(r.n_iterations for r in records)
        table = np.full((len(records), longest), np.nan)
        for row, record in zip(table, records):
            row[:record.n_iterations] = record.hyper_distances
            artists += ax.plot(np.arange(1, record.n_iterations + 1), record.hyper_distances,
                               color=COLOURS[learner], alpha=0.2, lw=0.8)
        mean = step_statistics(table).mean
        artists += ax.plot(np.arange(1, longest + 1), mean, color=COLOURS[learner], lw=2,
                           marker="o", label=f"{LABELS[learner]} (mean of runs)")
    artists.append(ax.axhline(result.config.irl_epsilon, color="k", ls="--",
                              label=f"epsilon_IRL = {result.config.irl_epsilon:g}"))
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("IRL iteration")
    ax.set_ylabel("hyper distance D = |w . (mu_E - mu_i)|")
    ax.set_title(f"Hyper distance per IRL iteration, {CHANNEL_LABELS[channel]}", fontsize=9)
    return artists


def _faint(artists: list) -> list:
    """The artists of a path flown in fewer runs, made faint."""
    for artist in artists:
        artist.set_alpha(0.3)
    return artists


def plot_paths(ax: Axes, result: ExperimentResult, channel: str, scenario: str,
               method: str) -> list:
    """The paths ``method`` flew in ``scenario`` over the map (Fig. 12): the most frequent
    path bold with its power circles, the others thin; the gust as a dashed arrow."""
    setup = result.setups[channel]
    world = setup.env.world
    artists = draw_world(ax, world, show_ues=True)
    episodes = result.episodes(channel, scenario, method)
    counts = Counter(e.cells for e in episodes)
    (main_cells, main_count), *others = counts.most_common()
    for cells, _ in others:
        artists += _faint(draw_path(ax, world, cells, colour=COLOURS[method], show_uav=False))
    main = next(e for e in episodes if e.cells == main_cells)
    artists += draw_path(ax, world, main.cells, main.powers, colour=COLOURS[method])
    source = setup.env.config.source_cell
    if main.cells[0] != source:
        artists.append(draw_gust(ax, world, source, main.cells[0]))
    reached = sum(e.reached for e in episodes)
    ax.set_title(f"{LABELS[method]}, {scenario}: reached {reached}/{len(episodes)} runs;"
                 f"\nbold path flown in {main_count} run(s)", fontsize=9)
    return artists


def plot_optimality_gaps(ax: Axes, result: ExperimentResult, channel: str) -> list:
    """Mean and std over runs of the optimality gap of every method of the experiment (the
    paper settings too), both scenarios side by side."""
    artists = []
    methods = result.config.methods
    x = np.arange(len(methods))
    for k, scenario in enumerate(SCENARIOS):
        gaps = [result.optimality_gaps(channel, scenario, m) for m in methods]
        artists.append(ax.bar(x + (k - 0.5) * 0.38, [g.mean() for g in gaps], 0.38,
                              yerr=[g.std() for g in gaps], capsize=2, label=scenario))
    ax.set_xticks(x, [LABELS[m] for m in methods], rotation=30, ha="right", fontsize=8)
    ax.set_ylabel("optimality gap (return)")
    ax.set_title(CHANNEL_LABELS[channel], fontsize=9)
    ax.legend(fontsize=8)
    return artists


class GustFlown(Protocol):
    """One run's flight through a gust, as :func:`plot_gust_paths` reads it (e.g. a
    :class:`~uavirl_edu.widgets.wind_controls.GustFlight`): the measured ``episode``, the cell
    the gust struck in (``hit``) and the cell it pushed the UAV into (``landed``)."""

    episode: Episode
    hit: int | None
    landed: int | None

    def drawn_segments(self) -> tuple[tuple[list[int], list[int]], tuple[list[int], list[int]]]:
        """The (cells, power indices) before the gust and after it."""
        ...


def plot_gust_paths(ax: Axes, world: World, flights: Sequence[GustFlown], method: str) -> list:
    """The map with every run's flight of ``method`` through the gust (Fig. 12's layout): the
    most frequent path bold with its power circles, the others faint, each gust a dashed purple
    arrow from the cell it struck in to the cell it pushed the UAV into."""
    artists = draw_world(ax, world, show_ues=True)
    colour = COLOURS[method]
    counts = Counter((f.episode.cells, f.hit) for f in flights)
    (main_key, main_count), *others = counts.most_common()
    drawn = [next(f for f in flights if (f.episode.cells, f.hit) == key)
             for key, _ in others] + [next(f for f in flights
                                           if (f.episode.cells, f.hit) == main_key)]
    for k, flight in enumerate(drawn):
        bold = k == len(drawn) - 1
        (before, p_before), (after, p_after) = flight.drawn_segments()
        parts = []
        if len(before) > 1:
            parts += draw_path(ax, world, before, p_before if bold else None, colour=colour,
                               show_uav=False)
        parts += draw_path(ax, world, after, p_after if bold else None, colour=colour,
                           show_uav=bold)
        if flight.hit is not None and flight.hit != flight.landed:
            parts.append(draw_gust(ax, world, flight.hit, flight.landed, zorder=5))
        artists += parts if bold else _faint(parts)
    reached = sum(f.episode.reached for f in flights)
    ax.set_title(f"{LABELS[method]}: reached {reached}/{len(flights)} runs;\nbold path "
                 f"flown in {main_count} run(s)", fontsize=9)
    return artists
