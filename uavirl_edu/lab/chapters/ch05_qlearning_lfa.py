"""Chapter 5's exercises and stored results: Q-learning with linear function approximation
(section 3.3, Algorithm 2).

Exercises: one step of Algorithm 2 by hand (the TD target of eq. (26) and the SGD step of
eq. (28), from made-up models whose bootstrap term is not zero), Algorithm 2's episode loop
written into the textbook loop (:mod:`uavirl_edu.textbook.algorithm_2`, checked by the theta
it trains on a seeded small world), the one-hot basis x(s) of eq. (25), and the normalised
regret of a trained learner.
Stored results (:mod:`uavirl_edu.lab.stored`): ``"05-learner-comparison"``, the learners of
parts 5-6 of the chapter over four seeds at the paper's 1e4 episodes, and ``"05-irl-fig7"``,
apprenticeship learning (Algorithm 1) with Algorithm 2 as its learner over three seeds, the
returns of Fig. 7 included.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...sim.config import SimConfig
from ...sim.models.paper import DEFAULT_EXPERT_WEIGHTS
from ...sim.env import UAVEnv, decode_action, encode_action
from ...learners.basis import distinct_observations, fit_basis, transform
from ...sim.mdp import FlatMDP
from ...learners.qlearning_lfa import ALGORITHM_2, QLearningLFA
from ...regret import regret
from ...textbook.algorithm_2 import FeatureMap, q_learning_lfa, raw_basis, td_update
from ...sim.trajectories import rollout
from ..checker import BUILDING_MINUTES, Exercise, close, register
from ..stored import register_stored

__all__ = ["td_step_inputs", "N_EPISODES", "SEEDS", "IRL_SEEDS", "SHORT_EPISODES",
           "LEARNER_SETTINGS", "GREEDY_MAP_STATE", "LOOP_SETTINGS", "LOOP_EPISODES", "loop_world",
           "td_step_reference", "episode_loop_case", "episode_loop_reference", "one_hot_reference",
           "normalised_regret_reference", "build_learner_comparison", "build_irl_fig7"]

N_EPISODES = 10_000
"""NUM_EPS of every stored training run (Table 2: 1e4)."""
SEEDS = (0, 1, 2, 3)
"""Exploration seeds of the learner comparison."""
IRL_SEEDS = (0, 1, 2)
"""Seeds of the apprenticeship-learning runs (Algorithm 1 with Algorithm 2 inside)."""
SHORT_EPISODES = 1_000
"""The short budget at which the best greedy flight and the last model are compared."""
LEARNER_SETTINGS: dict[str, dict[str, Any]] = {
    "one-hot (default)": {},
    "one-hot, last model": {"eval_every": None},
    "raw, alpha = 0.01": {"basis": "raw", "learning_rate": 0.01},
    "raw, alpha = 0.01, last model": {"basis": "raw", "learning_rate": 0.01,
                                      "eval_every": None},
    "Algorithm 2 (paper)": dict(ALGORITHM_2),
}
"""The compared learners: ``QLearningLFA(n_episodes=N_EPISODES, **params)``."""
GREEDY_MAP_STATE = (2, 3)
"""(hops, power index) at which the greedy move of every cell is stored."""
_RETURN_CURVES = ("one-hot (default)", "Algorithm 2 (paper)")
_FIG7_ITERATIONS = (1, 2, 3)


# -- exercises --------------------------------------------------------------------------------
def td_step_reference(theta: NDArray[np.float64], x_s: NDArray[np.float64], action: int,
                      reward: float, x_next: NDArray[np.float64], terminated: bool,
                      gamma: float, alpha: float) -> NDArray[np.float64]:
    """theta after one step of Algorithm 2 (lines 17-23: the TD target of eq. (26), the SGD
    step of eq. (28)) from a copy of ``theta``, by the textbook's ``td_update``."""
    after = np.array(theta, dtype=float)
    td_update(after, np.asarray(x_s, dtype=float), int(action), float(reward),
              np.asarray(x_next, dtype=float), bool(terminated), gamma, alpha)
    return after


def td_step_inputs() -> dict[str, Any]:
    """The inputs of the TD-step exercise as part 1 of the chapter builds them, rebuilt here so
    that the grading copy's hidden check does not read them from the student's notebook: the
    2x3 world on the expert's weights, made-up models ``theta`` (seed 5), the step SE at power
    index 4 from the source, alpha = 0.1 and gamma = 0.99."""
    world = UAVEnv(SimConfig(n_rows=2, n_cols=3, hop_limit=3, ue_layout="random", n_ues=12,
                             ue_seed=9, source_cell=0, destination_cell=5),
                   weights=DEFAULT_EXPERT_WEIGHTS)
    theta = np.random.default_rng(5).normal(0.0, 0.5, (world.action_space.n, 6))
    obs, _ = world.reset()
    action = encode_action(move=2, power_index=4)
    next_obs, reward, terminated, _, _ = world.step(action)
    return {"theta": theta, "x_s": raw_basis(obs), "action": action, "reward": reward,
            "x_next": raw_basis(next_obs), "terminated": terminated, "gamma": 0.99,
            "alpha": 0.1}


register(Exercise(
    key="05-td-step",
    title="one step of Algorithm 2 by hand: the TD target (eq. (26)) and the SGD step (eq. (28))",
    reference=td_step_reference,
    inputs=("theta", "x_s", "action", "reward", "x_next", "terminated", "gamma", "alpha"),
    compare=close(rtol=1e-9, atol=1e-12),
    hidden_cases=(),  # the hidden check: the same comparison on td_step_inputs()
    hint="the target is what the step earned plus the discounted value of the best action "
         "from where it landed (unless it landed on the destination); the error is that "
         "target minus what the taken action's model predicted at x(s); only that model "
         "moves, by alpha times the error along x(s)",
))

LOOP_SETTINGS: dict[str, float] = {"gamma": 0.99, "alpha": 0.05, "epsilon_min": 0.1}
"""gamma, alpha and the epsilon floor of the episode-loop exercise (the notebook's
``GAMMA``, ``ALPHA``, ``EPSILON_MIN``)."""
LOOP_EPISODES = 200
"""Episodes of every training run the episode-loop exercise checks."""


def loop_world() -> UAVEnv:
    """The hidden check's other small world: 3x3 cells, hop limit 5, the expert's weights."""
    return UAVEnv(SimConfig(n_rows=3, n_cols=3, hop_limit=5, ue_layout="random", n_ues=18,
                            ue_seed=3, source_cell=0, destination_cell=8),
                  weights=DEFAULT_EXPERT_WEIGHTS)


def episode_loop_case(world: UAVEnv, seed: int) -> tuple[UAVEnv, FeatureMap, int, int]:
    """One checked run: ``(world, the raw basis [1, phi], seed, LOOP_EPISODES)``."""
    return world, raw_basis, seed, LOOP_EPISODES


def episode_loop_reference(world: UAVEnv, feature_map: FeatureMap, seed: int,
                           n_episodes: int, **inputs: Any) -> NDArray[np.float64]:
    """theta after the textbook's Algorithm 2 (:func:`~uavirl_edu.textbook.algorithm_2.
    q_learning_lfa`) with :data:`LOOP_SETTINGS` on ``world``."""
    return q_learning_lfa(world, seed, n_episodes, feature_map=feature_map,
                          **LOOP_SETTINGS).theta


register(Exercise(
    key="05-episode-loop",
    minutes=BUILDING_MINUTES,
    title="Algorithm 2's episode loop (lines 5-24): theta after training on a seeded world",
    reference=episode_loop_reference,
    inputs=("env",),
    cases=lambda env: [episode_loop_case(env, 0)],
    hidden_cases=lambda env: [episode_loop_case(env, 11), episode_loop_case(loop_world(), 4)],
    compare=close(rtol=1e-9, atol=1e-12),
    hint="an episode starts from env.reset() and runs until the environment says it is over; "
         "every step takes the next (u, random action) pair, explores when u < epsilon and "
         "otherwise takes the action of largest Q(s, .) (eq. (24), ties to the lowest index), "
         "steps the environment and makes one TD update from x(s) to x(s'); only reaching the "
         "destination stops the bootstrap, the hop limit does not",
))

def one_hot_reference(mdp: FlatMDP, state: int) -> NDArray[np.float64]:
    """x(s) of eq. (25) for the one-hot basis: the package's fitted basis on the distinct
    observations of ``mdp.phi``, applied to ``mdp.phi[state]``."""
    basis = fit_basis("onehot", distinct_observations(mdp.phi))
    return np.asarray(transform(basis, mdp.phi[state][None], "onehot").toarray()[0])


def normalised_regret_reference(model: Any, env: UAVEnv, weights: Any) -> list[float]:
    """[normalised regret from the source, normalised regret over all starts] of ``model``
    under ``weights`` (:func:`uavirl_edu.regret.regret`)."""
    score = regret(model, env, weights)
    return [score.normalised_source, score.normalised_mean]


register(Exercise(
    key="05-one-hot-x",
    title="x(s) of eq. (25) for the one-hot basis",
    reference=one_hot_reference,
    inputs=("mdp", "state"),
    compare=close(),
    hint="one entry per distinct observation, in the order of distinct_observations; the "
         "entry of the observation this state shows (compared at the observations' float32 "
         "precision) is 1, the others 0",
))

register(Exercise(
    key="05-normalised-regret",
    title="the normalised regret from the source and over all start cells",
    reference=normalised_regret_reference,
    inputs=("model", "env", "weights"),
    compare=close(rtol=1e-9, atol=1e-12),
    hint="the policy's regret as a fraction of the random policy's, from the source (the "
         "first start cell); over all starts, compare the mean regrets, not the mean of the "
         "fractions; answer a pair (from_source, over_starts)",
))


# -- stored results ---------------------------------------------------------------------------
def _greedy_moves(model: QLearningLFA, env: UAVEnv) -> list[int]:
    """The greedy move (eq. (24)) of ``model`` in every cell at :data:`GREEDY_MAP_STATE`."""
    hops, power = GREEDY_MAP_STATE
    return [int(decode_action(model.act(phi, {}))[0])
            for phi in env.features.values[:, hops, power]]


def _rounded(values: Any, digits: int = 6) -> list[float]:
    return [round(float(v), digits) for v in np.asarray(values, dtype=float)]


def build_learner_comparison() -> dict[str, Any]:
    """Every setting of :data:`LEARNER_SETTINGS` trained on the expert's weights for
    :data:`SEEDS` at :data:`N_EPISODES` episodes, scored by its exact regret; and the default
    learner at :data:`SHORT_EPISODES` returning its best greedy flight or its last model."""
    env = UAVEnv()
    w = np.array(DEFAULT_EXPERT_WEIGHTS, dtype=float)
    tiled = np.tile(w, (len(SEEDS), 1))
    settings: list[dict[str, Any]] = []  # a list: the file's keys are sorted, the order is not
    for name, params in LEARNER_SETTINGS.items():
        runs = QLearningLFA(n_episodes=N_EPISODES, **params).fit_runs(env, tiled, list(SEEDS))
        scores = [regret(model, env, w) for model in runs]
        first = rollout(env, runs[0])
        entry: dict[str, Any] = {
            "name": name,
            "params": dict(params),
            "normalised_source": [g.normalised_source for g in scores],
            "normalised_mean": [g.normalised_mean for g in scores],
            "arrives": [bool(rollout(env, model).terminal) for model in runs],
            "path_cells": [int(c) for c in first.cells],
            "path_powers": [int(p) for p in first.power_indices],
            "greedy_moves": _greedy_moves(runs[0], env),
        }
        if name in _RETURN_CURVES:
            entry["episode_returns"] = _rounded(runs[0].episode_returns_)
        settings.append(entry)
    short: dict[str, list[float]] = {}
    for label, every in (("best flight", 20), ("last model", None)):
        runs = QLearningLFA(n_episodes=SHORT_EPISODES, eval_every=every).fit_runs(
            env, tiled, list(SEEDS))
        short[label] = [regret(model, env, w).normalised_source for model in runs]
    return {"n_episodes": N_EPISODES, "seeds": list(SEEDS), "weights": w.tolist(),
            "greedy_map_state": {"hops": GREEDY_MAP_STATE[0], "power_index": GREEDY_MAP_STATE[1]},
            "settings": settings,
            "short": {"n_episodes": SHORT_EPISODES, **short}}


def build_irl_fig7() -> dict[str, Any]:
    """Algorithm 1 (max-margin, epsilon_IRL = 0.1, at most 10 iterations) with the default
    ``QLearningLFA`` at :data:`N_EPISODES` episodes as its learner, one run per seed of
    :data:`IRL_SEEDS`, on one demonstration of the exact expert: every iteration's D, w_i,
    regret on w_i and greedy path, the returned policy's regret on the expert's weights, and
    the training returns of Fig. 7 (iterations 1, 2, 3 of the first seed, as its caption)."""
    from ...expert import OptimalExpert, demonstrate
    from ...irl.apprenticeship import ApprenticeshipLearning

    env = UAVEnv()
    w = np.array(DEFAULT_EXPERT_WEIGHTS, dtype=float)
    demos = demonstrate(env, OptimalExpert().fit(env, w), 1, np.random.default_rng(0))
    runs = ApprenticeshipLearning(QLearningLFA(n_episodes=N_EPISODES), epsilon=0.1,
                                  max_iter=10, progress=False).fit_runs(demos, env,
                                                                        list(IRL_SEEDS))
    out = []
    for k, (seed, run) in enumerate(zip(IRL_SEEDS, runs)):
        history = []
        for record in run.history_:
            item: dict[str, Any] = {
                "iteration": int(record.iteration),
                "weights": _rounded(record.weights, 12),
                "hyper_distance": float(record.hyper_distance),
                "regret_source": float(record.regret.source),
                "normalised_regret_source": float(record.regret.normalised_source),
                "cells": [int(c) for c in record.trajectory.cells],
            }
            if k == 0 and record.iteration in _FIG7_ITERATIONS:
                item["episode_returns"] = _rounded(record.episode_returns)
            history.append(item)
        final = regret(run, env, w)
        out.append({"seed": int(seed), "converged": bool(run.converged_), "history": history,
                    "expert_regret_source": final.source,
                    "expert_normalised_regret_source": final.normalised_source})
    return {"n_episodes": N_EPISODES, "epsilon_irl": 0.1, "max_iter": 10,
            "seeds": list(IRL_SEEDS), "runs": out}


register_stored("05-learner-comparison", build_learner_comparison)
register_stored("05-irl-fig7", build_irl_fig7)
