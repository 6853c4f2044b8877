"""Explore the exact expert: change the reward weights or the parameters of problem (10) and
watch the optimal plan change (notebook 03).

:class:`ExpertExplorer` is the plain controller (refits :class:`~uavirl_edu.OptimalExpert` on
every change); :class:`ExpertExplorerView` is the ipywidgets view over it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ..sim.env import UAVEnv
from ..sim.models.paper import DEFAULT_EXPERT_WEIGHTS
from ..expert import OBJECTIVES, OptimalExpert, Plan, paper_cost
from ..sim.models import FEATURE_NAMES
from ..plots.flight import draw_plan
from .playback import figure_png
from .view import WidgetView

__all__ = ["ExpertExplorer", "ExpertExplorerView"]

Listener = Callable[["ExpertExplorer"], None]


class ExpertExplorer:
    """The exact expert on ``env`` (default: the paper's world) for adjustable parameters.

    Keyword arguments are :class:`~uavirl_edu.OptimalExpert` parameters (``weights`` defaults
    to :data:`~uavirl_edu.DEFAULT_EXPERT_WEIGHTS`). After every change the expert is refitted,
    :attr:`plan` is its plan from the source and the listeners in :attr:`on_change` are called.
    """

    def __init__(self, env: UAVEnv | None = None, **params: Any) -> None:
        self.env = env if env is not None else UAVEnv()
        self.params: dict[str, Any] = {**OptimalExpert().get_params(),
                                       "weights": tuple(DEFAULT_EXPERT_WEIGHTS)}
        self.on_change: list[Listener] = []
        self.set(**params)

    def set(self, **params: Any) -> Plan:
        """Change expert parameters (``objective``, ``alpha``, ``beta``, ``delta``, ``gamma``,
        ``weights``) and refit; a bad value raises ``ValueError`` and changes nothing."""
        unknown = sorted(set(params) - set(self.params))
        if unknown:
            raise ValueError(f"unknown parameters {unknown}: expected some of "
                             f"{sorted(self.params)}")
        merged = {**self.params, **params}
        expert = OptimalExpert(**{**merged, "weights": None if merged["objective"] == "paper"
                                  else merged["weights"]}).fit(self.env)
        self.params, self.expert, self.plan = merged, expert, expert.plan()
        for listener in self.on_change:
            listener(self)
        return self.plan

    def set_weight(self, feature: str, value: float) -> Plan:
        """Change the reward weight of one feature (a name of ``FEATURE_NAMES``)."""
        if feature not in FEATURE_NAMES:
            raise ValueError(f"feature = {feature!r} is invalid: expected one of "
                             f"{list(FEATURE_NAMES)}")
        weights = list(self.params["weights"])
        weights[FEATURE_NAMES.index(feature)] = float(value)
        return self.set(weights=tuple(weights))

    def summary(self) -> dict[str, Any]:
        """The plan's numbers: moves, cells, powers, its optimal value, its cost under (10)
        with the current alpha, beta, delta, and its total interference (mW)."""
        plan, p = self.plan, self.params
        interference = self.env.world.tables.interference_mw[list(plan.cells[1:]),
                                                             list(plan.power_indices)]
        return {"moves": len(plan), "cells": plan.cells, "powers_mw": plan.powers_mw,
                "value": plan.value, "reaches_destination": plan.reaches_destination,
                "cost_13": paper_cost(self.env, plan.cells, plan.power_indices,
                                      alpha=p["alpha"], beta=p["beta"], delta=p["delta"]),
                "interference_mw": float(np.sum(interference))}


class ExpertExplorerView(WidgetView):
    """Sliders for the five weights, the objective and alpha, beta, delta; the plan's map.

    Each slider is a one-line adapter over :meth:`ExpertExplorer.set_weight` or
    :meth:`ExpertExplorer.set`; the map is rendered to PNG into an ``Image`` widget.
    """

    def __init__(self, explorer: ExpertExplorer | None = None, **params: Any) -> None:
        import ipywidgets as W

        e = self.explorer = explorer if explorer is not None else ExpertExplorer(**params)
        self.figure = Figure(figsize=(5.0, 5.0))
        self.weights = {name: W.FloatSlider(value=float(w), min=-1.0, max=1.0, step=0.05,
                                            description=f"w {name}")
                        for name, w in zip(FEATURE_NAMES, e.params["weights"])}
        self.objective = W.ToggleButtons(options=list(OBJECTIVES), value=e.params["objective"],
                                         description="objective")
        self.alpha = W.FloatLogSlider(value=e.params["alpha"], base=10, min=1, max=5,
                                      step=0.1, description="alpha /mW")
        self.beta = W.FloatSlider(value=e.params["beta"], min=0.0, max=5.0, step=0.1,
                                  description="beta")
        self.delta = W.FloatSlider(value=e.params["delta"], min=0.0, max=5.0, step=0.1,
                                   description="delta")
        self.image = W.Image(format="png")
        self.panel = W.HTML()
        for name, slider in self.weights.items():
            slider.observe(lambda ch, n=name: self._guard(e.set_weight, n, ch["new"]),
                           names="value")
        for name in ("objective", "alpha", "beta", "delta"):
            getattr(self, name).observe(lambda ch, n=name: self._guard(e.set, **{n: ch["new"]}),
                                        names="value")
        e.on_change.append(lambda _: self.redraw())
        self.widget = W.HBox([W.VBox([self.objective, *self.weights.values(), self.alpha,
                                      self.beta, self.delta, self.panel]), self.image])
        self.redraw()

    def _guard(self, method: Callable[..., Any], *args: Any, **kwargs: Any) -> None:
        try:
            method(*args, **kwargs)
        except ValueError as error:
            self.panel.value = f"<span style='color:#b00'>{error}</span>"

    def redraw(self) -> None:
        """Draw the plan and its numbers from the controller."""
        e = self.explorer
        reward = e.params["objective"] == "reward"
        for slider in self.weights.values():
            slider.disabled = not reward
        for slider in (self.alpha, self.beta, self.delta):
            slider.disabled = reward
        self.figure.clear()
        draw_plan(self.figure.add_subplot(), e.env.world, e.plan)
        self.image.value = figure_png(self.figure)
        s = e.summary()
        label = "discounted return" if reward else "cost (10)"
        self.panel.value = (f"{label}: <b>{s['value']:.4f}</b><br>cost (10) of this plan: "
                            f"{s['cost_13']:.3f}<br>interference: "
                            f"{s['interference_mw'] * 1e3:.2f} µW<br>reaches destination: "
                            f"{s['reaches_destination']}")

