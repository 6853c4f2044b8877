"""The features of eq. (11) drawn: one state's feature vector as bars, or every feature along a
flight as lines. Each function takes an ``ax`` and returns the artists it added."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from numpy.typing import ArrayLike

__all__ = ["feature_bars", "plot_features_along"]


def feature_bars(ax: Axes, phi: np.ndarray, names: Sequence[str]) -> list:
    """Bar chart of one feature vector in [0, 1]."""
    bars = ax.bar(range(len(phi)), phi, color="tab:purple")
    ax.set_xticks(range(len(phi)), names, rotation=30)
    ax.set_ylim(0, 1)
    return list(bars)


def plot_features_along(ax: Axes, features: ArrayLike, names: Sequence[str],
                        cells: Sequence[int]) -> list:
    """One line per feature along a flight: ``features[t - 1]`` is phi of the state reached
    after move t, in ``cells[t - 1]`` (the step's tick label)."""
    features = np.asarray(features)
    steps = np.arange(1, len(features) + 1)
    lines = [ax.plot(steps, features[:, k], marker="o", label=name)[0]
             for k, name in enumerate(names)]
    ax.set_xticks(steps, [f"{t}\ncell {c}" for t, c in zip(steps, cells)], fontsize=7)
    ax.set_ylabel("phi")
    ax.legend(fontsize=7)
    return lines
