"""The figures of section 4 (:data:`FIGURES`, named by the paper's figure numbers) and the
drawing functions behind them; each drawing function takes an ``ax`` (as
:mod:`uavirl_edu.plots` does) so notebooks and the evaluation widgets reuse them."""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator
from numpy.typing import NDArray

from .. import methods as registry
from ..evaluation import (METHOD_LABELS, SCENARIOS, STEP_METRICS, ExperimentResult,
                         step_statistics)
from .claims import CHANNEL_LABELS, MAIN_CHANNEL
from .counts import _trained_learners, _training_curves


METRIC_LABELS = {
    "throughput_bps": "throughput (Mbit/s)",
    "interference_mw": "interference on neighbour UEs (uW)",
    "distance_to_destination": "distance to destination (hops)",
}
_METRIC_SCALE = {"throughput_bps": 1e-6, "interference_mw": 1e3, "distance_to_destination": 1.0}
_SHORT = {"throughput_bps": "throughput", "interference_mw": "interference",
          "distance_to_destination": "distance"}
COLOURS = registry.COLOURS
"""One colour per registered method (:data:`uavirl_edu.methods.COLOURS`)."""


# -- drawing (each function takes an ax) --------------------------------------------------------
def plot_step_metric(ax: Axes, result: ExperimentResult, channel: str, scenario: str,
                     metric: str, methods: Sequence[str] | None = None) -> list:
    """Mean and std over runs of ``metric`` at every step, one line per method (Figs. 10,
    11, 13; default: every method that ran except the optional paper settings). Methods are
    shifted a little sideways so their error bars stay readable."""
    if methods is None:
        methods = [m for m in result.config.methods if not registry.get(m).optional]
    artists = []
    width = 0.5 / max(len(methods), 1)
    for k, method in enumerate(methods):
        stats = result.step_stats(channel, scenario, method, metric)
        steps = np.arange(1, stats.mean.size + 1) + (k - (len(methods) - 1) / 2) * width
        scale = _METRIC_SCALE[metric]
        artists.append(ax.errorbar(steps, stats.mean * scale, yerr=stats.std * scale,
                                   marker="o", ms=3, capsize=2, color=COLOURS[method],
                                   label=METHOD_LABELS[method]))
    ax.set_xlabel("step")
    ax.set_ylabel(METRIC_LABELS[metric])
    ax.set_xticks(range(1, result.config.base_config.hop_limit + 1))
    ax.set_title(f"{_SHORT[metric]}, {scenario}, {CHANNEL_LABELS[channel]}", fontsize=9)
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
                           marker="o", label=f"{METHOD_LABELS[learner]}, from the source")
        artists += ax.plot(x, step_statistics(starts).mean, color=COLOURS[learner], lw=1.5,
                           ls="--", label=f"{METHOD_LABELS[learner]}, mean over start cells")
    artists.append(ax.axhline(0.0, color="k", lw=0.6))
    artists.append(ax.axhline(1.0, color="tab:gray", lw=0.8, ls=":", label="uniform random"))
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("IRL iteration")
    ax.set_ylabel("normalised regret on w_i")
    ax.set_title(f"Regret of each iteration's learner, {CHANNEL_LABELS[channel]}", fontsize=9)
    return artists


def plot_hyper_distance(ax: Axes, result: ExperimentResult, channel: str) -> list:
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
                           marker="o", label=f"{METHOD_LABELS[learner]} (mean of runs)")
    artists.append(ax.axhline(result.config.irl_epsilon, color="k", ls="--",
                              label=f"epsilon_IRL = {result.config.irl_epsilon:g}"))
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("IRL iteration")
    ax.set_ylabel("hyper distance D = |w . (mu_E - mu_i)|")
    ax.set_title(f"Hyper distance per IRL iteration, {CHANNEL_LABELS[channel]}", fontsize=9)
    return artists


def plot_reward_convergence(ax: Axes, result: ExperimentResult, channel: str, learner: str,
                            iteration: int, run: int = 0) -> list:
    """Figs. 7 and 8: accumulated reward per training episode at one IRL iteration (1-based)
    of one run, raw and as a moving average of 1 % of the episodes."""
    record = result.irl_records(channel, learner)[run]
    ax.set_xlabel("training episode")
    ax.set_ylabel("accumulated reward")
    ax.set_title(f"{METHOD_LABELS[learner]}, iteration {iteration} (seed "
                 f"{result.runs[channel][run].seed})", fontsize=9)
    if iteration > record.n_iterations:
        return [ax.text(0.5, 0.5, f"IRL stopped after {record.n_iterations} iteration(s)",
                        transform=ax.transAxes, ha="center")]
    returns = record.episode_returns[iteration - 1]
    window = max(1, returns.size // 100)
    smooth = np.convolve(returns, np.ones(window) / window, mode="valid")
    return (ax.plot(returns, color=COLOURS[learner], alpha=0.25, lw=0.5)
            + ax.plot(np.arange(smooth.size) + window - 1, smooth, color=COLOURS[learner],
                      lw=1.5, label=f"moving average ({window} episodes)"))


def plot_training_metric(ax: Axes, result: ExperimentResult, channel: str, metric: str) -> list:
    """Fig. 9: a metric of every training episode of the returned IRL policy, mean over runs
    (in 100 blocks of episodes) with a one-std band, for every learner of the experiment,
    against the share of the training done (the learners' budgets differ)."""
    artists = []
    for learner in _trained_learners(result.config):
        curves = _training_curves(result, channel, learner)[metric]
        mean, std = curves["mean"] * _METRIC_SCALE[metric], curves["std"] * _METRIC_SCALE[metric]
        x = (np.arange(mean.size) + 0.5) * 100.0 / mean.size  # learners' budgets differ
        artists += ax.plot(x, mean, color=COLOURS[learner], label=METHOD_LABELS[learner])
        artists.append(ax.fill_between(x, mean - std, mean + std, color=COLOURS[learner],
                                       alpha=0.2))
    ax.set_xlabel("training episodes done (%)")
    ax.set_ylabel(METRIC_LABELS[metric].replace("(", "per step (") if metric != 
                  "distance_to_destination" else "final " + METRIC_LABELS[metric])
    ax.set_title(f"training: {_SHORT[metric]}, {CHANNEL_LABELS[channel]}", fontsize=9)
    return artists


def plot_paths(ax: Axes, result: ExperimentResult, channel: str, scenario: str,
               method: str) -> list:
    """The paths ``method`` flew in ``scenario`` over the map (Fig. 12): the most frequent
    path bold with its power circles, the others thin; the gust as a dashed arrow."""
    from matplotlib.patches import FancyArrowPatch

    from ..plots import draw_path, draw_world

    setup = result.setups[channel]
    world = setup.env.world
    artists = draw_world(ax, world, show_ues=True)
    episodes = result.episodes(channel, scenario, method)
    counts = Counter(e.cells for e in episodes)
    (main_cells, main_count), *others = counts.most_common()
    for cells, _ in others:
        faint = draw_path(ax, world, cells, colour=COLOURS[method], show_uav=False)
        for artist in faint:
            artist.set_alpha(0.3)
        artists += faint
    main = next(e for e in episodes if e.cells == main_cells)
    artists += draw_path(ax, world, main.cells, main.powers, colour=COLOURS[method])
    source = setup.env.config.source_cell
    if main.cells[0] != source:
        centres = world.grid.centres_m
        gust = FancyArrowPatch(centres[source], centres[main.cells[0]], arrowstyle="-|>",
                               mutation_scale=14, color="tab:purple", ls="--", lw=1.5)
        ax.add_patch(gust)
        artists.append(gust)
    reached = sum(e.reached for e in episodes)
    ax.set_title(f"{METHOD_LABELS[method]}, {scenario}: reached {reached}/{len(episodes)} runs;"
                 f"\nbold path flown in {main_count} run(s)", fontsize=9)
    return artists


# -- the figures --------------------------------------------------------------------------------
def _figure(n_rows: int, n_cols: int, title: str, size: tuple[float, float] = (4.2, 3.3)
            ) -> tuple[Figure, NDArray]:
    fig = Figure(figsize=(size[0] * n_cols, size[1] * n_rows + 0.6), layout="constrained")
    axes = np.atleast_2d(fig.subplots(n_rows, n_cols, squeeze=False))
    fig.suptitle(title)
    return fig, axes


def _legend_below(fig: Figure, ax: Axes, max_columns: int = 6) -> None:
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center",
               ncol=min(len(labels), max_columns), fontsize=8)


FIGURES = (
    "fig06_hyper_distance", "fig07_qlearning_reward_convergence", "fig08_dqn_reward_convergence",
    "fig09_training_phase", "fig10_nominal_throughput_interference", "fig11_nominal_distance",
    "fig12_wind_paths", "fig13_wind_metrics", "optimality_gaps", "regret_per_iteration",
)
"""The PNG files :func:`reproduce` writes (the paper's figure numbers; the last two are
ours)."""

_WIND_METHODS = ("expert", "irl_qlearning", "irl_dqn", "irl_planner", "maxent_planner", "bc",
                 "shortest_path")


def make_figures(result: ExperimentResult) -> dict[str, Figure]:
    """Every figure of :data:`FIGURES`, keyed by file stem."""
    channels = list(result.runs)
    main = MAIN_CHANNEL if MAIN_CHANNEL in channels else channels[0]
    n = result.config.n_runs
    figs: dict[str, Figure] = {}

    fig, axes = _figure(1, len(channels), f"Fig. 6: hyper distance D per IRL iteration ({n} "
                        "runs; thin lines: single runs)")
    for ax, channel in zip(axes[0], channels):
        plot_hyper_distance(ax, result, channel)
    _legend_below(fig, axes[0, 0])
    figs["fig06_hyper_distance"] = fig

    for stem, learner, number in (("fig07_qlearning_reward_convergence", "irl_qlearning", 7),
                                  ("fig08_dqn_reward_convergence", "irl_dqn", 8)):
        fig, axes = _figure(1, 3, f"Fig. {number}: accumulated reward per training episode of "
                            f"{METHOD_LABELS[learner]} at IRL iterations 1-3 "
                            f"({CHANNEL_LABELS[main]})")
        for k, ax in enumerate(axes[0], start=1):
            plot_reward_convergence(ax, result, main, learner, k)
        figs[stem] = fig

    fig, axes = _figure(len(channels), 3, "Fig. 9: throughput, interference and final "
                        "distance of the training episodes of the returned IRL policy "
                        f"(mean and std over {n} runs)")
    for row, channel in zip(axes, channels):
        for ax, metric in zip(row, STEP_METRICS):
            plot_training_metric(ax, result, channel, metric)
    _legend_below(fig, axes[0, 0])
    figs["fig09_training_phase"] = fig

    fig, axes = _figure(len(channels), 2, "Fig. 10: throughput and interference per step, "
                        f"nominal scenario (mean and std over {n} runs)")
    for row, channel in zip(axes, channels):
        for ax, metric in zip(row, STEP_METRICS[:2]):
            plot_step_metric(ax, result, channel, "nominal", metric)
    _legend_below(fig, axes[0, 0])
    figs["fig10_nominal_throughput_interference"] = fig

    fig, axes = _figure(1, len(channels), "Fig. 11: distance to the destination per step, "
                        f"nominal scenario (mean and std over {n} runs)")
    for ax, channel in zip(axes[0], channels):
        plot_step_metric(ax, result, channel, "nominal", "distance_to_destination")
    _legend_below(fig, axes[0, 0])
    figs["fig11_nominal_distance"] = fig

    fig, axes = _figure(1, 4, f"Fig. 12: paths after a gust pushes the UAV from cell "
                        f"{result.config.base_config.source_cell} into cell "
                        f"{result.config.wind_cell} ({CHANNEL_LABELS[main]}, {n} runs)",
                        size=(4.6, 4.6))
    for ax, method in zip(axes[0], ("bc", "irl_qlearning", "irl_dqn", "irl_planner")):
        plot_paths(ax, result, main, "wind", method)
    figs["fig12_wind_paths"] = fig

    fig, axes = _figure(len(channels), 3, "Fig. 13: throughput, interference and distance per "
                        f"step in the wind scenario (mean and std over {n} runs)")
    for row, channel in zip(axes, channels):
        for ax, metric in zip(row, STEP_METRICS):
            plot_step_metric(ax, result, channel, "wind", metric, _WIND_METHODS)
    _legend_below(fig, axes[0, 0])
    figs["fig13_wind_metrics"] = fig

    fig, axes = _figure(1, len(channels), "Optimality gap: expert's return minus the method's, "
                        f"on the expert's reward ({n} runs)")
    for ax, channel in zip(axes[0], channels):
        plot_optimality_gaps(ax, result, channel)
    figs["optimality_gaps"] = fig

    fig, axes = _figure(1, len(channels), "Normalised regret of each IRL iteration's learner "
                        f"on its own reward w_i\n({n} runs; thin: single runs from the source; "
                        "dashed: mean over start cells)")
    for ax, channel in zip(axes[0], channels):
        plot_regret(ax, result, channel)
    _legend_below(fig, axes[0, 0], max_columns=2)
    figs["regret_per_iteration"] = fig
    return figs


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
    ax.set_xticks(x, [METHOD_LABELS[m] for m in methods], rotation=30, ha="right", fontsize=8)
    ax.set_ylabel("optimality gap (return)")
    ax.set_title(CHANNEL_LABELS[channel], fontsize=9)
    ax.legend(fontsize=8)
    return artists

