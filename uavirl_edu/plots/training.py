"""The training of apprenticeship learning drawn: the hyper distance per IRL iteration of one
fit (Fig. 6), the accumulated reward per training episode with its moving average (Figs. 7-8,
and the simulator's live training view), and the training metrics over the runs of an
experiment (Fig. 9). Each function takes an ``ax`` and returns the artists it added."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.ticker import MaxNLocator
from numpy.typing import ArrayLike, NDArray

from ..evaluation import methods as registry
from ..evaluation import ExperimentResult
from ..evaluation.curves import trained_learners, training_curves
from ..irl.apprenticeship import ApprenticeshipLearning
from .labels import CHANNEL_LABELS, METRIC_LABELS, METRIC_SCALE, METRIC_SHORT

__all__ = ["moving_average", "plot_moving_average", "plot_hyper_distance",
           "plot_episode_returns", "draw_training_curve", "plot_reward_convergence",
           "plot_training_metric"]


def moving_average(values: ArrayLike, window: int) -> NDArray[np.float64]:
    """The means of every ``window`` consecutive values (``len(values) - window + 1`` of them)."""
    return np.convolve(np.asarray(values, dtype=float), np.ones(window) / window, mode="valid")


def plot_moving_average(ax: Axes, x: ArrayLike, values: ArrayLike, window: int,
                        **style: Any) -> list:
    """The moving average of ``values`` over ``window`` points, each mean drawn at the ``x`` of
    the last point it covers; ``style`` goes to ``ax.plot``."""
    return ax.plot(np.asarray(x)[window - 1:], moving_average(values, window), **style)


def plot_hyper_distance(ax: Axes, irl: ApprenticeshipLearning, *, label: str | None = None,
                        epsilon: bool = True, **style: Any) -> list:
    """Fig. 6: D = |w_i . (mu_E - mu_i)| per iteration of a fitted run, with the epsilon_IRL
    line (``epsilon=False`` leaves it out, e.g. for a second run on the same ax)."""
    d = irl.hyper_distances_
    artists = ax.plot(np.arange(1, d.size + 1), d, marker="o", label=label, **style)
    if epsilon:
        artists.append(ax.axhline(irl.epsilon, color="k", ls="--",
                                  label=f"epsilon_IRL = {irl.epsilon:g}"))
    ax.set_xlabel("IRL iteration i")
    ax.set_ylabel("hyper distance D")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    return artists


def plot_episode_returns(ax: Axes, returns: ArrayLike, *, colour: str = "tab:blue") -> list:
    """Figs. 7-8: the accumulated reward of every training episode, raw (faint) and as a moving
    average over 1 % of the episodes."""
    returns = np.asarray(returns, dtype=float)
    window = max(1, returns.size // 100)
    artists = ax.plot(returns, color=colour, alpha=0.25, lw=0.5)
    artists += plot_moving_average(ax, np.arange(returns.size), returns, window, color=colour,
                                   lw=1.5, label=f"moving average ({window} episodes)")
    ax.set_xlabel("training episode")
    ax.set_ylabel("accumulated reward")
    return artists


def draw_training_curve(ax: Axes, returns: NDArray[np.float64], every: int,
                        title: str = "", segments: Sequence[int] = (0,)) -> list:
    """Accumulated reward of each training episode and its running mean over ``every``
    episodes (the reward-convergence plots of Figs. 7 and 8); ``segments`` are the episodes at
    which apprenticeship iterations start (a dashed line each, means not joined across)."""
    artists: list = []
    if returns.size:
        episodes = np.arange(1, returns.size + 1)
        artists += ax.plot(episodes, returns, color="0.75", linewidth=0.6, label="episode")
        bounds = [b for b in segments if b < returns.size] + [returns.size]
        for i, (lo, hi) in enumerate(zip(bounds[:-1], bounds[1:])):
            artists += plot_moving_average(ax, episodes[lo:hi], returns[lo:hi],
                                           min(every, hi - lo), color="tab:purple",
                                           label=f"mean of {every}" if i == 0 else None)
            if lo > 0:
                artists.append(ax.axvline(lo + 0.5, color="k", linestyle="--", linewidth=0.8))
        ax.legend(fontsize=7, loc="lower right")
    ax.set_xlabel("training episode (dashed: next IRL iteration)", fontsize=8)
    ax.set_ylabel("accumulated reward", fontsize=8)
    ax.set_title(title, fontsize=9)
    ax.tick_params(labelsize=7)
    return artists


def plot_reward_convergence(ax: Axes, result: ExperimentResult, channel: str, learner: str,
                            iteration: int, run: int = 0) -> list:
    """Figs. 7 and 8: accumulated reward per training episode at one IRL iteration (1-based)
    of one run of an experiment, raw and as a moving average of 1 % of the episodes."""
    record = result.irl_records(channel, learner)[run]
    ax.set_xlabel("training episode")
    ax.set_ylabel("accumulated reward")
    ax.set_title(f"{registry.LABELS[learner]}, iteration {iteration} (seed "
                 f"{result.runs[channel][run].seed})", fontsize=9)
    if iteration > record.n_iterations:
        return [ax.text(0.5, 0.5, f"IRL stopped after {record.n_iterations} iteration(s)",
                        transform=ax.transAxes, ha="center")]
    return plot_episode_returns(ax, record.episode_returns[iteration - 1],
                                colour=registry.COLOURS[learner])


def plot_training_metric(ax: Axes, result: ExperimentResult, channel: str, metric: str) -> list:
    """Fig. 9: a metric of every training episode of the returned IRL policy, mean over runs
    (in 100 blocks of episodes) with a one-std band, for every learner of the experiment,
    against the share of the training done (the learners' budgets differ)."""
    artists = []
    scale = METRIC_SCALE[metric]
    for learner in trained_learners(result.config):
        curves = training_curves(result, channel, learner)[metric]
        mean, std = curves["mean"] * scale, curves["std"] * scale
        x = (np.arange(mean.size) + 0.5) * 100.0 / mean.size  # learners' budgets differ
        colour = registry.COLOURS[learner]
        artists += ax.plot(x, mean, color=colour, label=registry.LABELS[learner])
        artists.append(ax.fill_between(x, mean - std, mean + std, color=colour, alpha=0.2))
    ax.set_xlabel("training episodes done (%)")
    ax.set_ylabel(METRIC_LABELS[metric].replace("(", "per step (") if metric !=
                  "distance_to_destination" else "final " + METRIC_LABELS[metric])
    ax.set_title(f"training: {METRIC_SHORT[metric]}, {CHANNEL_LABELS[channel]}", fontsize=9)
    return artists
