"""The simulator of section 4.1 without widgets: :class:`SimulatorController` holds all state
and logic of the app (reset, step, play, channel, environment preset, policy, human move and
power, wind, speed, per-step metrics, trajectory playback, the live training view). Tests and
scripts drive it directly; :class:`~uavirl_edu.widgets.app.SimulatorApp` is its view.

The policy menu is the registry of methods (:mod:`uavirl_edu.evaluation.methods`, those with
``in_app``). Learned policies are trained lazily with small budgets the first time they are
selected (:func:`uavirl_edu.evaluation.fitting.fit_method`), and cached per world (model, channel,
preset). With the live training view on, the learners report their returns every N episodes
while they train.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from ..evaluation import methods as registry
from ..evaluation.budgets import Budget
from .._internal.checks import is_integer, is_number
from ..sim.config import CHANNELS, MODEL_PRESETS, PRESETS, SimConfig
from ..sim.env import UAVEnv
from ..evaluation.fitting import fit_method
from ..plots.labels import PANEL_METRICS
from ..sim.policies import HumanPolicy, Policy
from ..sim.trajectories import Trajectory
from ..sim.wind import RandomWind
from ..sim.world import MOVE_NAMES, World
from .playback import trajectory_html

__all__ = ["policy_names", "MAX_TRAINING_UPDATES", "SimulatorController"]

def policy_names() -> tuple[str, ...]:
    """The app's policy menu: every registered method with ``in_app``, in registry order."""
    return registry.names(app=True)


MAX_TRAINING_UPDATES = 25
"""Most updates of the live training view per apprenticeship iteration (each costs a figure
render): the learner reports every ``max(train_every, ceil(n_episodes / 25))`` episodes."""


Listener = Callable[["SimulatorController"], None]


class SimulatorController:
    """All state and logic of the simulator app; no widgets, no drawing.

    Parameters: ``config`` (default: the paper's world), ``policy`` (one of
    :func:`policy_names`),
    ``start_cell`` (default: the source), ``wind`` (probability per step that a gust pushes
    the UAV into a random neighbouring cell after its move), ``speed`` (steps
    per second when playing paced), ``live_training`` and ``train_every`` (the training view is
    updated every ``train_every`` episodes; off for speed), ``budget`` (a
    :class:`~uavirl_edu.evaluation.budgets.Budget`, default :meth:`Budget.app` for the current
    fast mode), ``progress`` (tqdm bars over
    the apprenticeship iterations), ``random_state`` (seeds everything, training included).

    Listeners in :attr:`on_change` are called after every state change (the view redraws);
    listeners in :attr:`on_training` when a training starts, every time the learner reports
    its returns (live training view on, see :meth:`_train`) and when it ends.
    """

    def __init__(self, config: SimConfig | None = None, *, policy: str = "shortest_path",
                 start_cell: int | None = None, wind: float = 0.0, speed: float = 4.0,
                 live_training: bool = True, train_every: int = 100,
                 budget: Budget | None = None, progress: bool = False,
                 random_state: int = 0) -> None:
        self.config = config if config is not None else SimConfig()
        self.progress = progress
        self.budget = budget if budget is not None else Budget.app()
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
        self.policy_name = "shortest_path"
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
        self._flight = RandomWind(self.env, self.wind, self.rng)
        self.obs, self.info = self._flight.reset(seed=seed,
                                                 options={"start_cell": self.start_cell})
        self.terminated = self.info["cell"] == self.config.destination_cell
        self.done = self.terminated
        self._obs, self._acts, self._infos = [self.obs], [], [self.info]
        self._ues = [self.env.world.ue_positions_m.copy()]
        self._counts = [self.env.world.tables.neighbour_ue_counts.copy()]
        self._notify(self.on_change)

    def step(self) -> bool:
        """One step of the current policy (or the human's move and power); False when the
        episode has already ended.

        Wind as in :func:`uavirl_edu.expert.demonstrate` (:class:`~uavirl_edu.sim.wind.RandomWind`):
        after a move that does not end the episode, with probability :attr:`wind` a gust
        pushes the UAV into a random neighbouring cell (no hop used); :attr:`gusts` records
        ``(step, cell blown from, cell blown into)``.
        """
        if self.done:
            return False
        action = int(self.policy.act(self.obs, self.info))
        self._flight.probability = self.wind
        self.obs, _, self.terminated, truncated, self.info = self._flight.step(action)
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
        """A whole-model preset of :data:`uavirl_edu.sim.config.MODEL_PRESETS` (the paper's model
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
        """Fly ``name`` (one of :func:`policy_names`) from a fresh episode; the expert and the
        learned policies are trained now if this world has no cached one."""
        if name not in policy_names():
            raise ValueError(f"policy = {name!r} is invalid: expected one of "
                             f"{list(policy_names())}")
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
        family = registry.get(name).family
        if family == registry.HUMAN:
            return self.human
        if family == registry.BASELINE:
            return fit_method(name, self.env, self.budget,
                              random_state=int(self.rng.integers(2**31 - 1)))
        key = (name, self._training_config())
        if key not in self._cache:
            label = registry.LABELS[name]
            self.training_policy, self.training_returns, self.training_segments = name, \
                np.zeros(0), []
            self.training_status = f"training {label}..."
            self._notify(self.on_training)
            start = time.perf_counter()
            self._cache[key] = self._train(name)
            self.training_status = f"{label}: trained in {time.perf_counter() - start:.1f} s"
            self._notify(self.on_training)
        return self._cache[key]

    def _training_config(self) -> SimConfig:
        """Policies are trained on the static world (the UEs' starting layout)."""
        return self.config.replace(ue_mobility=False)

    def is_cached(self, name: str) -> bool:
        """True when ``name`` is trained for the current world (model, channel, preset)."""
        return (name, self._training_config()) in self._cache

    def _train(self, name: str) -> Policy:
        """Fit ``name`` on the current (static) world with :attr:`budget`, seeded by
        ``random_state`` (:func:`~uavirl_edu.evaluation.fitting.fit_method`), feeding the training
        view.

        For apprenticeship learning, :attr:`training_returns` are the per-episode returns of
        every iteration so far, and :attr:`training_segments` the episode at which each
        iteration starts (each iteration has its own reward weights, so the curves are not
        joined). With :attr:`live_training` on, the learner updates them (and the view) every
        :attr:`train_every` episodes (at most :data:`MAX_TRAINING_UPDATES` times per
        iteration) while it trains; off, it trains without a callback (faster). Either way
        they are set from ``history_`` at the end.
        """
        runs: list[NDArray[np.float64]] = []  # the returns of each iteration so far

        def show(iteration: int, episodes_done: int, returns: NDArray[np.float64]) -> None:
            del runs[iteration - 1:]
            runs.append(returns)
            self._set_training_returns(runs)
            self._notify(self.on_training)

        episodes = registry.get(name).episodes(self.budget)
        every = max(self.train_every, -(-episodes // MAX_TRAINING_UPDATES))
        fitted = fit_method(name, UAVEnv(self._training_config()), self.budget,
                            random_state=self.random_state,
                            callback=show if self.live_training else None,
                            callback_every=every, progress=self.progress)
        if registry.get(name).family == registry.APPRENTICESHIP:
            self._set_training_returns([record.episode_returns for record in fitted.history_])
        return fitted

    def _set_training_returns(self, runs: list[NDArray[np.float64]]) -> None:
        self.training_returns = np.concatenate(runs)
        self.training_segments = np.cumsum([0] + [len(r) for r in runs])[:-1].tolist()

    # -- what the view shows ------------------------------------------------------------------
    @property
    def gusts(self) -> list[tuple[int, int, int]]:
        """The gusts of the current episode: ``(step, cell blown from, cell blown into)``."""
        return self._flight.gusts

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
        """Per-state history of every metric in :data:`PANEL_METRICS` (T + 1 values each)."""
        return {key: np.array([float(info[key]) for info in self._infos]) for key in PANEL_METRICS}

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
