"""Chapter 5 in the notebook: train Q-learning with linear function approximation (Algorithm 2,
section 3.3) with chosen settings and watch it learn.

:class:`QLearningTrainer` is the plain controller: it holds the environment, the reward weights
and the learner's settings (the basis of eq. (25), the SGD step size alpha of eq. (28), the
floor of the epsilon-greedy schedule, the episodes, the seed), trains
:class:`~uavirl_edu.learners.QLearningLFA` and scores the result by its exact regret
(:func:`~uavirl_edu.regret.regret`). :class:`QLearningTrainerView` is a thin ipywidgets adapter:
the controls set the settings, a button trains, and the picture shows the accumulated reward
per episode (as Fig. 7) while training, then the greedy path of eq. (24) on the map.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import ArrayLike, NDArray

from .._internal.checks import is_number
from ..sim.env import UAVEnv
from ..sim.models.paper import DEFAULT_EXPERT_WEIGHTS
from ..expert import OptimalExpert
from ..sim.features import check_weights
from ..learners.qlearning_lfa import QLearningLFA
from ..learners.exploration import epsilon_schedule
from ..plots import draw_path, draw_world
from ..plots.training import plot_episode_returns
from ..regret import Regret, regret
from ..sim.trajectories import Trajectory, rollout
from .playback import figure_png
from .view import WidgetView

__all__ = ["BASIS_CHOICES", "MAX_EPISODES", "QLearningTrainer", "QLearningTrainerView"]

BASIS_CHOICES = ("onehot", "raw")
"""The feature maps x(s) of eq. (25) offered: the one-hot of the observation, the paper's
``[1, phi(s)]``."""
MAX_EPISODES = 50_000
"""The most training episodes the panel accepts (the paper trains 1e4)."""
_BASIS_LABELS = {"onehot": "one-hot", "raw": "raw [1, phi]"}


class QLearningTrainer:
    """Algorithm 2 on ``env`` with the reward ``weights . phi`` (default: the expert's
    weights), with adjustable settings.

    :meth:`train` fits a fresh :class:`~uavirl_edu.learners.QLearningLFA` with the current
    settings (the learner's other parameters keep their defaults) and keeps it in
    :attr:`model`, its exact regret in :attr:`score`, its greedy flight from the source in
    :attr:`path` and the settings it trained with in :attr:`trained_settings`. A training
    that diverges leaves :attr:`model` None and the library's message in :attr:`error`.
    Listeners in :attr:`on_progress` get ``(episodes_done, returns_so_far)`` about
    :attr:`progress_updates` times during a training; listeners in :attr:`on_change` are
    called after every training.
    """

    def __init__(self, env: UAVEnv | None = None, weights: ArrayLike | None = None, *,
                 basis: str = "onehot", learning_rate: float = 1.0, epsilon_min: float = 0.1,
                 n_episodes: int = 2_000, seed: int = 0, progress_updates: int = 5) -> None:
        self.env = env if env is not None else UAVEnv()
        self.weights = check_weights(DEFAULT_EXPERT_WEIGHTS if weights is None else weights)
        if isinstance(progress_updates, bool) or not isinstance(
                progress_updates, (int, np.integer)) or progress_updates < 1:
            raise ValueError(f"progress_updates = {progress_updates!r} is invalid: expected "
                             "an integer >= 1")
        self.progress_updates = int(progress_updates)
        self.set_basis(basis)
        self.set_learning_rate(learning_rate)
        self.set_epsilon_min(epsilon_min)
        self.set_n_episodes(n_episodes)
        self.set_seed(seed)
        self.model: QLearningLFA | None = None
        self.score: Regret | None = None
        self.path: Trajectory | None = None
        self.error: str | None = None
        self.trained_settings: dict[str, Any] | None = None
        self.returns: NDArray[np.float64] = np.zeros(0)
        self.on_progress: list[Callable[[int, NDArray[np.float64]], None]] = []
        self.on_change: list[Callable[[QLearningTrainer], None]] = []
        self._expert_path: Trajectory | None = None

    # -- settings ---------------------------------------------------------------------------
    def set_basis(self, basis: str) -> None:
        """The feature map x(s) of eq. (25), one of :data:`BASIS_CHOICES`."""
        if basis not in BASIS_CHOICES:
            raise ValueError(f"basis = {basis!r} is invalid: expected one of "
                             f"{list(BASIS_CHOICES)}")
        self.basis = basis

    def set_learning_rate(self, learning_rate: float) -> None:
        """alpha, the SGD step size of eq. (28), with 0 < alpha <= 1."""
        if not (is_number(learning_rate) and 0.0 < float(learning_rate) <= 1.0):
            raise ValueError(f"learning_rate = {learning_rate!r} is invalid: expected a "
                             "number with 0 < learning_rate <= 1")
        self.learning_rate = float(learning_rate)

    def set_epsilon_min(self, epsilon_min: float) -> None:
        """The floor of the epsilon-greedy schedule of Algorithm 2, in [0, 1]."""
        if not (is_number(epsilon_min) and 0.0 <= float(epsilon_min) <= 1.0):
            raise ValueError(f"epsilon_min = {epsilon_min!r} is invalid: expected a number "
                             "in [0, 1]")
        self.epsilon_min = float(epsilon_min)

    def set_n_episodes(self, n_episodes: int) -> None:
        """NUM_EPS, the training episodes: an integer in 1..:data:`MAX_EPISODES`."""
        if isinstance(n_episodes, bool) or not isinstance(n_episodes, (int, np.integer)) \
                or not 1 <= n_episodes <= MAX_EPISODES:
            raise ValueError(f"n_episodes = {n_episodes!r} is invalid: expected an integer "
                             f"in 1..{MAX_EPISODES}")
        self.n_episodes = int(n_episodes)

    def set_seed(self, seed: int) -> None:
        """The seed of the exploration, an integer >= 0."""
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed = {seed!r} is invalid: expected an integer >= 0")
        self.seed = int(seed)

    def settings(self) -> dict[str, Any]:
        """The current settings, by the names of :class:`QLearningLFA`'s parameters."""
        return {"basis": self.basis, "learning_rate": self.learning_rate,
                "epsilon_min": self.epsilon_min, "n_episodes": self.n_episodes,
                "random_state": self.seed}

    def make_learner(self) -> QLearningLFA:
        """A fresh, unfitted learner with the current settings."""
        return QLearningLFA(**self.settings())

    # -- training ---------------------------------------------------------------------------
    def train(self) -> QLearningLFA | None:
        """Train with the current settings; returns the fitted learner, or None when it
        diverged (the message is then in :attr:`error`)."""
        settings = self.settings()
        self.model, self.score, self.path, self.error = None, None, None, None
        self.returns = np.zeros(0)
        every = max(1, self.n_episodes // self.progress_updates)

        def report(done: int, returns: NDArray[np.float64]) -> None:
            self.returns = np.asarray(returns, dtype=float)
            for listener in self.on_progress:
                listener(done, self.returns)

        try:
            model = self.make_learner().fit(self.env, self.weights, callback=report,
                                            callback_every=every)
        except ValueError as error:  # theta diverged: the library names the run and the step
            self.error = str(error)
        else:
            self.model, self.returns = model, np.asarray(model.episode_returns_, dtype=float)
            self.score = regret(model, self.env, self.weights)
            self.path = rollout(self.env, model)
        self.trained_settings = settings
        for listener in self.on_change:
            listener(self)
        return self.model

    def expert_path(self) -> Trajectory:
        """The exact expert's flight from the source under the same weights (the yardstick)."""
        if self._expert_path is None:
            self._expert_path = rollout(self.env, OptimalExpert().fit(self.env, self.weights))
        return self._expert_path

    def describe(self, settings: dict[str, Any] | None = None) -> str:
        """``"one-hot, alpha = 1, epsilon floor 0.1, 2000 episodes, seed 0"``."""
        s = self.settings() if settings is None else settings
        return (f"{_BASIS_LABELS[s['basis']]}, alpha = {s['learning_rate']:g}, epsilon floor "
                f"{s['epsilon_min']:g}, {s['n_episodes']} episodes, seed {s['random_state']}")

    def summary(self) -> str:
        """One line about the last training."""
        if self.trained_settings is None:
            return "not trained yet: choose the settings and press train"
        head = self.describe(self.trained_settings)
        if self.error is not None:
            return f"{head}: {self.error}"
        path, score = self.path, self.score
        flight = (f"the greedy path reaches the destination in {len(path.cells) - 1} hops"
                  if path.terminal else "the greedy path does not reach the destination")
        return (f"{head}: {flight}; normalised regret {score.normalised_source:.3f} from the "
                f"source, {score.normalised_mean:.3f} over all start cells")

    def draw(self, fig: Figure, returns: ArrayLike | None = None) -> None:
        """Left: the accumulated reward per episode with the epsilon schedule; right: the
        greedy path beside the expert's. ``returns`` (the returns so far) draws a frame of
        a training under way, the right side then says how far it is."""
        fig.clear()
        ax_r, ax_map = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.4, 1],
                                                       "wspace": 0.35})
        shown = self.returns if returns is None else np.asarray(returns, dtype=float)
        settings = self.trained_settings if returns is None and self.trained_settings else \
            self.settings()
        n = settings["n_episodes"]
        if shown.size:
            plot_episode_returns(ax_r, shown)
            ax_r.set_xlim(0, n)
            ax_r.legend(fontsize=8, loc="lower right")
        else:
            ax_r.text(0.5, 0.5, "press train", ha="center", transform=ax_r.transAxes)
        ax_eps = ax_r.twinx()
        ax_eps.plot(epsilon_schedule(n, settings["epsilon_min"]), color="0.5", ls="--", lw=1)
        ax_eps.set_ylim(0, 1.05)
        ax_eps.set_ylabel("epsilon (dashed)", color="0.4")
        ax_r.set_title(self.describe(settings), fontsize=9)
        if returns is not None:  # while training: no map (drawing it costs most of a frame)
            ax_map.set_axis_off()
            ax_map.text(0.5, 0.5, f"training: {shown.size} of {n} episodes", ha="center",
                        transform=ax_map.transAxes)
            return
        draw_world(ax_map, self.env.world, labels=False)
        expert = self.expert_path()
        draw_path(ax_map, self.env.world, expert.cells, expert.power_indices,
                  colour="tab:green", label="expert")
        if self.error is not None:
            ax_map.set_title("diverged: theta is no longer finite", fontsize=9,
                             color="tab:red")
        elif self.path is not None:
            draw_path(ax_map, self.env.world, self.path.cells, self.path.power_indices,
                      colour="tab:purple", label="greedy policy, eq. (24)")
            ax_map.set_title(f"normalised regret {self.score.normalised_source:.3f} "
                             f"(source), {self.score.normalised_mean:.3f} (all starts)",
                             fontsize=9)
        ax_map.legend(fontsize=8, loc="lower right")


class QLearningTrainerView(WidgetView):
    """ipywidgets for :class:`QLearningTrainer`: ``display(QLearningTrainerView(trainer))``.

    The picture is redrawn while training (the return curve so far) and after it."""

    def __init__(self, controller: QLearningTrainer | None = None) -> None:
        import ipywidgets as W

        c = self.controller = controller if controller is not None else QLearningTrainer()
        self.figure = Figure(figsize=(11, 4.2))
        self.basis = W.Dropdown(options=[(_BASIS_LABELS[b], b) for b in BASIS_CHOICES],
                                value=c.basis, description="basis")
        self.learning_rate = W.FloatLogSlider(value=c.learning_rate, base=10, min=-3, max=0,
                                              step=0.25, description="alpha",
                                              readout_format=".3g")
        self.epsilon_min = W.FloatSlider(value=c.epsilon_min, min=0.0, max=1.0, step=0.05,
                                         description="epsilon floor")
        self.n_episodes = W.BoundedIntText(value=c.n_episodes, min=1, max=MAX_EPISODES,
                                           description="episodes")
        self.seed = W.BoundedIntText(value=c.seed, min=0, max=2**31 - 1, description="seed")
        self.train_button = W.Button(description="train", icon="play", button_style="primary")
        self.image = W.Image(format="png")
        self.status = W.HTML(c.summary())

        self.basis.observe(lambda ch: c.set_basis(ch["new"]), names="value")
        self.learning_rate.observe(lambda ch: c.set_learning_rate(ch["new"]), names="value")
        self.epsilon_min.observe(lambda ch: c.set_epsilon_min(ch["new"]), names="value")
        self.n_episodes.observe(lambda ch: c.set_n_episodes(ch["new"]), names="value")
        self.seed.observe(lambda ch: c.set_seed(ch["new"]), names="value")
        self.train_button.on_click(lambda _: self.train())
        c.on_progress.append(self._show_progress)
        c.on_change.append(lambda _: self.redraw())

        rows = [W.HBox([self.basis, self.learning_rate, self.epsilon_min]),
                W.HBox([self.n_episodes, self.seed, self.train_button])]
        self.widget = W.VBox([*rows, self.status, self.image])
        self.redraw()

    def train(self) -> None:
        """What the train button does: train, the button disabled meanwhile."""
        self.train_button.disabled = True
        try:
            self.status.value = f"training: {self.controller.describe()} ..."
            self.controller.train()
        finally:
            self.train_button.disabled = False

    def _show_progress(self, done: int, returns: NDArray[np.float64]) -> None:
        if done < self.controller.n_episodes:  # the last report is followed by redraw()
            self.controller.draw(self.figure, returns)
            self.image.value = figure_png(self.figure)

    def redraw(self) -> None:
        self.controller.draw(self.figure)
        self.image.value = figure_png(self.figure)
        self.status.value = self.controller.summary()
