"""Evaluation of section 4: scenarios, rollouts, per-step metrics and statistics over runs.

The paper compares five ways to fly (IRL + Q-learning, IRL + DQN, behavioural cloning, the
shortest path, a random policy) on two scenarios, each under the two UAV channels:

- **nominal** (section 4.5): the UAV starts in the source cell;
- **wind** (section 4.6): a gust pushes the UAV into cell 5 before it starts, a start state the
  expert never demonstrated.

Every method is trained and flown once per *run*; run ``k`` uses seed ``k`` for everything it
draws (the learners, the IRL loop, the demonstrations, the baselines' random powers). The
exact optimum (:class:`~uavirl_edu.expert.OptimalExpert`) is flown beside them as the
reference, and each method's *optimality gap* is the expert's discounted return minus the
method's, both scored with the expert's reward weights (``w_E . phi`` of eq. (12)).

Per-step curves have one column per step ``t = 1 .. hop_limit`` (the state after the t-th
action): throughput and interference are NaN once the episode is over (nothing is
transmitted); the distance keeps its final value (the UAV stays where it stopped).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .checks import is_integer
from .baselines import RandomPolicy, ShortestPathPolicy
from .config import CHANNELS, SimConfig
from .env import UAVEnv
from .expert import OptimalExpert, demonstrate, paper_cost
from .policies import Policy
from .trajectories import Trajectory, rollout
from .world import HexGrid

__all__ = [
    "SCENARIOS", "METHODS", "MAXENT_METHODS", "PAPER_METHODS", "IRL_LEARNERS", "METHOD_LABELS", "make_learner", "STEP_METRICS", "Scenario", "make_scenarios",
    "Scoring", "discounted_return", "paper_cost_or_none", "Episode", "episode_from_trajectory",
    "evaluate_policy", "StepStats", "step_statistics", "ExperimentConfig", "IRLRecord",
    "BCRecord", "RunResult", "training_metrics", "ChannelSetup", "setup_channel",
    "channel_feature_gap", "TrainedMethods", "train_methods", "run_once", "ExperimentResult",
    "run_experiment",
]

SCENARIOS = ("nominal", "wind")
"""The two scenarios of section 4: start in the source cell, or pushed by wind into cell 5."""

METHODS = ("expert", "irl_qlearning", "irl_dqn", "irl_planner", "maxent_dqn", "maxent_planner",
           "bc", "shortest_path", "random")
"""Every way to fly that the evaluation compares, the exact optimum first."""

MAXENT_METHODS = ("maxent_dqn", "maxent_planner")
"""Beyond the paper: the reward that maximum causal entropy IRL (:class:`~uavirl_edu.maxent.
MaxEntIRL`) recovers from the same demonstrations, learned by the DQN of section 3.4 (which
reads the five features) or planned exactly over the true state."""

PAPER_METHODS = ("irl_qlearning_paper", "irl_dqn_paper")
"""The IRL learners with the paper's own settings (Algorithm 2 and Algorithm 3 with Table 2's
values, the raw features), run beside the package's defaults when asked for."""

IRL_LEARNERS = ("irl_qlearning", "irl_dqn", "irl_planner", *PAPER_METHODS)
"""Every apprenticeship learner the experiment can train. ``"irl_planner"`` is Algorithm 1 with
the exact planner (:class:`~uavirl_edu.expert.OptimalExpert`) as its RL step: the recovered
reward planned over the true state (cell, hops), not over the five features alone, which
separates a wrong reward from a learner that cannot see where it is."""

METHOD_LABELS = {
    "expert": "expert (exact optimum)",
    "irl_qlearning": "IRL + Q-learning",
    "irl_dqn": "IRL + DQN",
    "irl_planner": "IRL + exact planner",
    "maxent_dqn": "MaxEnt IRL + DQN",
    "maxent_planner": "MaxEnt IRL + exact planner",
    "bc": "behavioural cloning",
    "shortest_path": "shortest path",
    "random": "random",
    "irl_qlearning_paper": "IRL + Q-learning (paper's Algorithm 2)",
    "irl_dqn_paper": "IRL + DQN (paper's Algorithm 3)",
}

STEP_METRICS = ("throughput_bps", "interference_mw", "distance_to_destination")
"""The per-step quantities of Figs. 9-13, as named in the environment's ``info``."""

_HELD_METRICS = frozenset({"distance_to_destination"})


# -- scenarios ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class Scenario:
    """Where an evaluation episode starts."""

    name: str
    start_cell: int
    description: str


def make_scenarios(config: SimConfig, wind_cell: int = 5) -> dict[str, Scenario]:
    """The nominal and wind scenarios of ``config`` (section 4.5 and 4.6).

    ``wind_cell`` must be a neighbour of the source cell other than the destination (the gust
    moves the UAV by one cell).
    """
    grid = HexGrid(config.n_rows, config.n_cols, config.cell_radius_m)
    neighbours = sorted(int(c) for c in grid.neighbour_table[config.source_cell] if c >= 0
                        and c != config.destination_cell)
    if wind_cell not in neighbours:
        raise ValueError(f"wind_cell = {wind_cell!r} is invalid: expected a neighbour of the "
                         f"source cell {config.source_cell} other than the destination, one "
                         f"of {neighbours}")
    return {
        "nominal": Scenario("nominal", config.source_cell,
                            f"start in the source cell {config.source_cell}"),
        "wind": Scenario("wind", int(wind_cell),
                         f"a gust pushes the UAV from cell {config.source_cell} into cell "
                         f"{wind_cell} before its first step"),
    }


# -- one episode --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Scoring:
    """How an episode is scored against the expert.

    ``weights`` and ``gamma``: the expert's reward weights and discount, for its discounted
    return ``sum_t gamma^t w . phi(s_{t+1})`` (eq. (14)); ``alpha``, ``beta``, ``delta``: the
    weights of problem (10) (see :func:`~uavirl_edu.expert.paper_cost`).
    """

    weights: NDArray[np.float64]
    gamma: float
    alpha: float
    beta: float
    delta: float

    @classmethod
    def of(cls, expert: OptimalExpert, paper_expert: OptimalExpert) -> "Scoring":
        """The scoring of a fitted reward expert and a fitted problem-(10) expert."""
        return cls(np.asarray(expert.weights_, dtype=float), float(expert.gamma),
                   float(paper_expert.alpha), float(paper_expert.beta),
                   float(paper_expert.delta))


def discounted_return(env: UAVEnv, trajectory: Trajectory, weights: ArrayLike,
                      gamma: float) -> float:
    """``sum_t gamma^t w . phi(s_{t+1})`` (eq. (14)) of a trajectory, from the exact float64
    feature table (the observations are float32)."""
    cells, hops, powers = _states(trajectory)
    phi = env.features.values[cells[1:], hops[1:], powers[1:]]
    rewards = phi @ np.asarray(weights, dtype=float)
    return float(np.sum(gamma ** np.arange(rewards.size) * rewards))


def _states(trajectory: Trajectory) -> tuple[NDArray[np.int64], ...]:
    infos = trajectory.infos
    if not infos:
        raise ValueError("expected a trajectory with infos (from rollout), got none")
    return tuple(np.array([int(info[key]) for info in infos])
                 for key in ("cell", "hops", "power_index"))


def paper_cost_or_none(env: UAVEnv, cells: Sequence[int], powers: Sequence[int],
                       scoring: Scoring) -> float | None:
    """Cost of problem (10) of a flown path, or None when the path is not feasible for (10):
    it must end at the destination, visit no cell twice and meet the throughput threshold
    (10d) in every cell it transmits from. ``powers[t]`` is the power used in ``cells[t]``
    (``powers[0]``, the start, is not a transmission)."""
    meets = env.world.tables.meets_threshold
    feasible = (cells[-1] == env.config.destination_cell and len(set(cells)) == len(cells)
                and all(meets[c, p] for c, p in zip(cells[1:], powers[1:])))
    if not feasible:
        return None
    return paper_cost(env, cells, powers[1:], alpha=scoring.alpha, beta=scoring.beta,
                      delta=scoring.delta)


@dataclass(frozen=True)
class Episode:
    """What one method did in one scenario of one run.

    ``cells`` and ``powers`` list the T+1 states (the power of the start state is the reset
    value 0); ``steps[metric]`` has ``hop_limit`` entries, one per step (see the module
    docstring); ``arrival_step`` is the step at which the destination was reached (None:
    never); ``expert_return`` is the discounted return under the expert's weights and
    ``paper_cost`` the cost of problem (10) (None when infeasible).
    """

    cells: tuple[int, ...]
    powers: tuple[int, ...]
    steps: dict[str, NDArray[np.float64]] = field(compare=False)
    arrival_step: int | None
    expert_return: float
    paper_cost: float | None

    @property
    def reached(self) -> bool:
        return self.arrival_step is not None


def episode_from_trajectory(env: UAVEnv, trajectory: Trajectory, scoring: Scoring) -> Episode:
    """Per-step metrics, arrival step and both scores of one rollout."""
    hop_limit = env.config.hop_limit
    if len(trajectory) > hop_limit:
        raise ValueError(f"expected a trajectory of at most hop_limit = {hop_limit} steps, got "
                         f"{len(trajectory)}")
    steps = {}
    for metric in STEP_METRICS:
        values = trajectory.metric(metric)[1:]
        padded = np.full(hop_limit, np.nan)
        padded[:values.size] = values
        if metric in _HELD_METRICS and values.size:
            padded[values.size:] = values[-1]
        steps[metric] = padded
    cells, _, powers = (tuple(a.tolist()) for a in _states(trajectory))
    arrival = len(trajectory) if trajectory.terminal else None
    return Episode(cells, powers, steps, arrival,
                   discounted_return(env, trajectory, scoring.weights, scoring.gamma),
                   paper_cost_or_none(env, cells, powers, scoring))


def evaluate_policy(env: UAVEnv, policy: Policy, scenario: Scenario, scoring: Scoring,
                    seed: int | None = None) -> Episode:
    """Fly ``policy`` once in ``scenario`` and measure it (see :class:`Episode`)."""
    trajectory = rollout(env, policy, start_cell=scenario.start_cell, seed=seed)
    return episode_from_trajectory(env, trajectory, scoring)


# -- statistics over runs -----------------------------------------------------------------------
@dataclass(frozen=True)
class StepStats:
    """Mean and population standard deviation (ddof = 0) over runs, per column, ignoring NaN;
    ``count`` is the number of runs that contributed (NaN mean and std where it is 0)."""

    mean: NDArray[np.float64]
    std: NDArray[np.float64]
    count: NDArray[np.int64]

    def to_dict(self) -> dict[str, list]:
        return {"mean": self.mean.tolist(), "std": self.std.tolist(),
                "count": self.count.tolist()}


def step_statistics(values: ArrayLike) -> StepStats:
    """:class:`StepStats` of a ``(n_runs, n_columns)`` array (a 1-D array is one column)."""
    data = np.asarray(values, dtype=float)
    if data.ndim == 1:
        data = data[:, None]
    if data.ndim != 2 or data.shape[0] == 0:
        raise ValueError(f"values of shape {data.shape} are invalid: expected a non-empty "
                         "(n_runs, n_columns) array")
    present = ~np.isnan(data)
    count = present.sum(axis=0)
    total = np.where(present, data, 0.0).sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(count > 0, total / np.maximum(count, 1), np.nan)
        spread = np.where(present, (data - mean) ** 2, 0.0).sum(axis=0)
        std = np.where(count > 0, np.sqrt(spread / np.maximum(count, 1)), np.nan)
    return StepStats(mean, std, count.astype(np.int64))


# -- the experiment -----------------------------------------------------------------------------
@dataclass(frozen=True)
class ExperimentConfig:
    """Budgets and seeds of the section-4 experiment (run ``k`` uses seed ``first_seed + k``).

    ``qlfa_episodes`` and ``dqn_episodes`` are the training episodes of every policy learner
    inside the IRL loop (the paper's Table 2: 1e4 epochs); behavioural cloning learns from
    ``n_bc_demos`` expert demonstrations flown with wind probability ``bc_wind``.

    ``train_per_channel``: True trains the learners of every run once per channel; False
    trains them once per run in the first channel and flies the same policies in every
    channel. On the default map both give the same policies up to float noise: the channel
    changes the normalised features by about 1e-8, below float32 resolution, so the
    observations are bit-identical (see :func:`channel_feature_gap`).
    """

    n_runs: int = 25
    first_seed: int = 0
    channels: tuple[str, ...] = CHANNELS
    wind_cell: int = 5
    gamma: float = 0.99
    irl_epsilon: float = 0.1
    irl_max_iter: int = 10
    qlfa_episodes: int = 10_000
    dqn_episodes: int = 10_000
    maxent_iterations: int = 600
    n_bc_demos: int = 200
    bc_wind: float = 0.2
    train_per_channel: bool = True
    paper_methods: tuple[str, ...] = ()
    n_jobs: int = 1
    base_config: SimConfig = field(default_factory=SimConfig)

    def __post_init__(self) -> None:
        paper = tuple(self.paper_methods)
        if any(m not in PAPER_METHODS for m in paper) or len(set(paper)) != len(paper):
            raise ValueError(f"ExperimentConfig.paper_methods = {self.paper_methods!r} is "
                             f"invalid: expected distinct names from {list(PAPER_METHODS)}")
        object.__setattr__(self, "paper_methods", paper)
        if not is_integer(self.n_jobs) \
                or self.n_jobs < 1:
            raise ValueError(f"ExperimentConfig.n_jobs = {self.n_jobs!r} is invalid: expected "
                             "a positive integer (processes training the learners)")
        for name in ("n_runs", "irl_max_iter", "qlfa_episodes", "dqn_episodes",
                     "maxent_iterations", "n_bc_demos"):
            value = getattr(self, name)
            if not is_integer(value) or value < 1:
                raise ValueError(f"ExperimentConfig.{name} = {value!r} is invalid: expected a "
                                 "positive integer")
        if not is_integer(self.first_seed) or self.first_seed < 0:
            raise ValueError(f"ExperimentConfig.first_seed = {self.first_seed!r} is invalid: "
                             "expected an integer >= 0")
        channels = tuple(self.channels)
        if not channels or any(c not in CHANNELS for c in channels) or len(set(channels)) != len(
                channels):
            raise ValueError(f"ExperimentConfig.channels = {self.channels!r} is invalid: "
                             f"expected distinct names from {list(CHANNELS)}")
        object.__setattr__(self, "channels", channels)
        if not 0.0 < self.gamma <= 1.0:
            raise ValueError(f"ExperimentConfig.gamma = {self.gamma!r} is invalid: expected a "
                             "number in (0, 1]")
        if not self.irl_epsilon > 0.0:
            raise ValueError(f"ExperimentConfig.irl_epsilon = {self.irl_epsilon!r} is invalid: "
                             "expected a number > 0")
        if not isinstance(self.train_per_channel, bool):
            raise ValueError(f"ExperimentConfig.train_per_channel = {self.train_per_channel!r} "
                             "is invalid: expected True or False")
        if not 0.0 <= self.bc_wind <= 1.0:
            raise ValueError(f"ExperimentConfig.bc_wind = {self.bc_wind!r} is invalid: expected "
                             "a probability in [0, 1]")
        make_scenarios(self.base_config, self.wind_cell)  # validates wind_cell

    @property
    def seeds(self) -> list[int]:
        return list(range(self.first_seed, self.first_seed + self.n_runs))

    @property
    def learners(self) -> tuple[str, ...]:
        """The apprenticeship learners this experiment trains."""
        return ("irl_qlearning", "irl_dqn", "irl_planner", *self.paper_methods)

    @property
    def methods(self) -> tuple[str, ...]:
        """Every method this experiment flies: :data:`METHODS`, then the paper settings."""
        return (*METHODS, *self.paper_methods)

    def replace(self, **changes: Any) -> "ExperimentConfig":
        return replace(self, **changes)


@dataclass(frozen=True)
class IRLRecord:
    """One run of apprenticeship learning (Algorithm 1) with one policy learner.

    ``hyper_distances[i]`` is D of iteration i + 1 (Fig. 6), ``episode_returns[i]`` its
    learner's accumulated reward per training episode (Figs. 7 and 8). ``regrets[i]`` is the
    normalised regret of that iteration's learner on its own reward w_i from the source, and
    ``mean_regrets[i]`` averaged over every start cell (:mod:`uavirl_edu.regret`; above 1
    is worse than flying at random). ``training``
    holds per-episode metrics of the training of the returned policy (Fig. 9): the mean
    throughput and interference over the episode's steps and the hop distance where it ended.
    """

    hyper_distances: NDArray[np.float64]
    regrets: NDArray[np.float64]
    mean_regrets: NDArray[np.float64]
    distances: NDArray[np.float64]
    converged: bool
    best_iteration: int
    weights: NDArray[np.float64]
    episode_returns: tuple[NDArray[np.float64], ...] = field(repr=False)
    training: dict[str, NDArray[np.float64]] = field(repr=False)

    @property
    def n_iterations(self) -> int:
        return int(self.hyper_distances.size)

    @property
    def final_hyper_distance(self) -> float:
        """D of the last iteration run (below epsilon_IRL when the loop stopped on it)."""
        return float(self.hyper_distances[-1])


@dataclass(frozen=True)
class BCRecord:
    """The fitted decision tree of behavioural cloning (section 3.5)."""

    accuracy: float
    depth: int
    n_leaves: int


@dataclass(frozen=True)
class RunResult:
    """Everything one run (one seed, one channel) trained and measured.

    ``episodes[scenario][method]``; ``policies[method]`` are the trained objects (kept for
    notebooks, not compared or serialised).
    """

    seed: int
    irl: dict[str, IRLRecord]
    bc: BCRecord
    episodes: dict[str, dict[str, Episode]]
    policies: dict[str, Policy] = field(default_factory=dict, compare=False, repr=False)


def training_metrics(env: UAVEnv, learner: Any) -> dict[str, NDArray[np.float64]]:
    """Per training episode of ``learner`` (Fig. 9): the mean throughput (bit/s) and mean
    interference (mW) over the episode's steps, and the hop distance to the destination of
    the cell where the episode ended.

    Reads the learner's ``episode_cells_`` and ``episode_powers_`` ((n_episodes,
    hop_limit + 1) arrays of the states visited, -1 after the episode's end).
    """
    cells = np.asarray(learner.episode_cells_)
    powers = np.asarray(learner.episode_powers_)
    flown = cells[:, 1:] >= 0
    tables = env.world.tables
    c, p = np.maximum(cells[:, 1:], 0), np.maximum(powers[:, 1:], 0)
    n_steps = np.maximum(flown.sum(axis=1), 1)
    last_cell = cells[np.arange(cells.shape[0]), flown.sum(axis=1)]
    return {
        "throughput_bps": np.where(flown, tables.throughput_bps[c, p], 0.0).sum(axis=1) / n_steps,
        "interference_mw": np.where(flown, tables.interference_mw[c, p], 0.0).sum(axis=1)
        / n_steps,
        "distance_to_destination":
            env.world.hop_distance_to_destination[last_cell].astype(float),
    }


def _irl_record(env: UAVEnv, irl: Any) -> IRLRecord:
    history = irl.history_
    best = history[irl.best_iteration_]
    return IRLRecord(
        hyper_distances=np.array([r.hyper_distance for r in history]),
        regrets=np.array([r.regret.normalised_source for r in history]),
        mean_regrets=np.array([r.regret.normalised_mean for r in history]),
        distances=np.array([r.distance for r in history]),
        converged=bool(irl.converged_),
        best_iteration=int(irl.best_iteration_),
        weights=np.asarray(irl.weights_, dtype=float),
        episode_returns=tuple(np.asarray(r.episode_returns, dtype=float) for r in history),
        training=training_metrics(env, best.policy),
    )


@dataclass(frozen=True)
class ChannelSetup:
    """What every run of one channel shares: the environment, the two exact experts (reward
    and problem (10)), the demonstrations for IRL and the scoring."""

    channel: str
    env: UAVEnv
    expert: OptimalExpert
    paper_expert: OptimalExpert
    demonstrations: tuple[Trajectory, ...]
    scoring: Scoring


def setup_channel(config: ExperimentConfig, channel: str) -> ChannelSetup:
    """Build the environment of ``channel`` and fit both experts on it (once per channel)."""
    env = UAVEnv(config.base_config.replace(channel=channel))
    expert = OptimalExpert(gamma=config.gamma).fit(env)
    paper_expert = OptimalExpert(objective="paper").fit(env)
    # without wind the expert's demonstrations are its single optimal trajectory
    demos = tuple(demonstrate(env, expert, 1, np.random.default_rng(0)))
    return ChannelSetup(channel, env, expert, paper_expert, demos,
                        Scoring.of(expert, paper_expert))


def channel_feature_gap(setups: dict[str, ChannelSetup]) -> float:
    """The largest difference between the feature tables of the channels (0 for one)."""
    tables = [setup.env.features.values for setup in setups.values()]
    return float(max(np.abs(t - tables[0]).max() for t in tables))


@dataclass(frozen=True)
class TrainedMethods:
    """The learning methods of one run: the fitted apprenticeship learners, the behavioural
    cloning tree, and the seconds each took to train (a batch's time split evenly over its
    runs)."""

    irl: dict[str, Any]
    bc: Any
    seconds: dict[str, float]
    maxent: dict[str, Any] = field(default_factory=dict)
    maxent_weights: NDArray[np.float64] | None = None


def make_learner(name: str, config: ExperimentConfig) -> Any:
    """The policy learner of ``name`` (one of :data:`IRL_LEARNERS`) at ``config``'s budget."""
    from .learners import ALGORITHM_2, DQN, QLearningLFA  # the learners pull in torch

    if name == "irl_qlearning":
        return QLearningLFA(n_episodes=config.qlfa_episodes, gamma=config.gamma)
    if name == "irl_qlearning_paper":
        return QLearningLFA(n_episodes=config.qlfa_episodes, gamma=config.gamma, **ALGORITHM_2)
    if name == "irl_dqn":
        return DQN(n_episodes=config.dqn_episodes, gamma=config.gamma)
    if name == "irl_dqn_paper":
        return DQN.paper(n_episodes=config.dqn_episodes, gamma=config.gamma)
    if name == "irl_planner":
        return OptimalExpert(gamma=config.gamma)
    raise ValueError(f"learner = {name!r} is invalid: expected one of {list(IRL_LEARNERS)}")


def _training_cost(name: str) -> int:
    """Rank of a learner's training time: the DQN settings (and MaxEnt's DQN) first."""
    return 1 if "dqn" in name or name == "maxent" else 0


def train_irl(setup: ChannelSetup, config: ExperimentConfig, name: str,
              seeds: Sequence[int], progress: bool = False) -> tuple[list[Any], float]:
    """Algorithm 1 with learner ``name`` for every seed at once (one batch); returns the
    fitted apprenticeship learners and the seconds taken."""
    from .irl import ApprenticeshipLearning

    start = time.perf_counter()
    irl = ApprenticeshipLearning(make_learner(name, config), epsilon=config.irl_epsilon,
                                 max_iter=config.irl_max_iter, gamma=config.gamma,
                                 progress=progress)
    fitted = irl.fit_runs(setup.demonstrations, setup.env, list(seeds))
    return fitted, time.perf_counter() - start


def train_methods(setup: ChannelSetup, config: ExperimentConfig, seeds: Sequence[int],
                  progress: bool = False) -> list[TrainedMethods]:
    """Train every learning method of the runs ``seeds`` in ``setup``'s channel.

    The IRL learners (``config.learners``): Algorithm 1 on the expert's demonstrations with
    each learner's budget; maximum causal entropy IRL and its reward's two executors
    (:func:`train_maxent`); each learner's runs in ``config.n_jobs`` batches spread over as
    many processes (joblib; each process runs torch on one thread); behavioural
    cloning: a decision tree per run on ``config.n_bc_demos`` expert demonstrations flown
    with wind probability ``config.bc_wind``.
    """
    from joblib import Parallel, delayed

    from .bc import BehavioralCloning

    seeds = list(seeds)
    # every learner's runs in n_jobs batches, the slowest learners first; a run's result does
    # not depend on the batch it is trained in
    chunks = [list(c) for c in np.array_split(seeds, min(config.n_jobs, len(seeds))) if len(c)]
    tasks = [(name, chunk) for name in sorted((*config.learners, "maxent"), key=_training_cost,
                                              reverse=True)
             for chunk in chunks]
    done = Parallel(n_jobs=config.n_jobs)(
        delayed(train_maxent)(setup, config, chunk) if name == "maxent" else
        delayed(train_irl)(setup, config, name, chunk, progress) for name, chunk in tasks)
    fitted: dict[str, dict[int, Any]] = {name: {} for name in (*config.learners, "maxent")}
    seconds_of: dict[str, float] = dict.fromkeys((*config.learners, "maxent"), 0.0)
    for (name, chunk), (models, elapsed) in zip(tasks, done):
        fitted[name].update(zip(chunk, models))
        seconds_of[name] += elapsed
    per_run = {name: value / len(seeds) for name, value in seconds_of.items()}
    trained = []
    for seed in seeds:
        start = time.perf_counter()
        demos = demonstrate(setup.env, setup.expert, config.n_bc_demos,
                            np.random.default_rng(seed), wind=config.bc_wind)
        bc = BehavioralCloning(random_state=seed).fit(demos)
        seconds = {**per_run, "bc": time.perf_counter() - start}
        weights, maxent = fitted["maxent"][seed]
        trained.append(TrainedMethods({name: fitted[name][seed] for name in config.learners},
                                      bc, seconds, maxent, weights))
    return trained


def train_maxent(setup: ChannelSetup, config: ExperimentConfig, seeds: Sequence[int]
                 ) -> tuple[list[tuple[NDArray[np.float64], dict[str, Any]]], float]:
    """Maximum causal entropy IRL on the expert's demonstrations for every seed, then its
    reward learned by the DQN (the runs as one batch) and planned exactly
    (:data:`MAXENT_METHODS`); returns, per seed, the unit weights and the two policies, and
    the seconds taken."""
    from .learners import DQN  # loads torch
    from .maxent import MaxEntIRL

    start = time.perf_counter()
    weights = np.array([MaxEntIRL(gamma=config.gamma, max_iter=config.maxent_iterations,
                                  random_state=seed).fit(setup.demonstrations,
                                                         setup.env).unit_weights_
                        for seed in seeds])
    learners = DQN(n_episodes=config.dqn_episodes, gamma=config.gamma).fit_runs(
        setup.env, weights, list(seeds))
    planners = [OptimalExpert(gamma=config.gamma).fit(setup.env, w) for w in weights]
    out = [(w, {"maxent_dqn": dqn, "maxent_planner": plan})
           for w, dqn, plan in zip(weights, learners, planners)]
    return out, time.perf_counter() - start


def run_once(setup: ChannelSetup, trained: TrainedMethods, config: ExperimentConfig,
             seed: int) -> RunResult:
    """Fly every method of one run in both scenarios of ``setup``'s channel.

    The exact expert is the channel's; the shortest path and the random policy draw their
    powers from ``seed``; the training-phase metrics of the IRL learners are measured with
    the channel's radio tables.
    """
    env = setup.env
    policies: dict[str, Policy] = {"expert": setup.expert}
    policies.update({name: irl.policy_ for name, irl in trained.irl.items()})
    policies.update(trained.maxent)
    policies["bc"] = trained.bc
    policies["shortest_path"] = ShortestPathPolicy(env, random_state=seed)
    policies["random"] = RandomPolicy(env, random_state=seed)
    scenarios = make_scenarios(env.config, config.wind_cell)
    episodes = {name: {method: evaluate_policy(env, policies[method], scenario,
                                               setup.scoring, seed=seed)
                       for method in config.methods}
                for name, scenario in scenarios.items()}
    records = {name: _irl_record(env, irl) for name, irl in trained.irl.items()}
    bc = BCRecord(float(trained.bc.accuracy_), int(trained.bc.depth_),
                  int(trained.bc.n_leaves_))
    return RunResult(seed, records, bc, episodes, policies)


@dataclass
class ExperimentResult:
    """All runs of :func:`run_experiment`, with the statistics of section 4.

    ``runs[channel]`` lists the :class:`RunResult` of every seed; ``setups[channel]`` the
    shared :class:`ChannelSetup`; ``seconds`` the wall-clock time per phase (not results).
    """

    config: ExperimentConfig
    setups: dict[str, ChannelSetup]
    runs: dict[str, list[RunResult]]
    seconds: dict[str, float] = field(default_factory=dict)

    def episodes(self, channel: str, scenario: str, method: str) -> list[Episode]:
        """The episode of ``method`` in ``scenario`` of every run of ``channel``."""
        self._check(channel, scenario, method)
        return [run.episodes[scenario][method] for run in self.runs[channel]]

    def step_stats(self, channel: str, scenario: str, method: str, metric: str) -> StepStats:
        """Mean and std over runs of one per-step metric (Figs. 10, 11 and 13)."""
        if metric not in STEP_METRICS:
            raise ValueError(f"metric = {metric!r} is invalid: expected one of "
                             f"{list(STEP_METRICS)}")
        return step_statistics([e.steps[metric] for e in self.episodes(channel, scenario,
                                                                       method)])

    def arrival_steps(self, channel: str, scenario: str, method: str) -> list[int | None]:
        return [e.arrival_step for e in self.episodes(channel, scenario, method)]

    def optimality_gaps(self, channel: str, scenario: str, method: str) -> NDArray[np.float64]:
        """Per run: the expert's discounted return minus the method's (both scored with the
        expert's weights); 0 for the expert, >= 0 for every method."""
        optimum = self.episodes(channel, scenario, "expert")
        return np.array([o.expert_return - e.expert_return
                         for o, e in zip(optimum, self.episodes(channel, scenario, method))])

    def paper_cost_gaps(self, channel: str, scenario: str, method: str) -> NDArray[np.float64]:
        """Per run: the method's cost of problem (10) minus the exact optimum of (10) from the
        same start; NaN when the method's path is infeasible for (10)."""
        start = make_scenarios(self.config.base_config, self.config.wind_cell)[scenario]
        optimum = self.setups[channel].paper_expert.plan(start.start_cell).value
        return np.array([np.nan if e.paper_cost is None else e.paper_cost - optimum
                         for e in self.episodes(channel, scenario, method)])

    def irl_records(self, channel: str, learner: str) -> list[IRLRecord]:
        if learner not in self.config.learners:
            raise ValueError(f"learner = {learner!r} is invalid: expected one of "
                             f"{list(self.config.learners)}")
        self._check(channel, SCENARIOS[0], learner)
        return [run.irl[learner] for run in self.runs[channel]]

    def bc_records(self, channel: str) -> list[BCRecord]:
        self._check(channel, SCENARIOS[0], "bc")
        return [run.bc for run in self.runs[channel]]

    def _check(self, channel: str, scenario: str, method: str) -> None:
        if channel not in self.runs:
            raise ValueError(f"channel = {channel!r} is invalid: expected one of "
                             f"{list(self.runs)}")
        if scenario not in SCENARIOS:
            raise ValueError(f"scenario = {scenario!r} is invalid: expected one of "
                             f"{list(SCENARIOS)}")
        if method not in self.config.methods:
            raise ValueError(f"method = {method!r} is invalid: expected one of "
                             f"{list(self.config.methods)}")


def run_experiment(config: ExperimentConfig | None = None, *, progress: bool = True
                   ) -> ExperimentResult:
    """Section 4 end to end: train every method on every run's seed (each IRL learner's runs
    as one batch) and fly it in both scenarios of every channel. tqdm shows the channels
    trained and the runs flown.

    With ``config.train_per_channel`` every channel trains its own learners; otherwise they
    are trained once in the first channel and flown in every channel (see
    :class:`ExperimentConfig`).
    """
    from tqdm.auto import tqdm

    config = config if config is not None else ExperimentConfig()
    setups = {channel: setup_channel(config, channel) for channel in config.channels}
    runs: dict[str, list[RunResult]] = {channel: [] for channel in config.channels}
    seconds: dict[str, float] = {}
    trained: list[TrainedMethods] = []
    for channel, setup in setups.items():
        if not trained or config.train_per_channel:
            trained = train_methods(setup, config, config.seeds, progress=progress)
            for run in trained:
                for name, value in run.seconds.items():
                    seconds[f"{name}_s"] = seconds.get(f"{name}_s", 0.0) + value
        for seed, methods in tqdm(list(zip(config.seeds, trained)), unit="run",
                                  desc=f"flying, {channel} channel", disable=not progress):
            runs[channel].append(run_once(setup, methods, config, seed))
    return ExperimentResult(config, setups, runs, seconds)
