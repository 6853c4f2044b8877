"""Chapter 7 in the notebook: behavioural cloning's decision tree against its depth.

:class:`BCDepthExplorer` is the plain controller: it holds the demonstrations, the held-out
accuracy of every depth (computed once, same split) and the tree fitted at the chosen depth;
:class:`BCDepthView` is a thin ipywidgets adapter (a depth slider over
:meth:`BCDepthExplorer.set_depth`, the figures as PNG). The plot functions, on any ``ax``,
are :mod:`uavirl_edu.plots.trees`'s.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..bc import BehavioralCloning, accuracy_by_depth
from ..plots.trees import draw_tree, plot_accuracy_by_depth
from ..sim.trajectories import Trajectory
from .playback import figure_png
from .view import WidgetView

__all__ = ["BCDepthExplorer", "BCDepthView"]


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
