"""Chapter 4 in the notebook: run apprenticeship learning (Algorithm 1) with chosen knobs.

:class:`IRLRunner` is the plain controller: it holds the world, the expert's demonstration and
the knobs (epsilon_IRL, the weight rule, the learner) and runs
:class:`~uavirl_edu.irl.apprenticeship.ApprenticeshipLearning`; :class:`IRLRunnerView` is a thin
ipywidgets
adapter (sliders and menus set the knobs, a button runs). Its plot functions, Fig. 6 (hyper
distance per iteration) and Figs. 7-8 (accumulated reward per training episode) on any ``ax``,
are :mod:`uavirl_edu.plots.training`'s.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ..evaluation import methods as registry
from ..evaluation.budgets import Budget
from .._internal.checks import is_number
from ..sim.env import UAVEnv
from ..expert import OptimalExpert, demonstrate
from ..irl.weights import METHODS
from ..irl.apprenticeship import ApprenticeshipLearning
from ..plots.training import plot_hyper_distance
from ..plots.world import draw_path, draw_world
from ..sim.trajectories import Trajectory
from .playback import figure_png
from .view import WidgetView

__all__ = ["irl_learners", "IRLRunner", "IRLRunnerView"]


def irl_learners() -> tuple[str, ...]:
    """The policy learners line 9 of Algorithm 1 can use: every registered apprenticeship
    learner flown by default (:mod:`uavirl_edu.evaluation.methods`; the package's Q-learning of
    Algorithm 2, the DQN of Algorithm 3 and the exact planner)."""
    return registry.names(registry.APPRENTICESHIP, experiment=True)


class IRLRunner:
    """Apprenticeship learning with the knobs of the chapter: ``epsilon`` (epsilon_IRL),
    ``method`` (one of :data:`~uavirl_edu.irl.apprenticeship.METHODS`) and ``learner`` (one of
    :func:`irl_learners`).

    ``demonstrations`` default to the default expert's trajectory in ``env``. :meth:`run` fits
    :class:`~uavirl_edu.irl.apprenticeship.ApprenticeshipLearning` and keeps it in :attr:`result`
    (with the
    knobs it ran with in :attr:`result_knobs`); listeners in :attr:`on_change` are called after
    every run.
    """

    def __init__(self, env: UAVEnv | None = None,
                 demonstrations: list[Trajectory] | None = None,
                 budget: Budget | None = None, random_state: int = 0) -> None:
        self.env = env if env is not None else UAVEnv()
        self.demonstrations = (demonstrations if demonstrations is not None else demonstrate(
            self.env, OptimalExpert().fit(self.env), 1, np.random.default_rng(random_state)))
        self.budget = budget if budget is not None else Budget.irl_controls()
        self.random_state = random_state
        self.epsilon, self.method, self.learner = 0.1, METHODS[0], "irl_planner"
        self.result: ApprenticeshipLearning | None = None
        self.result_knobs: tuple[float, str, str] | None = None
        self.on_change: list[Callable[[IRLRunner], None]] = []

    def set_epsilon(self, epsilon: float) -> None:
        """epsilon_IRL, the stopping threshold of the hyper distance."""
        if not (is_number(epsilon) and epsilon > 0):
            raise ValueError(f"epsilon = {epsilon!r} is invalid: expected a number > 0")
        self.epsilon = float(epsilon)

    def set_method(self, method: str) -> None:
        """How w is chosen each iteration: ``"max-margin"`` (the QP) or ``"projection"``."""
        if method not in METHODS:
            raise ValueError(f"method = {method!r} is invalid: expected one of {list(METHODS)}")
        self.method = method

    def set_learner(self, learner: str) -> None:
        """The policy learner of line 9 of Algorithm 1, one of :func:`irl_learners`."""
        if learner not in irl_learners():
            raise ValueError(f"learner = {learner!r} is invalid: expected one of "
                             f"{list(irl_learners())}")
        self.learner = learner

    def make_learner(self) -> Any:
        """A fresh, unfitted learner of the current kind with the budget's episodes."""
        return registry.get(self.learner).make_learner(self.budget)

    def run(self) -> ApprenticeshipLearning:
        """Algorithm 1 with the current knobs; the fitted run is kept in :attr:`result`."""
        irl = ApprenticeshipLearning(self.make_learner(), method=self.method,
                                     epsilon=self.epsilon, max_iter=self.budget.irl_max_iter,
                                     random_state=self.random_state, progress=False)
        self.result = irl.fit(self.demonstrations, self.env)
        self.result_knobs = (self.epsilon, self.method, self.learner)
        for listener in self.on_change:
            listener(self)
        return self.result

    def summary(self) -> str:
        """One line about the last run."""
        if self.result is None:
            return "not run yet: choose the knobs and press run"
        irl, (epsilon, method, learner) = self.result, self.result_knobs
        best = irl.history_[irl.returned_iteration_]
        outcome = (f"converged after {irl.n_iter_} iteration(s)" if irl.converged_ else
                   f"no D < {epsilon:g} within {irl.n_iter_} iterations")
        reached = "reaches" if best.trajectory.terminal else "does not reach"
        return (f"{registry.LABELS[learner]}, {method}: {outcome}; last D = "
                f"{irl.history_[-1].hyper_distance:.4f}; the returned policy (iteration "
                f"{best.iteration}, ||mu_E - mu|| = {best.distance:.3f}) {reached} the "
                "destination")

    def draw(self, fig: Figure) -> None:
        """Fig. 6 of the last run beside the returned policy's path and the expert's."""
        fig.clear()
        ax_d, ax_map = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.2, 1]})
        draw_world(ax_map, self.env.world, labels=False)
        expert = self.demonstrations[0]
        draw_path(ax_map, self.env.world, expert.cells, expert.power_indices, colour="tab:green",
                  label="expert")
        if self.result is None:
            ax_d.text(0.5, 0.5, "press run", ha="center", transform=ax_d.transAxes)
            return
        plot_hyper_distance(ax_d, self.result, label="D")
        ax_d.set_yscale("log")
        ax_d.legend(fontsize=8)
        ax_d.set_title(f"{registry.LABELS[self.result_knobs[2]]}, {self.result_knobs[1]}",
                       fontsize=9)
        best = self.result.history_[self.result.returned_iteration_].trajectory
        draw_path(ax_map, self.env.world, best.cells, best.power_indices, colour="tab:purple",
                  label="returned policy")
        ax_map.legend(fontsize=8, loc="lower right")


class IRLRunnerView(WidgetView):
    """ipywidgets for :class:`IRLRunner`: ``display(IRLRunnerView())``."""

    def __init__(self, controller: IRLRunner | None = None) -> None:
        import ipywidgets as W

        c = self.controller = controller if controller is not None else IRLRunner()
        self.figure = Figure(figsize=(10, 4.2))
        self.epsilon = W.FloatLogSlider(value=c.epsilon, base=10, min=-3, max=0, step=0.1,
                                        description="epsilon_IRL", readout_format=".3f")
        self.method = W.Dropdown(options=METHODS, value=c.method, description="method")
        self.learner = W.Dropdown(options=[(registry.LABELS[name], name) for name in
                                           irl_learners()], value=c.learner,
                                  description="learner")
        self.run_button = W.Button(description="run", icon="play", button_style="primary")
        self.image = W.Image(format="png")
        self.status = W.HTML(c.summary())

        self.epsilon.observe(lambda ch: c.set_epsilon(ch["new"]), names="value")
        self.method.observe(lambda ch: c.set_method(ch["new"]), names="value")
        self.learner.observe(lambda ch: c.set_learner(ch["new"]), names="value")
        self.run_button.on_click(lambda _: c.run())
        c.on_change.append(lambda _: self.redraw())

        controls = W.HBox([self.epsilon, self.method, self.learner, self.run_button])
        self.widget = W.VBox([controls, self.status, self.image])
        self.redraw()

    def redraw(self) -> None:
        self.controller.draw(self.figure)
        self.image.value = figure_png(self.figure)
        self.status.value = self.controller.summary()
