"""The interactive simulator of section 4.1 in the notebook: watch, fly and compare policies.

The paper's simulator has a GUI that draws the UAV, its power as a circle and its path as
arrows, and that can be switched off for speed. Ours is split in two:

- :class:`SimulatorController`, a plain class holding all state and logic (reset, step, play,
  channel, environment preset, policy, human move and power, wind, speed, per-step metrics,
  trajectory playback, the live training view). Tests and scripts drive it directly.
- :class:`SimulatorApp`, the ipywidgets view: every callback is a one-line adapter over a
  controller method, and the drawing functions below render plain matplotlib figures to PNG
  on the Agg canvas (no Qt, no Tk, no ipympl; the kernel's backend is left alone).

Learned policies (behavioural cloning, Q-learning, DQN) are trained lazily with small budgets
the first time they are selected, and cached per world (model, channel, preset). With the live
training view on, the learners report their returns every N episodes while they train.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from numpy.typing import NDArray

from ..checks import is_integer, is_number
from ..fast import fast_mode
from ..baselines import RandomPolicy, ShortestPathPolicy
from ..bc import BehavioralCloning
from ..config import CHANNELS, MODEL_PRESETS, PRESETS, SimConfig
from ..env import UAVEnv
from ..expert import OptimalExpert, demonstrate
from ..irl import ApprenticeshipLearning
from ..policies import HumanPolicy, Policy
from ..trajectories import Trajectory
from ..world import MOVE_NAMES, World
from .playback import draw_trajectory_frame, figure_png, trajectory_html
from .view import WidgetView

__all__ = ["POLICIES", "METRICS", "TrainingBudget", "HumanPolicy", "SimulatorController",
           "draw_app_figure", "draw_training_curve", "SimulatorApp"]

POLICIES = ("expert", "behavioural cloning", "Q-learning", "DQN", "IRL + exact planner",
            "MaxEnt IRL + exact planner", "shortest path", "random", "human")
"""Policy names the app offers, in the order of its menu."""
LEARNED_POLICIES = ("behavioural cloning", "Q-learning", "DQN", "IRL + exact planner",
                    "MaxEnt IRL + exact planner")

METRICS: dict[str, tuple[str, float]] = {
    "throughput_bps": ("throughput (Mbit/s)", 1e-6),  # eq. (6)
    "interference_mw": ("interference (µW)", 1e3),  # eq. (7), summed over neighbour UEs
    "distance_to_destination": ("distance (hops to go)", 1.0),
    "hops": ("hops used", 1.0),
}
"""Per-step metrics of the live panel: info key -> (label, scale to the displayed unit)."""
MAX_TRAINING_UPDATES = 25
"""Most updates of the live training view per apprenticeship iteration (each costs a figure
render): the learner reports every ``max(train_every, ceil(n_episodes / 25))`` episodes."""


@dataclass(frozen=True)
class TrainingBudget:
    """How much training a learned policy gets when first selected (small: it is an app).

    ``demonstrations``/``demo_wind``: expert trajectories behavioural cloning is fitted on
    (with wind for coverage of off-path states); ``qlearning_episodes``/``dqn_episodes``:
    training episodes of each learner per apprenticeship-learning iteration (the paper: 1e4);
    ``irl_iterations``: most iterations of Algorithm 1 (the paper: 10; it stops once D < 0.1);
    ``maxent_iterations``: gradient steps of maximum causal entropy IRL.
    """

    demonstrations: int = 60
    demo_wind: float = 0.3
    qlearning_episodes: int = 10_000
    dqn_episodes: int = 1_000
    irl_iterations: int = 5
    maxent_iterations: int = 600

    def __post_init__(self) -> None:
        for name in ("demonstrations", "qlearning_episodes", "dqn_episodes", "irl_iterations",
                     "maxent_iterations"):
            value = getattr(self, name)
            if not is_integer(value) or value < 1:
                raise ValueError(f"TrainingBudget.{name} = {value!r} is invalid: expected a "
                                 "positive integer")
        if not 0.0 <= self.demo_wind <= 1.0:
            raise ValueError(f"TrainingBudget.demo_wind = {self.demo_wind!r} is invalid: "
                             "expected a probability in [0, 1]")

    @classmethod
    def default(cls, fast: bool | None = None) -> "TrainingBudget":
        """The app's budget; ``fast`` (default: :func:`uavirl_edu.fast_mode`) shrinks it."""
        fast = fast_mode() if fast is None else fast
        if fast:
            return cls(demonstrations=15, qlearning_episodes=1_000, dqn_episodes=100,
                       irl_iterations=2)
        return cls()


Listener = Callable[["SimulatorController"], None]


class SimulatorController:
    """All state and logic of the simulator app; no widgets, no drawing.

    Parameters: ``config`` (default: the paper's world), ``policy`` (one of :data:`POLICIES`),
    ``start_cell`` (default: the source), ``wind`` (probability per step that a gust pushes
    the UAV into a random neighbouring cell after its move), ``speed`` (steps
    per second when playing paced), ``live_training`` and ``train_every`` (the training view is
    updated every ``train_every`` episodes; off for speed), ``budget`` (a
    :class:`TrainingBudget`, default for the current fast mode), ``progress`` (tqdm bars over
    the apprenticeship iterations), ``random_state`` (seeds everything, training included).

    Listeners in :attr:`on_change` are called after every state change (the view redraws);
    listeners in :attr:`on_training` when a training starts, every time the learner reports
    its returns (live training view on, see :meth:`_train_apprentice`) and when it ends.
    """

    def __init__(self, config: SimConfig | None = None, *, policy: str = "shortest path",
                 start_cell: int | None = None, wind: float = 0.0, speed: float = 4.0,
                 live_training: bool = True, train_every: int = 100,
                 budget: TrainingBudget | None = None, progress: bool = False,
                 random_state: int = 0) -> None:
        self.config = config if config is not None else SimConfig()
        self.progress = progress
        self.budget = budget if budget is not None else TrainingBudget.default()
        self.rng = np.random.default_rng(random_state)
        self.on_change: list[Listener] = []
        self.on_training: list[Listener] = []
        self.random_state = random_state
        self._cache: dict[tuple[str, SimConfig], Policy] = {}
        self.env = UAVEnv(self.config)
        self.human = HumanPolicy(self.config.n_powers)
        self.start_cell = self.config.source_cell
        self.wind = 0.0
        self.speed = 4.0
        self.live_training, self.train_every = True, 100
        self.training_policy: str | None = None
        self.training_returns: NDArray[np.float64] = np.zeros(0)
        self.training_segments: list[int] = []
        self.training_status = "no learned policy trained yet"
        self.policy_name = "shortest path"
        self.set_wind(wind)
        self.set_speed(speed)
        self.set_live_training(live_training, train_every)
        if start_cell is not None:
            self._check_cell(start_cell)
            self.start_cell = int(start_cell)
        self.policy: Policy = self.human
        self.set_policy(policy)

    # -- validation ---------------------------------------------------------------------------
    def _check_cell(self, cell: object) -> None:
        n = self.config.n_cells
        if not (is_integer(cell) and 0 <= cell < n):
            raise ValueError(f"start_cell = {cell!r} is invalid: expected a cell id in "
                             f"0..{n - 1}")

    # -- episode ------------------------------------------------------------------------------
    def reset(self, start_cell: int | None = None, wind: float | None = None) -> None:
        """Start a new episode from ``start_cell`` (kept if None) with gust probability
        ``wind`` (kept if None)."""
        if start_cell is not None:
            self._check_cell(start_cell)
            self.start_cell = int(start_cell)
        if wind is not None:
            self.set_wind(wind, notify=False)
        seed = int(self.rng.integers(2**31 - 1))
        self.obs, self.info = self.env.reset(seed=seed, options={"start_cell": self.start_cell})
        self.terminated = self.info["cell"] == self.config.destination_cell
        self.done = self.terminated
        self.gusts: list[tuple[int, int, int]] = []
        self._obs, self._acts, self._infos = [self.obs], [], [self.info]
        self._ues = [self.env.world.ue_positions_m.copy()]
        self._counts = [self.env.world.tables.neighbour_ue_counts.copy()]
        self._notify(self.on_change)

    def step(self) -> bool:
        """One step of the current policy (or the human's move and power); False when the
        episode has already ended.

        Wind as in :func:`uavirl_edu.expert.demonstrate`: after a move that does not end the
        episode, with probability :attr:`wind` a gust pushes the UAV into a random
        neighbouring cell (:meth:`UAVEnv.push`, no hop used); :attr:`gusts` records
        ``(step, cell blown from, cell blown into)``.
        """
        if self.done:
            return False
        action = int(self.policy.act(self.obs, self.info))
        self.obs, _, self.terminated, truncated, self.info = self.env.step(action)
        if self.wind > 0.0 and not (self.terminated or truncated) \
                and self.rng.random() < self.wind:
            neighbours = self.world.grid.neighbour_table[self.info["cell"]]
            target = int(self.rng.choice(neighbours[neighbours >= 0]))
            self.gusts.append((len(self._acts) + 1, int(self.info["cell"]), target))
            self.obs, _, self.terminated, truncated, self.info = self.env.push(target)
        self.done = self.terminated or truncated
        self._obs.append(self.obs)
        self._acts.append(action)
        self._infos.append(self.info)
        self._ues.append(self.world.ue_positions_m.copy())
        self._counts.append(self.world.tables.neighbour_ue_counts.copy())
        self._notify(self.on_change)
        return True

    def play(self, n: int | None = None, *, paced: bool = False) -> int:
        """Up to ``n`` steps (None: to the end of the episode); ``paced`` waits 1/speed s
        between steps so a view can show them. Returns the number of steps taken."""
        if n is not None and not (is_integer(n) and n >= 0):
            raise ValueError(f"n = {n!r} is invalid: expected None or an integer >= 0")
        taken = 0
        while (n is None or taken < n) and self.step():
            taken += 1
            if paced and not self.done:
                time.sleep(1.0 / self.speed)
        return taken

    # -- settings -----------------------------------------------------------------------------
    def _reconfigure(self, **changes: object) -> None:
        self.config = self.config.replace(**changes)
        self.env = UAVEnv(self.config)
        self.human = HumanPolicy(self.config.n_powers, self.human.move,
                                 min(self.human.power_index, self.config.n_powers - 1))
        self.policy = self._policy_for(self.policy_name)
        self.reset()

    def set_channel(self, channel: str) -> None:
        """``"probabilistic"`` (eq. (4)) or ``"los"``; the learned policies of that channel are
        trained (or taken from the cache) when used."""
        if channel not in CHANNELS:
            raise ValueError(f"channel = {channel!r} is invalid: expected one of "
                             f"{list(CHANNELS)}")
        self._reconfigure(channel=channel)

    def set_preset(self, preset: str) -> None:
        """An environment preset of :data:`uavirl_edu.PRESETS` (Al-Hourani's c1, c2, eta)."""
        if preset not in PRESETS:
            raise ValueError(f"preset = {preset!r} is invalid: expected one of "
                             f"{sorted(PRESETS)}")
        self._reconfigure(preset=preset)

    @property
    def model(self) -> str:
        """The whole-model preset in use: ``"paper"`` or ``"reference-code"``."""
        return "reference-code" if self.config.radio_model == "reference-code" else "paper"

    def set_model(self, model: str) -> None:
        """A whole-model preset of :data:`uavirl_edu.config.MODEL_PRESETS` (the paper's model
        or the authors' code's), keeping the channel, environment preset and mobility; the
        other fields take that preset's values."""
        if model not in MODEL_PRESETS:
            raise ValueError(f"model = {model!r} is invalid: expected one of "
                             f"{list(MODEL_PRESETS)}")
        cfg = self.config
        self.config = SimConfig.from_model_preset(model, channel=cfg.channel, preset=cfg.preset,
                                                  ue_mobility=cfg.ue_mobility)
        self._reconfigure()

    def set_mobility(self, on: bool) -> None:
        """UEs random-walk every step (section 2) when ``on``."""
        if not isinstance(on, (bool, np.bool_)):
            raise ValueError(f"mobility = {on!r} is invalid: expected True or False")
        self._reconfigure(ue_mobility=bool(on))

    def set_policy(self, name: str) -> None:
        """Fly ``name`` (one of :data:`POLICIES`) from a fresh episode; the expert and the
        learned policies are trained now if this world has no cached one."""
        if name not in POLICIES:
            raise ValueError(f"policy = {name!r} is invalid: expected one of {list(POLICIES)}")
        self.policy = self._policy_for(name)
        self.policy_name = name
        self.reset()

    def set_human(self, move: int | str, power_index: int) -> None:
        """The human pilot's next move (index 0..5 or a name of ``MOVE_NAMES``) and power."""
        if isinstance(move, str):
            if move not in MOVE_NAMES:
                raise ValueError(f"move = {move!r} is invalid: expected one of "
                                 f"{list(MOVE_NAMES)} or 0..{len(MOVE_NAMES) - 1}")
            move = MOVE_NAMES.index(move)
        self.human.set(move, power_index)
        self._notify(self.on_change)

    def set_wind(self, wind: float, *, notify: bool = True) -> None:
        """Probability per step that a gust pushes the UAV into a random neighbouring cell."""
        if not (is_number(wind) and 0.0 <= wind <= 1.0):
            raise ValueError(f"wind = {wind!r} is invalid: expected a probability in [0, 1]")
        self.wind = float(wind)
        if notify:
            self._notify(self.on_change)

    def set_speed(self, speed: float) -> None:
        """Steps per second when playing paced, and frames per second of the playback."""
        if not (is_number(speed) and 0.0 < speed <= 50.0):
            raise ValueError(f"speed = {speed!r} is invalid: expected steps per second in "
                             "(0, 50]")
        self.speed = float(speed)

    def set_live_training(self, on: bool, every: int | None = None) -> None:
        """Switch the live training view on or off (off is faster); update it every
        ``every`` episodes (kept if None)."""
        if not isinstance(on, (bool, np.bool_)):
            raise ValueError(f"live_training = {on!r} is invalid: expected True or False")
        if every is not None:
            if not (is_integer(every) and every >= 1):
                raise ValueError(f"train_every = {every!r} is invalid: expected an integer "
                                 ">= 1")
            self.train_every = int(every)
        self.live_training = bool(on)

    # -- policies -----------------------------------------------------------------------------
    def _policy_for(self, name: str) -> Policy:
        if name == "human":
            return self.human
        if name == "shortest path":
            return ShortestPathPolicy(self.env, random_state=int(self.rng.integers(2**31 - 1)))
        if name == "random":
            return RandomPolicy(self.env, random_state=int(self.rng.integers(2**31 - 1)))
        key = (name, self._training_config())
        if key not in self._cache:
            self.training_policy, self.training_returns, self.training_segments = name, \
                np.zeros(0), []
            self.training_status = f"training {name}..."
            self._notify(self.on_training)
            start = time.perf_counter()
            self._cache[key] = self._train(name)
            self.training_status = f"{name}: trained in {time.perf_counter() - start:.1f} s"
            self._notify(self.on_training)
        return self._cache[key]

    def _training_config(self) -> SimConfig:
        """Policies are trained on the static world (the UEs' starting layout)."""
        return self.config.replace(ue_mobility=False)

    def _train(self, name: str) -> Policy:
        """Fit ``name`` on the current world with :attr:`budget`, seeded by ``random_state``.

        The expert is the exact planner (:class:`~uavirl_edu.expert.OptimalExpert`);
        behavioural cloning is fitted on windy expert demonstrations (section 3.5); Q-learning
        and the DQN are the policies that apprenticeship learning (Algorithm 1) returns from
        the expert's demonstration, as in the paper; "IRL + exact planner" is Algorithm 1 with
        the exact planner as its RL step (the recovered reward planned over the true state);
        "MaxEnt IRL + exact planner" plans the reward of maximum causal entropy IRL exactly.
        """
        env = UAVEnv(self._training_config())
        expert = OptimalExpert().fit(env)
        if name == "expert":
            return expert
        rng = np.random.default_rng(self.random_state)
        if name == "behavioural cloning":
            demos = demonstrate(env, expert, self.budget.demonstrations, rng,
                                wind=self.budget.demo_wind)
            return BehavioralCloning(random_state=self.random_state).fit(demos)
        if name == "MaxEnt IRL + exact planner":
            from ..maxent import MaxEntIRL

            maxent = MaxEntIRL(max_iter=self.budget.maxent_iterations,
                               random_state=self.random_state).fit(
                demonstrate(env, expert, 1, rng), env)
            return OptimalExpert().fit(env, maxent.unit_weights_)
        # imported on first use: uavirl_edu.learners loads torch (about 2 s), which the app
        # needs only once a learner is picked
        from ..learners import DQN, QLearningLFA

        if name == "IRL + exact planner":
            learner: Any = OptimalExpert()
        elif name == "DQN":
            learner = DQN(n_episodes=self.budget.dqn_episodes, random_state=self.random_state)
        else:
            learner = QLearningLFA(n_episodes=self.budget.qlearning_episodes,
                                   random_state=self.random_state)
        return self._train_apprentice(learner, env, demonstrate(env, expert, 1, rng))

    def is_cached(self, name: str) -> bool:
        """True when ``name`` is trained for the current world (model, channel, preset)."""
        return (name, self._training_config()) in self._cache

    def _train_apprentice(self, learner: Any, env: UAVEnv,
                          demonstrations: list[Trajectory]) -> ApprenticeshipLearning:
        """Apprenticeship learning with ``learner``, feeding the training view.

        :attr:`training_returns` are the per-episode returns of every iteration so far, and
        :attr:`training_segments` the episode at which each iteration starts (each iteration
        has its own reward weights, so the curves are not joined). With :attr:`live_training`
        on, the learner updates them (and the view) every :attr:`train_every` episodes (at
        most :data:`MAX_TRAINING_UPDATES` times per iteration) while it trains; off, it
        trains without a callback (faster). Either way they are set from ``history_`` at the
        end.
        """
        runs: list[NDArray[np.float64]] = []  # the returns of each iteration so far

        def show(iteration: int, episodes_done: int, returns: NDArray[np.float64]) -> None:
            del runs[iteration - 1:]
            runs.append(returns)
            self._set_training_returns(runs)
            self._notify(self.on_training)

        irl = ApprenticeshipLearning(learner, max_iter=self.budget.irl_iterations,
                                     random_state=self.random_state, progress=self.progress)
        episodes = getattr(learner, "n_episodes", 0)  # the exact planner trains no episodes
        every = max(self.train_every, -(-episodes // MAX_TRAINING_UPDATES))
        irl.fit(demonstrations, env, callback=show if self.live_training else None,
                callback_every=every)
        self._set_training_returns([record.episode_returns for record in irl.history_])
        return irl

    def _set_training_returns(self, runs: list[NDArray[np.float64]]) -> None:
        self.training_returns = np.concatenate(runs)
        self.training_segments = np.cumsum([0] + [len(r) for r in runs])[:-1].tolist()

    # -- what the view shows ------------------------------------------------------------------
    @property
    def world(self) -> World:
        """The environment's world (a new one after each reset when the UEs move)."""
        return self.env.world

    @property
    def trajectory(self) -> Trajectory:
        """The current episode so far."""
        return Trajectory(np.array(self._obs), np.array(self._acts, dtype=np.int64),
                          tuple(self._infos), terminal=bool(self.terminated))

    def metrics(self) -> dict[str, NDArray[np.float64]]:
        """Per-state history of every metric in :data:`METRICS` (T + 1 values each)."""
        return {key: np.array([float(info[key]) for info in self._infos]) for key in METRICS}

    def ue_history(self) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """UE positions (T+1, n_ues, 2) and neighbour-UE counts (T+1, n_cells) per state."""
        return np.array(self._ues), np.array(self._counts)

    def animation_html(self, trajectory: Trajectory | None = None) -> str:
        """HTML/JavaScript playback (``to_jshtml``) of ``trajectory`` (default: the current
        episode, with its moving UEs) at :attr:`speed` frames per second."""
        interval = 1000.0 / self.speed
        if trajectory is None:
            ues, counts = self.ue_history()
            return trajectory_html(self.world, self.trajectory, interval_ms=interval,
                                   ue_positions_m=ues, neighbour_ue_counts=counts,
                                   gusts=self.gusts)
        return trajectory_html(self.world, trajectory, interval_ms=interval)

    def _notify(self, listeners: list[Listener]) -> None:
        for listener in listeners:
            listener(self)


# -- drawing (plain matplotlib on an ``ax`` / a ``Figure``) ----------------------------------
def _status(controller: SimulatorController) -> str:
    if controller.terminated:
        return "reached the destination"
    if controller.done:
        return "hop limit used up"
    return "flying"


def draw_app_figure(fig: Figure, controller: SimulatorController) -> list[Axes]:
    """The app's picture: the map with the episode so far (left) and small running plots of
    every metric of :data:`METRICS` (right). Clears ``fig`` first; returns the axes."""
    fig.clear()
    grid = fig.add_gridspec(len(METRICS), 2, width_ratios=(1.6, 1.0), hspace=0.15,
                            left=0.07, right=0.98, top=0.93, bottom=0.08, wspace=0.28)
    ax_map = fig.add_subplot(grid[:, 0])
    trajectory = controller.trajectory
    draw_trajectory_frame(ax_map, controller.world, trajectory, len(trajectory),
                          gusts=controller.gusts)
    gusts = f", {len(controller.gusts)} gusts (dashed)" if controller.gusts else ""
    ax_map.set_title(f"{controller.policy_name}: step {len(trajectory)}, {_status(controller)}"
                     f"\n{controller.config.channel} channel, {controller.config.preset}{gusts}",
                     fontsize=9)
    axes = [ax_map]
    history = controller.metrics()
    steps = np.arange(len(trajectory) + 1)
    for row, (key, (label, scale)) in enumerate(METRICS.items()):
        ax = fig.add_subplot(grid[row, 1])
        ax.plot(steps, history[key] * scale, marker="o", markersize=3, color="tab:purple")
        ax.set_xlim(-0.3, controller.config.hop_limit + 0.3)
        ax.set_ylabel(label, fontsize=7)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
        if row < len(METRICS) - 1:
            ax.tick_params(labelbottom=False)
        axes.append(ax)
    axes[-1].set_xlabel("step", fontsize=8)
    return axes


def draw_training_curve(ax: Axes, returns: NDArray[np.float64], every: int,
                        title: str = "", segments: Sequence[int] = (0,)) -> list:
    """Accumulated reward of each training episode and its running mean over ``every``
    episodes (the reward-convergence plots of Fig. 6 and 7); ``segments`` are the episodes at
    which apprenticeship iterations start (a dashed line each, means not joined across)."""
    artists: list = []
    if returns.size:
        episodes = np.arange(1, returns.size + 1)
        artists += ax.plot(episodes, returns, color="0.75", linewidth=0.6, label="episode")
        bounds = [b for b in segments if b < returns.size] + [returns.size]
        for i, (lo, hi) in enumerate(zip(bounds[:-1], bounds[1:])):
            window = min(every, hi - lo)
            mean = np.convolve(returns[lo:hi], np.ones(window) / window, mode="valid")
            artists += ax.plot(episodes[lo + window - 1:hi], mean, color="tab:purple",
                               label=f"mean of {every}" if i == 0 else None)
            if lo > 0:
                artists.append(ax.axvline(lo + 0.5, color="k", linestyle="--", linewidth=0.8))
        ax.legend(fontsize=7, loc="lower right")
    ax.set_xlabel("training episode (dashed: next IRL iteration)", fontsize=8)
    ax.set_ylabel("accumulated reward", fontsize=8)
    ax.set_title(title, fontsize=9)
    ax.tick_params(labelsize=7)
    return artists


def _live_panel_html(controller: SimulatorController) -> str:
    info = controller.info
    rows = [("policy", controller.policy_name), ("status", _status(controller)),
            ("step", f"{info['hops']} of {controller.config.hop_limit}"),
            ("cell", str(info["cell"])),
            ("power", f"{info['power_mw']:.0f} mW"),
            ("neighbour UEs", str(info["neighbour_ues"]))]
    rows += [(label, f"{info[key] * scale:.3f}") for key, (label, scale) in METRICS.items()]
    rows.append(("wind gusts", str(len(controller.gusts))))
    cells = "".join(f"<tr><td>{k}</td><td><b>{v}</b></td></tr>" for k, v in rows)
    return f"<table style='font-size:12px'>{cells}</table>"


# -- the ipywidgets view --------------------------------------------------------------------
class SimulatorApp(WidgetView):
    """The simulator in the notebook: ``display(SimulatorApp())``.

    Every widget callback is a one-line adapter over a :class:`SimulatorController` method
    (``app.controller``); the figures are rendered to PNG into ``Image`` widgets, so the app
    needs neither ipympl nor a GUI toolkit. Keyword arguments go to the controller.
    """

    def __init__(self, controller: SimulatorController | None = None, **kwargs: Any) -> None:
        import ipywidgets as W

        kwargs.setdefault("progress", True)
        c = self.controller = controller if controller is not None else \
            SimulatorController(**kwargs)
        cfg = c.config
        self.figure = Figure(figsize=(8.6, 5.4))
        self.training_figure = Figure(figsize=(4.2, 2.6))
        self.training_figure.subplots_adjust(left=0.2, bottom=0.2)
        small = W.Layout(width="auto")
        self.policy = W.Dropdown(options=POLICIES, value=c.policy_name, description="policy")
        self.channel = W.Dropdown(options=CHANNELS, value=cfg.channel, description="channel")
        self.preset = W.Dropdown(options=sorted(PRESETS), value=cfg.preset,
                                 description="preset")
        self.model = W.Dropdown(options=list(MODEL_PRESETS), value=c.model, description="model")
        self.mobility = W.Checkbox(value=cfg.ue_mobility, description="UEs move")
        self.start_cell = W.IntSlider(value=c.start_cell, min=0, max=cfg.n_cells - 1,
                                      description="start cell")
        self.wind = W.FloatSlider(value=c.wind, min=0.0, max=1.0, step=0.05,
                                  description="wind")
        self.speed = W.FloatSlider(value=c.speed, min=0.5, max=20.0, step=0.5,
                                   description="steps/s")
        self.move = W.ToggleButtons(options=list(MOVE_NAMES), value=MOVE_NAMES[c.human.move],
                                    description="move", style={"button_width": "52px"})
        self.power = W.Dropdown(options=self._power_options(), value=c.human.power_index,
                                description="power")
        self.reset_button = W.Button(description="reset", icon="undo", layout=small)
        self.step_button = W.Button(description="step", icon="step-forward", layout=small)
        self.play_button = W.Button(description="play", icon="play", layout=small)
        self.replay_button = W.Button(description="replay as animation", icon="film",
                                      layout=small)
        self.live_training = W.Checkbox(value=c.live_training, description="live training view")
        self.train_every = W.IntSlider(value=c.train_every, min=10, max=1000, step=10,
                                       description="every N ep.")
        self.map_image = W.Image(format="png")
        self.training_image = W.Image(format="png", layout=W.Layout(width="340px"))
        self.panel = W.HTML()
        self.animation = W.Output()
        self.progress = W.Output()  # tqdm bars of apprenticeship learning while it trains
        self.animation_html = ""  # the last playback shown below the app

        # thin adapters: widget event -> controller method (those that may train a learned
        # policy run inside the progress output, where its tqdm bars appear)
        def training(method: Callable[[Any], None]) -> Callable[[dict], None]:
            def adapter(change: dict) -> None:
                with self.progress:
                    method(change["new"])
            return adapter

        self.policy.observe(training(c.set_policy), names="value")
        self.channel.observe(training(c.set_channel), names="value")
        self.preset.observe(training(c.set_preset), names="value")
        self.model.observe(training(c.set_model), names="value")
        self.mobility.observe(training(c.set_mobility), names="value")
        self.start_cell.observe(lambda ch: c.reset(start_cell=ch["new"]), names="value")
        self.wind.observe(lambda ch: c.set_wind(ch["new"]), names="value")
        self.speed.observe(lambda ch: c.set_speed(ch["new"]), names="value")
        self.move.observe(lambda ch: c.set_human(ch["new"], self.power.value), names="value")
        self.power.observe(lambda ch: c.set_human(self.move.value, ch["new"]), names="value")
        self.live_training.observe(lambda ch: c.set_live_training(ch["new"]), names="value")
        self.train_every.observe(lambda ch: c.set_live_training(c.live_training, ch["new"]),
                                 names="value")
        self.reset_button.on_click(lambda _: c.reset())
        self.step_button.on_click(lambda _: c.step())
        self.play_button.on_click(lambda _: c.play(paced=True))
        self.replay_button.on_click(lambda _: self.show_animation())
        c.on_change.append(lambda _: self.redraw())
        c.on_training.append(lambda _: self.redraw_training())

        self.widget = W.VBox([
            W.HBox([self.policy, self.channel, self.preset, self.model, self.mobility]),
            W.HBox([self.start_cell, self.wind, self.speed]),
            W.HBox([self.move, self.power]),
            W.HBox([self.reset_button, self.step_button, self.play_button, self.replay_button,
                    self.live_training, self.train_every]),
            W.HBox([self.map_image, W.VBox([self.panel, self.training_image])]),
            self.progress,
            self.animation,
        ])
        self.redraw()
        self.redraw_training()

    def redraw(self) -> None:
        """Draw the map, the running plots and the live panel from the controller's state."""
        c = self.controller
        self.move.disabled = self.power.disabled = c.policy_name != "human"
        if self.power.options != self._power_options():  # another model's powers
            self.power.options = self._power_options()
        draw_app_figure(self.figure, c)
        self.map_image.value = figure_png(self.figure)
        self.panel.value = _live_panel_html(c)

    def _power_options(self) -> tuple[tuple[str, int], ...]:
        return tuple((f"{p:.0f} mW", i) for i, p in enumerate(self.controller.config.powers_mw))

    def redraw_training(self) -> None:
        """Draw the live training view (the returns the last trained learner reported)."""
        c = self.controller
        self.training_figure.clear()
        draw_training_curve(self.training_figure.add_subplot(), c.training_returns,
                            c.train_every, c.training_status, c.training_segments or (0,))
        self.training_image.value = figure_png(self.training_figure)

    def show_animation(self) -> None:
        """Replay the current episode as a JavaScript animation below the app."""
        from IPython.display import HTML, display

        self.animation_html = self.controller.animation_html()
        self.animation.clear_output(wait=True)
        with self.animation:
            display(HTML(self.animation_html))

    def screenshot(self, path: str) -> None:
        """Save the app's picture (map and running plots) as a PNG, atomically."""
        from ..atomic_files import atomic_write

        png = figure_png(self.figure, dpi=100)
        atomic_write(path, lambda handle: handle.write(png))

