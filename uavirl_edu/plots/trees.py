"""Behavioural cloning of section 3.5 drawn: the held-out accuracy of the decision tree of
eq. (31) against its depth, and the tree itself, its classes named by move and power. Each
function takes an ``ax`` and returns the artists it added."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from numpy.typing import ArrayLike
from sklearn.tree import plot_tree

from ..bc import BehavioralCloning
from ..sim.models import FEATURE_NAMES
from ..sim.world import MOVE_NAMES

__all__ = ["action_label", "plot_accuracy_by_depth", "draw_tree"]


def action_label(action: int, powers_mw: Sequence[float]) -> str:
    """``"SE 200"``: the move and the power (mW) of a joint action ``power_index * 6 + move``."""
    power_index, move = divmod(int(action), len(MOVE_NAMES))
    return f"{MOVE_NAMES[move]} {powers_mw[power_index]:.0f}"


def plot_accuracy_by_depth(ax: Axes, depths: Sequence[int | None], accuracies: ArrayLike, *,
                           current: int | None = None) -> list:
    """Held-out accuracy per ``max_depth`` (None, "no limit", drawn last); ``current`` marked."""
    labels = [str(d) if d is not None else "none" for d in depths]
    x = np.arange(len(labels))
    acc = 100 * np.asarray(accuracies, dtype=float)
    artists = ax.plot(x, acc, marker="o", color="tab:green")
    if current in depths:
        i = list(depths).index(current)
        artists += ax.plot([x[i]], [acc[i]], marker="o", ms=12, mfc="none", mec="k")
    ax.set_xticks(x, labels)
    ax.set_xlabel("max_depth")
    ax.set_ylabel("held-out accuracy (%)")
    ax.grid(alpha=0.3)
    return artists


def draw_tree(ax: Axes, model: BehavioralCloning, powers_mw: Sequence[float], *,
              max_depth: int | None = 3) -> list:
    """``sklearn.tree.plot_tree`` of the fitted tree, the classes as move and power, the top
    ``max_depth`` levels only (None: all of it). The figure needs a renderer (Agg, inline)."""
    tree = model.tree_
    return plot_tree(tree, ax=ax, max_depth=max_depth, feature_names=list(FEATURE_NAMES),
                     class_names=[action_label(a, powers_mw) for a in tree.classes_],
                     filled=True, impurity=True, fontsize=7, rounded=True)
