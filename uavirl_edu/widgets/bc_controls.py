"""Chapter 7 in the notebook: behavioural cloning's decision tree against its depth.

:class:`BCDepthExplorer` is the plain controller: it holds the demonstrations, the held-out
accuracy of every depth (computed once, same split) and the tree fitted at the chosen depth;
:class:`BCDepthView` is a thin ipywidgets adapter (a depth slider over
:meth:`BCDepthExplorer.set_depth`, the figures as PNG). The plot functions draw on any ``ax``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from numpy.typing import ArrayLike
from sklearn.tree import plot_tree

from ..bc import BehavioralCloning, accuracy_by_depth
from ..features import FEATURE_NAMES
from ..trajectories import Trajectory
from ..world import MOVE_NAMES
from .playback import figure_png
from .view import WidgetView

__all__ = ["action_label", "plot_accuracy_by_depth", "draw_tree", "BCDepthExplorer",
           "BCDepthView"]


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


class BCDepthExplorer:
    """Behavioural cloning on ``trajectories`` at an adjustable tree depth.

    :attr:`accuracies` holds the held-out accuracy of every depth in :attr:`depths` (one seeded
    split for all, see :func:`~uavirl_edu.bc.accuracy_by_depth`); :meth:`set_depth` refits the
    tree shown, :attr:`model`, and calls the listeners in :attr:`on_change`.
    """

    def __init__(self, trajectories: Sequence[Trajectory], powers_mw: Sequence[float],
                 depths: Sequence[int | None] = (1, 2, 3, 4, 5, 6, 7, 8, 10, None),
                 depth: int | None = 5, test_size: float = 0.2, random_state: int = 0) -> None:
        if depth not in depths:
            raise ValueError(f"depth = {depth!r} is invalid: expected one of {list(depths)}")
        self.trajectories, self.powers_mw = list(trajectories), tuple(powers_mw)
        self.depths, self.test_size, self.random_state = list(depths), test_size, random_state
        self.accuracies = accuracy_by_depth(self.trajectories, self.depths, test_size=test_size,
                                            random_state=random_state)
        self.on_change: list[Callable[[BCDepthExplorer], None]] = []
        self.set_depth(depth)

    def set_depth(self, depth: int | None) -> BehavioralCloning:
        """Fit the tree with ``max_depth = depth`` (one of :attr:`depths`) on the same split."""
        if depth not in self.depths:
            raise ValueError(f"depth = {depth!r} is invalid: expected one of {self.depths}")
        self.depth = depth
        self.model = BehavioralCloning(max_depth=depth, test_size=self.test_size,
                                       random_state=self.random_state).fit(self.trajectories)
        for listener in self.on_change:
            listener(self)
        return self.model

    def summary(self) -> dict[str, Any]:
        m = self.model
        return {"max_depth": self.depth, "accuracy": m.accuracy_, "depth": m.depth_,
                "n_leaves": m.n_leaves_, "n_samples": m.n_samples_}

    def draw(self, fig: Figure) -> None:
        """Left: accuracy against depth, the current depth circled; right: the tree."""
        fig.clear()
        ax_curve, ax_tree = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1, 2]})
        plot_accuracy_by_depth(ax_curve, self.depths, self.accuracies, current=self.depth)
        draw_tree(ax_tree, self.model, self.powers_mw)
        s = self.summary()
        ax_tree.set_title(f"max_depth {s['max_depth']}: accuracy {100 * s['accuracy']:.2f} %, "
                          f"depth {s['depth']}, {s['n_leaves']} leaves (top 3 levels shown)",
                          fontsize=9)


class BCDepthView(WidgetView):
    """A depth slider over :meth:`BCDepthExplorer.set_depth` and the explorer's figure."""

    def __init__(self, explorer: BCDepthExplorer) -> None:
        import ipywidgets as W

        self.explorer = explorer
        options = [(str(d) if d is not None else "none", i)
                   for i, d in enumerate(explorer.depths)]
        self.slider = W.SelectionSlider(options=options,
                                        value=explorer.depths.index(explorer.depth),
                                        description="max_depth")
        self.slider.observe(lambda ch: explorer.set_depth(explorer.depths[ch["new"]]),
                            names="value")
        self.figure = Figure(figsize=(12.0, 4.5))
        FigureCanvasAgg(self.figure)  # plot_tree measures its text boxes with a renderer
        self.image = W.Image(format="png")
        explorer.on_change.append(lambda _: self.redraw())
        self.widget = W.VBox([self.slider, self.image])
        self.redraw()

    def redraw(self) -> None:
        self.explorer.draw(self.figure)
        self.image.value = figure_png(self.figure)
