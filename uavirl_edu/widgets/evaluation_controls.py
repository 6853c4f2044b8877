"""Pick a scenario, a channel and the methods to compare (section 4.5-4.6, notebook 08).

:class:`EvaluationControls` is the plain controller: it holds an
:class:`~uavirl_edu.evaluation.ExperimentResult` and the current selection, draws the per-step
comparison (throughput, interference, distance) and summarises each method in a table.
:class:`EvaluationControlsApp` is the ipywidgets view; each callback is a one-line adapter.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure

from ..evaluation import METHOD_LABELS, METHODS, SCENARIOS, STEP_METRICS, ExperimentResult
from ..plots.section4 import plot_step_metric
from ..reproduce import arrival_summary
from .view import RedrawnView

__all__ = ["EvaluationControls", "EvaluationControlsApp"]


class EvaluationControls:
    """The selection shown from ``result``: one scenario, one channel, some methods."""

    def __init__(self, result: ExperimentResult, scenario: str = "nominal",
                 channel: str | None = None, methods: Sequence[str] = METHODS) -> None:
        self.result = result
        self.scenario = self.channel = ""
        self.methods: tuple[str, ...] = ()
        self.set_scenario(scenario)
        self.set_channel(channel if channel is not None else next(iter(result.runs)))
        self.set_methods(methods)

    @property
    def channels(self) -> tuple[str, ...]:
        return tuple(self.result.runs)

    def set_scenario(self, name: str) -> None:
        """``"nominal"`` or ``"wind"``."""
        if name not in SCENARIOS:
            raise ValueError(f"scenario = {name!r} is invalid: expected one of {list(SCENARIOS)}")
        self.scenario = name

    def set_channel(self, name: str) -> None:
        """One of the channels the experiment ran."""
        if name not in self.channels:
            raise ValueError(f"channel = {name!r} is invalid: expected one of "
                             f"{list(self.channels)}")
        self.channel = name

    def set_methods(self, methods: Sequence[str]) -> None:
        """A non-empty selection of the methods the experiment flew (``config.methods``:
        :data:`~uavirl_edu.evaluation.METHODS` and the paper settings that ran), kept in
        that order."""
        chosen, flown = set(methods), self.result.config.methods
        if not chosen or not chosen <= set(flown):
            raise ValueError(f"methods = {list(methods)!r} is invalid: expected a non-empty "
                             f"selection of {list(flown)}")
        self.methods = tuple(m for m in flown if m in chosen)

    def draw(self, fig: Figure) -> list:
        """The three per-step panels of the selection on ``fig`` (cleared first)."""
        fig.clear()
        axes = fig.subplots(1, len(STEP_METRICS))
        for ax, metric in zip(axes, STEP_METRICS):
            plot_step_metric(ax, self.result, self.channel, self.scenario, metric, self.methods)
        handles, labels = axes[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside lower center", ncol=min(len(labels), 6),
                   fontsize=8)
        return list(axes)

    def rows(self) -> list[tuple[str, str, float, float]]:
        """Per method: label, arrival over runs, mean and std of the optimality gap."""
        out = []
        for method in self.methods:
            _, arrivals = arrival_summary(self.result.arrival_steps(self.channel, self.scenario,
                                                                    method))
            gaps = self.result.optimality_gaps(self.channel, self.scenario, method)
            out.append((METHOD_LABELS[method], arrivals, float(np.mean(gaps)),
                        float(np.std(gaps))))
        return out

    def table_html(self) -> str:
        """:meth:`rows` as an HTML table."""
        body = "".join(f"<tr><td>{label}</td><td>{arrivals}</td><td>{mean:.4f} &plusmn; "
                       f"{std:.4f}</td></tr>" for label, arrivals, mean, std in self.rows())
        return ("<table><tr><th>method</th><th>reaches the destination</th>"
                "<th>optimality gap (return)</th></tr>" + body + "</table>")


class EvaluationControlsApp(RedrawnView):
    """``display(EvaluationControlsApp(result))``: scenario, channel and method pickers, the
    per-step comparison and the summary table."""

    def __init__(self, controls: EvaluationControls) -> None:
        import ipywidgets as W

        c = self.controls = controls
        self.figure = Figure(figsize=(12, 3.6), layout="constrained")
        self.scenario = W.ToggleButtons(options=SCENARIOS, value=c.scenario,
                                        description="scenario")
        self.channel = W.ToggleButtons(options=c.channels, value=c.channel,
                                       description="channel")
        flown = c.result.config.methods
        self.methods = W.SelectMultiple(options=[(METHOD_LABELS[m], m) for m in flown],
                                        value=c.methods, rows=len(flown),
                                        description="methods")
        self.image = W.Image(format="png")
        self.table = W.HTML()
        self.message = W.HTML()
        self.scenario.observe(lambda ch: self._then_redraw(c.set_scenario, ch), names="value")
        self.channel.observe(lambda ch: self._then_redraw(c.set_channel, ch), names="value")
        self.methods.observe(lambda ch: self._then_redraw(c.set_methods, ch), names="value")
        self.widget = W.VBox([W.HBox([W.VBox([self.scenario, self.channel]), self.methods]),
                              self.message, self.image, self.table])
        self.redraw()


