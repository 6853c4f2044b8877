"""Training every method of one run in one channel: the channel setups, the learners at the
experiment's budget, apprenticeship learning, maximum causal entropy IRL and behavioural
cloning."""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import methods as registry
from ..sim.env import UAVEnv
from ..expert import OptimalExpert, demonstrate
from ..sim.policies import fit_each
from ..sim.trajectories import Trajectory
from .._internal.workers import interruptible, run_in_workers
from .records import ExperimentConfig, IRLRecord
from .scoring import Scenario, Scoring, evaluate_policy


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


def _irl_record(env: UAVEnv, irl: Any, scenarios: dict[str, Scenario],
                scoring: Scoring) -> IRLRecord:
    """What the experiment keeps of one fitted Algorithm 1: its curves, its three candidate
    returns, and every iteration's policy flown in every scenario."""
    history = irl.history_
    returned = history[irl.returned_iteration_]
    flown = {name: [evaluate_policy(env, r.policy, scenario, scoring) for r in history]
             for name, scenario in scenarios.items()}
    return IRLRecord(
        hyper_distances=np.array([r.hyper_distance for r in history]),
        regrets=np.array([r.regret.normalised_source for r in history]),
        mean_regrets=np.array([r.regret.normalised_mean for r in history]),
        distances=np.array([r.distance for r in history]),
        converged=bool(irl.converged_),
        returned_iteration=int(irl.returned_iteration_),
        weights=np.asarray(irl.weights_, dtype=float),
        episode_returns=tuple(np.asarray(r.episode_returns, dtype=float) for r in history),
        training=training_metrics(env, returned.policy),
        stopping_iteration=int(irl.stopping_iteration_),
        closest_iteration=int(irl.closest_iteration_),
        mixture=np.asarray(irl.mixture_coefficients_, dtype=float),
        iteration_returns={name: np.array([e.expert_return for e in episodes])
                           for name, episodes in flown.items()},
        iteration_arrivals={name: np.array([e.reached for e in episodes])
                            for name, episodes in flown.items()},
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


def make_learner(method: str | registry.Method, config: ExperimentConfig) -> Any:
    """The unfitted learner of the learner method ``method`` (a registered name or a
    :class:`~uavirl_edu.evaluation.methods.Method`) at ``config``'s budget."""
    method = registry.get(method) if isinstance(method, str) else method
    return method.make_learner(config.budget, gamma=config.gamma)


def _training_cost(name: str, config: ExperimentConfig) -> int:
    """Rank of a task's training time: the DQN that takes a gradient step per move (the
    paper's Algorithm 3), then the other learners on the DQN's budget and MaxEnt IRL (whose
    reward a DQN learns), then the rest."""
    if name == "maxent":
        return 1
    if registry.get(name).budget != "dqn":
        return 0
    return 2 if getattr(make_learner(name, config), "train_frequency", None) == 1 else 1


def train_irl(setup: ChannelSetup, config: ExperimentConfig, method: str | registry.Method,
              seeds: Sequence[int], progress: bool = False, mu_form: str | None = None
              ) -> tuple[list[Any], float]:
    """Algorithm 1 with the learner of ``method`` (a registered name or a
    :class:`~uavirl_edu.evaluation.methods.Method`) for every seed at once (one batch); returns the
    fitted apprenticeship learners and the seconds taken. ``mu_form`` overrides
    ``config.mu_form``."""
    from ..irl.apprenticeship import ApprenticeshipLearning

    start = time.perf_counter()
    irl = ApprenticeshipLearning(make_learner(method, config), epsilon=config.irl_epsilon,
                                 max_iter=config.budget.irl_max_iter, gamma=config.gamma,
                                 mu_form=mu_form or config.mu_form, progress=progress)
    fitted = irl.fit_runs(setup.demonstrations, setup.env, list(seeds))
    return fitted, time.perf_counter() - start


def compare_mu_forms(setup: ChannelSetup, config: ExperimentConfig, seeds: Sequence[int],
                     known: Mapping[str, list[IRLRecord]] | None = None
                     ) -> dict[str, list[IRLRecord]]:
    """Algorithm 1 with the exact planner (perfect RL) under both readings of eq. (15), one
    record per seed and form: how the form alone changes w, the stopping iteration, the
    arrivals and the gaps. ``known[form]``: records already at hand for a form (the
    experiment's own "IRL + exact planner" runs, trained under ``config.mu_form``), taken as
    they are rather than trained again."""
    known = dict(known or {})
    from ..irl.apprenticeship import MU_FORMS
    from .scoring import make_scenarios

    scenarios = make_scenarios(setup.env.config, config.wind_cell)
    return {form: known[form] if form in known else
            [_irl_record(setup.env, irl, scenarios, setup.scoring)
             for irl in train_irl(setup, config, "irl_planner", seeds, mu_form=form)[0]]
            for form in MU_FORMS}


def train_methods(setup: ChannelSetup, config: ExperimentConfig, seeds: Sequence[int],
                  progress: bool = False) -> list[TrainedMethods]:
    """Train every learning method of the runs ``seeds`` in ``setup``'s channel.

    The IRL learners (``config.learners``): Algorithm 1 on the expert's demonstrations with
    each learner's budget; maximum causal entropy IRL and every registered ``"maxent"``
    method on its reward (:func:`train_maxent`); each learner's runs as one batch, the
    learners spread over ``config.n_jobs`` processes, the slowest first (joblib; each process
    runs torch on one thread);
    behavioural cloning: a decision tree per run on ``config.budget.bc_demonstrations`` expert
    demonstrations flown with wind probability ``config.budget.bc_wind``.
    """
    from joblib import delayed

    from ..bc import BehavioralCloning

    seeds = list(seeds)
    # every learner's runs as one batch, the slowest learners first, spread over the
    # processes; a run's result does not depend on the batch it is trained in (the learners'
    # runs are the runs alone, bit for bit)
    tasks = [(name, seeds) for name in sorted((*config.learners, "maxent"), reverse=True,
                                              key=lambda name: _training_cost(name, config))]
    # the methods travel to the worker processes as objects: a worker's registry holds only
    # the package's own methods, not those registered at run time
    done = run_in_workers([
        delayed(interruptible)(train_maxent, setup, config, chunk, _maxent_methods())
        if name == "maxent" else
        delayed(interruptible)(train_irl, setup, config, registry.get(name), chunk, progress)
        for name, chunk in tasks], config.n_jobs, config.scheduler)
    fitted: dict[str, dict[int, Any]] = {name: {} for name in (*config.learners, "maxent")}
    seconds_of: dict[str, float] = dict.fromkeys((*config.learners, "maxent"), 0.0)
    for (name, chunk), (models, elapsed) in zip(tasks, done):
        fitted[name].update(zip(chunk, models))
        seconds_of[name] += elapsed
    per_run = {name: value / len(seeds) for name, value in seconds_of.items()}
    trained = []
    for seed in seeds:
        start = time.perf_counter()
        demos = demonstrate(setup.env, setup.expert, config.budget.bc_demonstrations,
                            np.random.default_rng(seed), wind=config.budget.bc_wind)
        bc = BehavioralCloning(random_state=seed).fit(demos)
        seconds = {**per_run, "bc": time.perf_counter() - start}
        weights, maxent = fitted["maxent"][seed]
        trained.append(TrainedMethods({name: fitted[name][seed] for name in config.learners},
                                      bc, seconds, maxent, weights))
    return trained


def train_maxent(setup: ChannelSetup, config: ExperimentConfig, seeds: Sequence[int],
                 methods: Sequence[registry.Method] | None = None
                 ) -> tuple[list[tuple[NDArray[np.float64], dict[str, Any]]], float]:
    """Maximum causal entropy IRL on the expert's demonstrations for every seed, then its
    reward learned by each of ``methods`` (default: every registered ``"maxent"`` method
    flown by default; a batch learner's runs as one batch); returns, per seed, the unit
    weights and the fitted learners by name, and the seconds taken."""
    from ..irl.maxent import MaxEntIRL

    start = time.perf_counter()
    weights = np.array([MaxEntIRL(gamma=config.gamma, max_iter=config.budget.maxent_iterations,
                                  random_state=seed).fit(setup.demonstrations,
                                                         setup.env).unit_weights_
                        for seed in seeds])
    methods = _maxent_methods() if methods is None else methods
    per_method = {method.name: fit_each(make_learner(method, config), setup.env, weights,
                                        seeds) for method in methods}
    out = [(w, {name: fitted[run] for name, fitted in per_method.items()})
           for run, w in enumerate(weights)]
    return out, time.perf_counter() - start


def _maxent_methods() -> list[registry.Method]:
    """Every registered ``"maxent"`` method the experiment flies by default."""
    return [registry.get(name) for name in registry.names(registry.MAXENT, experiment=True)]
