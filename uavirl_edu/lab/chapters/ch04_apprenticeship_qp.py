"""Chapter 4's exercises and stored result: apprenticeship learning via IRL (sections 3.1-3.2,
eqs. (15)-(22), Algorithm 1).

Exercises: the matrices G and h of eqs. (21)-(22); Algorithm 1's loop (lines 6-17) written
around the textbook's pieces and the exact planner, checked against
:func:`uavirl_edu.textbook.algorithm_1.apprenticeship_learning` (the same w_i in every
iteration and the same stopping iteration); one step of the projection method.

Stored result ``04-qlearning-irl``: Algorithm 1 with the Q-learning learner (Algorithm 2) at
the paper's budget of 1e4 episodes per iteration, for the chapter's seeds, as
:func:`irl_runs_record` summarises it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ...sim.config import SimConfig
from ...sim.env import UAVEnv
from ...sim.models.paper import DEFAULT_EXPERT_WEIGHTS
from ...expert import OptimalExpert, demonstrate
from ...irl.apprenticeship import ApprenticeshipLearning
from ...irl.weights import projection_points, svm_qp
from ...regret import regret
from ...textbook.algorithm_1 import apprenticeship_learning
from ...sim.trajectories import rollout
from ..checker import BUILDING_MINUTES, MALFORMED, WRONG, Exercise, Status, close, pair, register
from ..stored import register_stored

__all__ = ["exact_planner", "small_world", "irl_runs_record", "build_qlearning_irl",
           "QLEARNING_IRL_SETTINGS"]


# -- exercise 1: G and h of eqs. (21)-(22) --------------------------------------------------
def _qp_g_h(mu_expert: Any, mu_learners: Any) -> tuple[np.ndarray, np.ndarray]:
    qp = svm_qp(mu_expert, mu_learners)
    return qp.G, qp.h


register(Exercise(
    key="04-qp-matrices",
    title="G of eq. (21) and h of eq. (22) for mu_E and the learners' mus",
    reference=_qp_g_h,
    cases=[
        (np.array([1.5, 0.5]), np.array([[0.3, 1.6], [1.0, 1.8], [1.6, 1.9]])),
        (np.array([3.111, 3.363, 0.941, 5.506, 1.309]),
         np.array([[6.051, 4.295, 0.0, 4.555, 2.239]])),
        (np.array([0.2, -1.0, 4.0]), np.array([[1.0, 2.0, 3.0], [0.0, 0.0, 1.0],
                                               [-2.0, 0.5, 0.0], [1.0, 1.0, 1.0]])),
    ],
    compare=pair("G", "h"),
    hint="every constraint of eqs. (19b)-(19c) must read (row of G) . w <= (entry of h): turn "
         "the expert's >= around by a sign, and give G one row per constraint (k columns) and "
         "h one entry per row, as a flat array of shape (n + 1,)",
))


# -- exercise 2: Algorithm 1's loop, given an exact planner --------------------------------
def exact_planner(env: UAVEnv, weights: np.ndarray) -> OptimalExpert:
    """Line 9 with perfect RL: the exact planner of chapter 3 fitted on the reward w . phi."""
    return OptimalExpert().fit(env, weights=weights)


def small_world() -> UAVEnv:
    """A 2x3 world with a hop limit of 3 and 12 UEs, small enough to run Algorithm 1 live."""
    return UAVEnv(SimConfig(n_rows=2, n_cols=3, hop_limit=3, ue_layout="random", n_ues=12,
                            ue_seed=9, source_cell=0, destination_cell=5))


def _loop_case(env: UAVEnv, random_state: int, epsilon: float = 0.1,
               max_iter: int = 10) -> tuple[Any, ...]:
    """The arguments of ``apprenticeship_learning``: the exact expert's demonstration of
    ``env``, the exact planner as inner RL, epsilon, max_iter, gamma and the seed."""
    demos = demonstrate(env, OptimalExpert().fit(env), 1, np.random.default_rng(0))
    return (demos, env, exact_planner, epsilon, max_iter, 0.99, random_state)


def _textbook_loop(*case: Any) -> tuple[list[np.ndarray], int]:
    result = apprenticeship_learning(*case)
    return result.weights, result.stopping_iteration


def _same_loop(answer: Any, expected: tuple[list[np.ndarray], int]
               ) -> tuple[Status, str] | None:
    """The same w_i in every iteration (to float tolerance) and the same stopping iteration."""
    if not (isinstance(answer, (tuple, list)) and len(answer) == 2):
        return MALFORMED, (f"expected a pair (weights, stopping_iteration), got "
                           f"{type(answer).__name__}")
    weights, stop = answer
    want_weights, want_stop = expected
    try:
        weights = [np.asarray(w, dtype=float) for w in weights]
    except (TypeError, ValueError):
        return MALFORMED, "expected weights to be a list of arrays w_1 .. w_n"
    for i, (got, want) in enumerate(zip(weights, want_weights), start=1):
        if got.shape != want.shape:
            return MALFORMED, f"w_{i} has shape {got.shape}, expected {want.shape}"
        if not np.allclose(got, want, rtol=1e-6, atol=1e-9):
            return WRONG, f"w_{i} = {np.round(got, 3)} is not the w of iteration {i}"
    if len(weights) != len(want_weights):
        more = "longer" if len(weights) > len(want_weights) else "shorter"
        return WRONG, (f"your loop ran {len(weights)} iteration(s), {more} than Algorithm 1's "
                       "(its w_i agree as far as they go)")
    if isinstance(stop, bool) or not isinstance(stop, (int, np.integer)):
        return MALFORMED, f"expected the stopping iteration as an int, got {stop!r}"
    if stop != want_stop:
        return WRONG, f"stopping iteration {stop} is not the iteration the loop stopped at"
    return None


register(Exercise(
    key="04-algorithm-1-loop",
    minutes=BUILDING_MINUTES,
    title="Algorithm 1's loop (lines 6-17) with the exact planner as inner RL",
    reference=_textbook_loop,
    cases=lambda: [_loop_case(UAVEnv(), random_state=0)],
    hidden_cases=lambda: [_loop_case(small_world(), random_state=5),
                          _loop_case(UAVEnv(), random_state=6, epsilon=0.3),
                          _loop_case(UAVEnv(), random_state=0, max_iter=3)],
    compare=_same_loop,
    hint="line 12 grows the list that the QP of line 7 sees next time; line 13's D is a "
         "distance in value under the current w, not ||mu_E - mu_i||; return the w_i of every "
         "iteration run and the number i (counted from 1) of the iteration that ended the loop",
))


# -- exercise 3: one step of the projection method ------------------------------------------
def _projection_step(mu_expert: Any, mu_bar_previous: Any, mu_new: Any) -> np.ndarray:
    return projection_points(mu_expert, [mu_bar_previous, mu_new])[-1]


register(Exercise(
    key="04-projection-step",
    title="one step of the projection method: mu_bar_i from mu_bar_(i-1) and mu_i",
    reference=_projection_step,
    cases=[
        (np.array([1.5, 0.5]), np.array([0.3, 1.6]), np.array([1.6, 0.4])),   # t = 0.92
        (np.array([1.5, 0.5]), np.array([0.3, 1.6]), np.array([1.0, 1.8])),   # t = 1.17, clipped
        (np.array([1.5, 0.5]), np.array([0.3, 1.6]), np.array([-1.0, 2.0])),  # t = -1.08, clipped
        (np.array([3.0, 3.0, 1.0, 5.0, 1.0]), np.array([6.0, 4.0, 0.0, 4.0, 2.0]),
         np.array([2.5, 2.5, 1.0, 3.0, 2.0])),
    ],
    compare=close(rtol=1e-6),
    hint="mu_bar_i is the orthogonal projection of mu_E onto the line through mu_bar_(i-1) "
         "and mu_i, kept on the segment between them: the step along the segment is a ratio "
         "of two dot products, and it may not leave [0, 1]",
))


# -- stored result: Algorithm 1 with Q-learning at the paper's budget -----------------------
QLEARNING_IRL_SETTINGS: dict[str, Any] = {"n_episodes": 10_000, "seeds": [0, 1, 2, 3, 4],
                                          "epsilon": 0.1, "max_iter": 10, "gamma": 0.99}
"""The chapter's defaults for Algorithm 1 with the Q-learning learner (the paper's budget)."""


def irl_runs_record(runs: Sequence[ApprenticeshipLearning], env: UAVEnv,
                    seeds: Sequence[int], n_episodes: int) -> dict[str, Any]:
    """A JSON-serialisable summary of fitted Algorithm 1 runs (one per seed).

    Per run: whether D fell below epsilon_IRL, the iterations, and per iteration the weights
    w_i, D, ||mu_E - mu_i||, the QP rows dropped, the learner's normalised regret on its own
    w_i and the greedy path; then the returned policy (``returned_iteration``, 0-based), its
    rollout from the source and its regret on the expert's weights
    (``DEFAULT_EXPERT_WEIGHTS``).
    """
    if len(runs) != len(seeds):
        raise ValueError(f"seeds = {list(seeds)!r} is invalid: expected one seed per run "
                         f"({len(runs)} runs)")
    w_expert = np.array(DEFAULT_EXPERT_WEIGHTS)
    records = []
    for seed, irl in zip(seeds, runs):
        final = rollout(env, irl)
        gap = regret(irl, env, w_expert, irl.gamma)
        records.append({
            "seed": int(seed),
            "converged": bool(irl.converged_),
            "n_iter": int(irl.n_iter_),
            "returned_iteration": int(irl.returned_iteration_),
            "weights": [[float(v) for v in r.weights] for r in irl.history_],
            "hyper_distances": [float(r.hyper_distance) for r in irl.history_],
            "distances": [float(r.distance) for r in irl.history_],
            "n_dropped": [int(r.n_dropped) for r in irl.history_],
            "regret": [float(r.regret.normalised_source) for r in irl.history_],
            "paths": [[int(c) for c in r.trajectory.cells] for r in irl.history_],
            "returned_cells": [int(c) for c in final.cells],
            "returned_powers": [int(p) for p in final.power_indices[1:]],
            "reaches": bool(final.terminal),
            "gap_expert": float(gap.source),
            "gap_expert_normalised": float(gap.normalised_source),
        })
    first = runs[0]
    return {"learner": f"QLearningLFA(n_episodes={n_episodes})", "n_episodes": int(n_episodes),
            "seeds": [int(s) for s in seeds], "epsilon": float(first.epsilon),
            "max_iter": int(first.max_iter), "gamma": float(first.gamma),
            "mu_expert": [float(v) for v in first.mu_expert_], "runs": records}


def build_qlearning_irl() -> dict[str, Any]:
    """Algorithm 1 with ``QLearningLFA`` at the chapter's defaults (:data:`QLEARNING_IRL_SETTINGS`)
    on the exact expert's demonstration, as the chapter sets it up."""
    from ...learners import QLearningLFA

    settings = QLEARNING_IRL_SETTINGS
    env = UAVEnv()
    demos = demonstrate(env, OptimalExpert().fit(env), 1, np.random.default_rng(0))
    runs = ApprenticeshipLearning(QLearningLFA(n_episodes=settings["n_episodes"]),
                                  epsilon=settings["epsilon"], max_iter=settings["max_iter"],
                                  gamma=settings["gamma"], progress=False
                                  ).fit_runs(demos, env, settings["seeds"])
    return irl_runs_record(runs, env, settings["seeds"], settings["n_episodes"])


register_stored("04-qlearning-irl", build_qlearning_irl)
