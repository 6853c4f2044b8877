"""The training curves of an experiment's apprenticeship learners (Figs. 7-9): the episodes each
learner trains per IRL iteration, and its per-episode training metrics binned and summarised
over runs."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from . import methods as registry
from .experiment import ExperimentResult
from .records import ExperimentConfig
from .scoring import STEP_METRICS, step_statistics

__all__ = ["episodes_per_iteration", "binned", "trained_learners", "training_curves"]


def episodes_per_iteration(config: ExperimentConfig, learner: str) -> int:
    """Training episodes per IRL iteration (0 for the exact planner, which trains none)."""
    return registry.get(learner).episodes(config.budget)


def binned(values: NDArray[np.float64], n_bins: int = 100) -> NDArray[np.float64]:
    """Means of ``n_bins`` consecutive blocks of a per-episode curve (fewer if it is short)."""
    values = np.asarray(values, dtype=float)
    if values.size == 0:  # a learner that trains no episodes (the exact planner)
        return values
    return np.array([b.mean() for b in np.array_split(values, min(n_bins, values.size))])


def trained_learners(config: ExperimentConfig) -> list[str]:
    """The apprenticeship learners that train episodes (all but the exact planner)."""
    return [name for name in config.learners if episodes_per_iteration(config, name) > 0]


def training_curves(result: ExperimentResult, channel: str, learner: str
                    ) -> dict[str, dict[str, NDArray[np.float64]]]:
    """Per metric: the mean and std over runs of the binned per-episode training curve."""
    out = {}
    for metric in STEP_METRICS:
        curves = np.array([binned(r.training[metric])
                           for r in result.irl_records(channel, learner)])
        stats = step_statistics(curves)
        out[metric] = {"mean": stats.mean, "std": stats.std}
    return out
