"""Does the reward transfer? The rewards recovered in the paper's world, flown in worlds the
demonstrations never saw.

Section 4.6 argues that a recovered reward generalises where a cloned mapping does not. Here
the argument meets new environments (:mod:`uavirl_edu.sim.world_families`):

1. in the paper's world (section 4.1), for each seed: the expert's demonstration, the reward
   of Algorithm 1 (max-margin, with the exact planner as perfect RL, the stopping iteration's
   w), the reward of maximum causal entropy IRL, and behavioural cloning's tree (section 3.5,
   fitted on windy demonstrations as in section 4);
2. in each unseen world: the world's own exact expert (its default expert weights: the
   yardstick), the exact planner on each recovered reward, the DQN (Algorithm 3) and
   Q-learning (Algorithm 2) trained there on each recovered reward, both reading the cell
   (the first ``n_learner_worlds`` worlds of each family; each learner's seeds as one batch),
   the tree as it is, and the shortest-path and random baselines.

Every flight starts at the world's source and is scored by its optimality gap, the world
expert's discounted return (eq. (14)) minus the flight's, both on the world's expert weights
(:class:`~uavirl_edu.evaluation.transfer_records.Flight`). Worlds are independent tasks
(:func:`~uavirl_edu._internal.workers.run_in_workers`: this machine's cores, or a Dask
cluster).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._internal.checks import is_integer
from .._internal.constraints import Interval, Options, Predicate, Relation, validate_params
from .._internal.workers import check_scheduler, interruptible, run_in_workers
from ..sim.config import SimConfig
from ..sim.env import UAVEnv
from ..sim.trajectories import Trajectory, rollout
from ..sim.world_families import FAMILIES, unseen_worlds
from . import methods as registry
from .budgets import Budget
from .scoring import discounted_return
from .transfer_records import Flight, WorldRecord

__all__ = ["TransferConfig", "PaperWorldRewards", "train_in_paper_world", "fly_world",
           "run_transfer", "TransferResult"]

_LEARNER_OF = {"dqn_markov": "irl_dqn_markov", "qlearning_markov": "irl_qlearning_markov"}
"""Each trained flyer's learner, by the suffix of its name: the registry's method whose
learner it is (reads the cell)."""


def _families(value: object) -> bool:
    return (isinstance(value, tuple) and len(value) > 0 and len(set(value)) == len(value)
            and all(isinstance(f, str) and f in FAMILIES for f in value))


def _seeds(value: object) -> bool:
    return (isinstance(value, tuple) and len(value) > 0 and len(set(value)) == len(value)
            and all(is_integer(s) and s >= 0 for s in value))


_CONSTRAINTS = {
    "families": Predicate(_families, f"a non-empty tuple of distinct families from "
                                     f"{list(FAMILIES)}"),
    "n_worlds": Interval(int, 1, None, closed="left"),
    "n_learner_worlds": Interval(int, 0, None, closed="left"),
    "seeds": Predicate(_seeds, "a non-empty tuple of distinct integers >= 0"),
    "world_seed": Interval(int, 0, None, closed="left"),
    "budget": Predicate(lambda b: isinstance(b, Budget), "a Budget"),
    "gamma": Interval(float, 0, 1, closed="right", description="a discount in (0, 1]"),
    "irl_epsilon": Interval(float, 0, None, closed="neither", finite=True),
    "mu_form": Options(("paper", "reached")),
    "n_jobs": Interval(int, 1, None, closed="left"),
}
_RELATIONS = (Relation(("n_learner_worlds", "n_worlds"),
                       lambda learners, worlds: learners <= worlds,
                       "n_learner_worlds = {n_learner_worlds!r} is invalid: expected at most "
                       "n_worlds = {n_worlds}"),)


@dataclass(frozen=True)
class TransferConfig:
    """The transfer experiment's settings.

    ``families``: the world families (:data:`~uavirl_edu.sim.world_families.FAMILIES`);
    ``n_worlds``: unseen worlds per family for the planners, behavioural cloning and the
    baselines; ``n_learner_worlds``: of those, how many (the first) the DQN and Q-learning
    train in (``<= n_worlds``); ``seeds``: the paper-world runs (one recovered reward and one
    tree each); ``world_seed``: the seed of the families' worlds; ``budget``: the learners'
    episodes in a new world (``dqn_episodes``, ``qlearning_episodes``), Algorithm 1's most
    iterations (``irl_max_iter``), MaxEnt's gradient steps, behavioural cloning's
    demonstrations and their wind; ``gamma``, ``irl_epsilon``, ``mu_form``: as Table 2 and
    eq. (15); ``n_jobs``: worker processes on this machine; ``scheduler``: None, or a Dask
    scheduler's address (``tcp://HOST:PORT``) whose workers fly the worlds.
    """

    families: tuple[str, ...] = FAMILIES
    n_worlds: int = 100
    n_learner_worlds: int = 25
    seeds: tuple[int, ...] = (0, 1, 2, 3, 4)
    world_seed: int = 0
    budget: Budget = field(default_factory=lambda: Budget(dqn_episodes=5000,
                                                          qlearning_episodes=10_000))
    gamma: float = 0.99
    irl_epsilon: float = 0.1
    mu_form: str = "paper"
    n_jobs: int = 2
    scheduler: str | None = None

    def __post_init__(self) -> None:
        validate_params(self, _CONSTRAINTS, _RELATIONS)
        check_scheduler(self.scheduler)

    @classmethod
    def fast(cls, **changes: Any) -> "TransferConfig":
        """A small run of every step: 6 worlds per family, 2 with learners, 2 seeds, short
        training; ``changes`` override any field."""
        small = cls(n_worlds=6, n_learner_worlds=2, seeds=(0, 1), budget=Budget(
            dqn_episodes=150, qlearning_episodes=150, maxent_iterations=100,
            bc_demonstrations=40))
        return replace(small, **changes)

    def replace(self, **changes: Any) -> "TransferConfig":
        """A copy with ``changes``, validated."""
        return replace(self, **changes)


@dataclass(frozen=True)
class PaperWorldRewards:
    """What the paper's world teaches, per seed (row r is ``seeds[r]``): Algorithm 1's w
    (``irl``) and MaxEnt's unit weights (``maxent``), each a ``(n_seeds, 5)`` array, and
    behavioural cloning's fitted trees (``trees``)."""

    seeds: tuple[int, ...]
    irl: NDArray[np.float64]
    maxent: NDArray[np.float64]
    trees: tuple[Any, ...]

    def weights(self, reward: str) -> NDArray[np.float64]:
        """The recovered weights of ``reward`` (``"irl"`` or ``"maxent"``), one row per seed."""
        if reward not in ("irl", "maxent"):
            raise ValueError(f"reward = {reward!r} is invalid: expected 'irl' or 'maxent'")
        return self.irl if reward == "irl" else self.maxent


def train_in_paper_world(config: TransferConfig) -> PaperWorldRewards:
    """Recover both rewards and fit the trees in the paper's world (section 4.1), one per seed."""
    from ..bc import BehavioralCloning
    from ..expert import OptimalExpert, demonstrate
    from ..irl.apprenticeship import ApprenticeshipLearning
    from ..irl.maxent import MaxEntIRL

    env = UAVEnv(SimConfig())
    expert = OptimalExpert(gamma=config.gamma).fit(env)
    demonstrations = demonstrate(env, expert, 1, np.random.default_rng(0))
    seeds = list(config.seeds)
    irl = ApprenticeshipLearning(OptimalExpert(gamma=config.gamma), epsilon=config.irl_epsilon,
                                 max_iter=config.budget.irl_max_iter, gamma=config.gamma,
                                 mu_form=config.mu_form, progress=False)
    irl_weights = np.array([fitted.weights_ for fitted in
                            irl.fit_runs(demonstrations, env, seeds)], dtype=float)
    maxent = np.array([MaxEntIRL(gamma=config.gamma, max_iter=config.budget.maxent_iterations,
                                 random_state=seed).fit(demonstrations, env).unit_weights_
                       for seed in seeds], dtype=float)
    trees = tuple(BehavioralCloning(random_state=seed).fit(
        demonstrate(env, expert, config.budget.bc_demonstrations, np.random.default_rng(seed),
                    wind=config.budget.bc_wind)) for seed in seeds)
    return PaperWorldRewards(tuple(seeds), irl_weights, maxent, trees)


def _flight(method: str, seed: int | None, trajectory: Trajectory, env: UAVEnv,
            weights: Sequence[float], optimum: float, gamma: float) -> Flight:
    """The record of one flight: its gap to ``optimum`` (the world expert's return)."""
    flown = discounted_return(env, trajectory, weights, gamma)
    steps = trajectory.infos[1:]
    return Flight(
        method=method, seed=seed, gap=float(optimum - flown), arrived=trajectory.terminal,
        throughput_mbps=float(np.mean([i["throughput_bps"] for i in steps]) / 1e6)
        if steps else 0.0,
        interference_mw=float(np.mean([i["interference_mw"] for i in steps])) if steps else 0.0,
        cells=tuple(int(c) for c in trajectory.cells))


def fly_world(family: str, index: int, world: SimConfig, rewards: PaperWorldRewards,
              config: TransferConfig, train_learners: bool) -> WorldRecord:
    """Every method's flight in the unseen ``world`` (world ``index`` of ``family``); the
    learners train there only when ``train_learners``."""
    from ..baselines import ShortestPathPolicy
    from ..expert import OptimalExpert, default_expert_weights
    from ..sim.policies import RandomPolicy, fit_each

    env = UAVEnv(world)
    weights = default_expert_weights(world)
    expert = OptimalExpert(gamma=config.gamma).fit(env, weights)
    expert_flight = rollout(env, expert)
    optimum = discounted_return(env, expert_flight, weights, config.gamma)
    fly: Callable[[str, int | None, Trajectory], Flight] = (
        lambda method, seed, trajectory: _flight(method, seed, trajectory, env, weights,
                                                 optimum, config.gamma))
    flights = [fly("expert", None, expert_flight)]
    for reward in ("irl", "maxent"):
        for seed, w in zip(rewards.seeds, rewards.weights(reward)):
            planner = OptimalExpert(gamma=config.gamma).fit(env, w)
            flights.append(fly(f"{reward}_planner", seed, rollout(env, planner)))
    if train_learners:  # each learner's runs on both rewards as one batch
        both = np.vstack([rewards.irl, rewards.maxent])
        for learner_kind, method in _LEARNER_OF.items():
            learner = registry.get(method).make_learner(config.budget, gamma=config.gamma)
            fitted = fit_each(learner, env, both, [*rewards.seeds, *rewards.seeds])
            flights.extend(
                fly(f"{reward}_{learner_kind}", seed, rollout(env, model))
                for (reward, seed), model in zip(
                    [(reward, seed) for reward in ("irl", "maxent") for seed in rewards.seeds],
                    fitted))
    for seed, tree in zip(rewards.seeds, rewards.trees):
        flights.append(fly("bc", seed, rollout(env, tree)))
    for seed in rewards.seeds:
        draws = (config.world_seed, index, seed)
        flights.append(fly("shortest_path", seed,
                           rollout(env, ShortestPathPolicy(env, random_state=draws))))
        flights.append(fly("random", seed, rollout(env, RandomPolicy(env, random_state=draws))))
    destination_ues = int(env.world.tables.neighbour_ue_counts[world.destination_cell])
    return WorldRecord(family, index, world, destination_ues, tuple(flights))


@dataclass(frozen=True)
class TransferResult:
    """The transfer experiment: its settings, the paper world's rewards and every world's
    flights (family by family, world by world)."""

    config: TransferConfig
    rewards: PaperWorldRewards
    worlds: tuple[WorldRecord, ...]

    def family(self, family: str) -> tuple[WorldRecord, ...]:
        """The worlds of ``family``, in order."""
        return tuple(w for w in self.worlds if w.family == family)


def run_transfer(config: TransferConfig | None = None, *, progress: bool = False,
                 rewards: PaperWorldRewards | None = None) -> TransferResult:
    """Run the transfer experiment of ``config`` (default: :class:`TransferConfig`'s).

    ``progress`` shows a bar that counts the worlds flown; ``rewards`` reuses the paper
    world's rewards and trees of an earlier run with the same seeds (else
    :func:`train_in_paper_world`)."""
    from joblib import delayed

    config = TransferConfig() if config is None else config
    if not isinstance(config, TransferConfig):
        raise ValueError(f"config = {config!r} is invalid: expected a TransferConfig")
    if rewards is None:
        rewards = train_in_paper_world(config)
    elif rewards.seeds != config.seeds:
        raise ValueError(f"rewards.seeds = {rewards.seeds!r} is invalid: expected the "
                         f"config's seeds {config.seeds!r}")
    tasks = [(family, index, world, index < config.n_learner_worlds)
             for family in config.families
             for index, world in enumerate(unseen_worlds(family, config.n_worlds,
                                                         config.world_seed))]
    # the worlds with learners first: they take longest
    order = sorted(range(len(tasks)), key=lambda t: not tasks[t][3])
    calls = [delayed(interruptible)(fly_world, *tasks[t][:3], rewards, config, tasks[t][3])
             for t in order]
    done = run_in_workers(calls, config.n_jobs, config.scheduler,
                          progress="worlds" if progress else None)
    records: list[WorldRecord | None] = [None] * len(tasks)
    for t, record in zip(order, done):
        records[t] = record
    return TransferResult(config, rewards, tuple(r for r in records if r is not None))
