"""Chapter 6 in the notebook: train the deep Q-network of section 3.4 (Algorithm 3) with chosen
settings and watch it learn.

:class:`DQNTrainer` is the plain controller: it holds the world, the reward weights and the
settings the chapter discusses (episodes, Adam's learning rate, the target network's period,
Double DQN, the loss, the epsilon floor, the seed), trains one
:class:`~uavirl_edu.learners.dqn.DQN` with them and scores its greedy policy with the exact
normalised regret (:func:`~uavirl_edu.regret.regret`). :class:`DQNTrainerView` is a thin
ipywidgets adapter: the controls set the settings, the train button trains, and the figure
(accumulated reward per episode as in Fig. 8, redrawn while it trains; the greedy path beside
the expert's when done) is a PNG in a ``W.Image``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import ArrayLike, NDArray

from ..evaluation.budgets import dqn_panel_episodes as default_episodes
from .._internal.checks import is_integer, is_number
from ..sim.env import UAVEnv
from ..sim.models.paper import DEFAULT_EXPERT_WEIGHTS
from ..expert import OptimalExpert
from ..learners.dqn import DQN, LOSSES
from ..plots import draw_path, draw_world
from ..plots.training import plot_episode_returns
from ..regret import Regret, regret
from ..sim.trajectories import Trajectory, rollout
from .playback import figure_png
from .view import WidgetView

__all__ = ["MAX_EPISODES", "DQNTrainer", "DQNTrainerView"]

MAX_EPISODES = 20_000
"""The most training episodes the panel accepts (Table 2's NUM_EPS is 1e4)."""


class DQNTrainer:
    """One DQN (Algorithm 3) trained on the reward ``weights . phi(s')`` with the chosen
    settings.

    The settings start at the :class:`~uavirl_edu.learners.dqn.DQN` defaults (target network
    every 250 gradient steps, Double DQN, Huber loss, epsilon floor 0.05) with
    ``n_episodes`` episodes (default :func:`default_episodes`); each ``set_*`` method checks
    its value. :meth:`train` fits a fresh learner, calling the listeners in :attr:`on_change`
    every ``n_episodes / 5`` episodes while it trains (:attr:`returns` holds the accumulated
    reward of the episodes done so far) and once when it is done (:attr:`model`,
    :attr:`regret` and :attr:`flight` are then set, and :attr:`trained_settings` holds the
    settings it ran with). A target period of 0 bootstraps from the network being trained, as
    Algorithm 3 does; Double DQN then picks and values a' with the same network, which is the
    plain max of eq. (26).
    """

    def __init__(self, env: UAVEnv | None = None, weights: ArrayLike | None = None,
                 n_episodes: int | None = None) -> None:
        self.env = env if env is not None else UAVEnv()
        self.weights = np.array(DEFAULT_EXPERT_WEIGHTS if weights is None else weights,
                                dtype=float)
        self.expert_flight = rollout(self.env, OptimalExpert().fit(self.env, self.weights))
        defaults = DQN()
        self.n_episodes = default_episodes()
        self.learning_rate = float(defaults.learning_rate)
        self.target_update = int(defaults.target_update)
        self.double_q = bool(defaults.double_q)
        self.loss = str(defaults.loss)
        self.epsilon_min = float(defaults.epsilon_min)
        self.seed = 0
        if n_episodes is not None:
            self.set_n_episodes(n_episodes)
        self.model: DQN | None = None
        self.regret: Regret | None = None
        self.flight: Trajectory | None = None
        self.returns: NDArray[np.float64] = np.zeros(0)
        self.training = False
        self.seconds = 0.0
        self.trained_settings: dict[str, Any] | None = None
        self.on_change: list[Callable[[DQNTrainer], None]] = []

    # -- settings ----------------------------------------------------------------------------
    def set_n_episodes(self, n_episodes: int) -> None:
        """NUM_EPS, the training episodes: an integer from 1 to :data:`MAX_EPISODES`."""
        if not (is_integer(n_episodes) and 1 <= n_episodes <= MAX_EPISODES):
            raise ValueError(f"n_episodes = {n_episodes!r} is invalid: expected an integer "
                             f"from 1 to {MAX_EPISODES}")
        self.n_episodes = int(n_episodes)

    def set_learning_rate(self, learning_rate: float) -> None:
        """Adam's step size (Table 2: 0.001): a number in (0, 1]."""
        if not (is_number(learning_rate) and 0.0 < learning_rate <= 1.0):
            raise ValueError(f"learning_rate = {learning_rate!r} is invalid: expected a "
                             "number in (0, 1]")
        self.learning_rate = float(learning_rate)

    def set_target_update(self, target_update: int) -> None:
        """The target network's period in gradient steps: 0 (no target network, Algorithm 3)
        or a positive integer."""
        if not (is_integer(target_update) and target_update >= 0):
            raise ValueError(f"target_update = {target_update!r} is invalid: expected an "
                             "integer >= 0 (0: no target network)")
        self.target_update = int(target_update)

    def set_double_q(self, double_q: bool) -> None:
        """Double DQN on (True) or off (False)."""
        if not isinstance(double_q, (bool, np.bool_)):
            raise ValueError(f"double_q = {double_q!r} is invalid: expected True or False")
        self.double_q = bool(double_q)

    def set_loss(self, loss: str) -> None:
        """``"mse"`` (eq. (29), the MSE loss) or ``"huber"``."""
        if loss not in LOSSES:
            raise ValueError(f"loss = {loss!r} is invalid: expected one of {list(LOSSES)}")
        self.loss = str(loss)

    def set_epsilon_min(self, epsilon_min: float) -> None:
        """The floor of the exploration rate: a number in [0, 1]."""
        if not (is_number(epsilon_min) and 0.0 <= epsilon_min <= 1.0):
            raise ValueError(f"epsilon_min = {epsilon_min!r} is invalid: expected a number "
                             "in [0, 1]")
        self.epsilon_min = float(epsilon_min)

    def set_seed(self, seed: int) -> None:
        """The learner's seed: an integer >= 0."""
        if not (is_integer(seed) and seed >= 0):
            raise ValueError(f"seed = {seed!r} is invalid: expected an integer >= 0")
        self.seed = int(seed)

    def settings(self) -> dict[str, Any]:
        """The current settings by name."""
        return {"n_episodes": self.n_episodes, "learning_rate": self.learning_rate,
                "target_update": self.target_update, "double_q": self.double_q,
                "loss": self.loss, "epsilon_min": self.epsilon_min, "seed": self.seed}

    def make_learner(self) -> DQN:
        """A fresh, unfitted :class:`~uavirl_edu.learners.dqn.DQN` with the settings (the
        other parameters at their defaults)."""
        return DQN(n_episodes=self.n_episodes, learning_rate=self.learning_rate,
                   target_update=self.target_update or None, double_q=self.double_q,
                   loss=self.loss, epsilon_min=self.epsilon_min, random_state=self.seed)

    # -- training ----------------------------------------------------------------------------
    def train(self) -> DQN:
        """Train a fresh learner with the settings; the live view follows :attr:`returns`."""
        learner, settings = self.make_learner(), self.settings()
        self.model = self.regret = self.flight = None
        self.returns, self.training = np.zeros(0), True
        self.trained_settings = settings
        start = time.perf_counter()
        try:
            learner.fit(self.env, self.weights, callback=self._progress,
                        callback_every=max(1, self.n_episodes // 5))
        finally:
            self.training = False
        self.seconds = time.perf_counter() - start
        self.model, self.returns = learner, np.array(learner.episode_returns_, dtype=float)
        self.regret = regret(learner, self.env, self.weights)
        self.flight = rollout(self.env, learner)
        self._notify()
        return learner

    def _progress(self, episodes_done: int, returns: NDArray[np.float64]) -> None:
        self.returns = np.array(returns, dtype=float)
        self._notify()

    def _notify(self) -> None:
        for listener in self.on_change:
            listener(self)

    # -- what it shows -----------------------------------------------------------------------
    def summary(self) -> str:
        """One line about the training: not run yet, in progress, or its result."""
        if self.trained_settings is None:
            return "not trained yet: choose the settings and press train"
        n = self.trained_settings["n_episodes"]
        if self.model is None:
            return f"training: {self.returns.size} of {n} episodes"
        reached = "reaches" if self.flight.terminal else "does not reach"
        return (f"{n} episodes in {self.seconds:.1f} s: normalised regret from the source "
                f"{self.regret.normalised_source:.3f}, over every start cell "
                f"{self.regret.normalised_mean:.3f}; the greedy flight {reached} the "
                "destination")

    def describe(self, settings: dict[str, Any] | None = None) -> str:
        """The settings as a short line (default: the ones of the last training)."""
        s = settings if settings is not None else (self.trained_settings or self.settings())
        target = f"target every {s['target_update']}" if s["target_update"] else "no target"
        return (f"lr {s['learning_rate']:g}, {target}, Double DQN "
                f"{'on' if s['double_q'] else 'off'}, {s['loss']}, epsilon floor "
                f"{s['epsilon_min']:g}, seed {s['seed']}")

    def draw(self, fig: Figure) -> None:
        """Left: accumulated reward per training episode (Fig. 8), as far as it got; right:
        the expert's path and, once trained, the DQN's greedy path."""
        fig.clear()
        ax_r, ax_map = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.5, 1]})
        draw_world(ax_map, self.env.world, labels=False)
        expert = self.expert_flight
        draw_path(ax_map, self.env.world, expert.cells, expert.power_indices,
                  colour="tab:green", label="expert")
        if self.trained_settings is None:
            ax_r.text(0.5, 0.5, "press train", ha="center", transform=ax_r.transAxes)
            ax_map.legend(fontsize=7, loc="lower right")
            return
        if self.returns.size:
            plot_episode_returns(ax_r, self.returns, colour="tab:purple")
            ax_r.legend(fontsize=7, loc="lower right")
        ax_r.set_xlim(0, self.trained_settings["n_episodes"])
        ax_r.set_xlabel("training episode")
        ax_r.set_ylabel("accumulated reward")
        ax_r.set_title(self.describe(), fontsize=8)
        if self.model is not None:
            flight = self.flight
            draw_path(ax_map, self.env.world, flight.cells, flight.power_indices,
                      colour="tab:purple", label="DQN, greedy")
            ax_map.set_title(f"normalised regret from the source "
                             f"{self.regret.normalised_source:.3f}", fontsize=8)
        ax_map.legend(fontsize=7, loc="lower right")


class DQNTrainerView(WidgetView):
    """ipywidgets for :class:`DQNTrainer`: ``display(DQNTrainerView())``.

    Every control calls one ``set_*`` method of the controller; a value it rejects is shown
    in the status line and the control returns to the controller's value."""

    def __init__(self, controller: DQNTrainer | None = None) -> None:
        import ipywidgets as W

        c = self.controller = controller if controller is not None else DQNTrainer()
        self.figure = Figure(figsize=(10, 3.8), layout="constrained")
        style = {"description_width": "initial"}
        self.episodes = W.IntSlider(value=c.n_episodes, min=50, max=5000, step=50,
                                    description="episodes", style=style)
        self.learning_rate = W.FloatLogSlider(value=c.learning_rate, base=10, min=-4, max=-1,
                                              step=0.25, description="learning rate",
                                              readout_format=".1e", style=style)
        self.target_update = W.IntSlider(value=c.target_update, min=0, max=2000, step=50,
                                         description="target period (0: off)", style=style)
        self.double_q = W.Checkbox(value=c.double_q, description="Double DQN")
        self.loss = W.Dropdown(options=list(LOSSES), value=c.loss, description="loss")
        self.epsilon_min = W.FloatSlider(value=c.epsilon_min, min=0.0, max=0.5, step=0.01,
                                         description="epsilon floor", style=style)
        self.seed = W.IntText(value=c.seed, description="seed", layout=W.Layout(width="140px"))
        self.train_button = W.Button(description="train", icon="play", button_style="primary")
        self.status = W.HTML(c.summary())
        self.image = W.Image(format="png")

        bindings = [(self.episodes, c.set_n_episodes, "n_episodes"),
                    (self.learning_rate, c.set_learning_rate, "learning_rate"),
                    (self.target_update, c.set_target_update, "target_update"),
                    (self.double_q, c.set_double_q, "double_q"),
                    (self.loss, c.set_loss, "loss"),
                    (self.epsilon_min, c.set_epsilon_min, "epsilon_min"),
                    (self.seed, c.set_seed, "seed")]
        for control, setter, name in bindings:
            control.observe(self._setter(control, setter, name), names="value")
        self.train_button.on_click(lambda _: self.train())
        c.on_change.append(lambda _: self.redraw())

        self.widget = W.VBox([
            W.HBox([self.episodes, self.learning_rate, self.target_update]),
            W.HBox([self.double_q, self.loss, self.epsilon_min, self.seed, self.train_button]),
            self.status, self.image])
        self.redraw()

    def _setter(self, control: Any, setter: Callable[[Any], None],
                name: str) -> Callable[[dict[str, Any]], None]:
        def on_value(change: dict[str, Any]) -> None:
            try:
                setter(change["new"])
            except ValueError as error:
                self.status.value = f"<b>{error}</b>"
                control.value = getattr(self.controller, name)  # back to the accepted value
        return on_value

    def train(self) -> None:
        """Train with the current settings (the button's action)."""
        self.train_button.disabled = True
        try:
            self.controller.train()
        finally:
            self.train_button.disabled = False

    def redraw(self) -> None:
        self.controller.draw(self.figure)
        self.image.value = figure_png(self.figure)
        self.status.value = self.controller.summary()
