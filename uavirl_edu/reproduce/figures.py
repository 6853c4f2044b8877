"""The figures of section 4 (:data:`FIGURES`, named by the paper's figure numbers), each composed
of the drawing functions of :mod:`uavirl_edu.plots` (re-exported here under the names the
chapters import)."""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from numpy.typing import NDArray

from ..evaluation import METHOD_LABELS, STEP_METRICS, ExperimentResult
from ..plots.labels import CHANNEL_LABELS
from ..plots.section4 import (plot_hyper_distance_runs, plot_optimality_gaps, plot_paths,
                              plot_regret, plot_step_metric)
from ..plots.training import plot_reward_convergence, plot_training_metric
from .claims import MAIN_CHANNEL

__all__ = ["FIGURES", "make_figures"]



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
        plot_hyper_distance_runs(ax, result, channel)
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
