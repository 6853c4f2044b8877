"""Chapter 4's exercises and stored result: apprenticeship learning via IRL (sections 3.1-3.2,
eqs. (15)-(22), Algorithm 1).

Exercises: the matrices G and h of eqs. (21)-(22), the hyper distance D of one iteration of
Algorithm 1 beside ||mu_E - mu_i||, and one step of the projection method. Every reference is
computed by :mod:`uavirl_edu.irl`.

Stored result ``04-qlearning-irl``: Algorithm 1 with the Q-learning learner (Algorithm 2) at
the paper's budget of 1e4 episodes per iteration, for the chapter's seeds, as
:func:`irl_runs_record` summarises it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ...env import UAVEnv
from ...expert import DEFAULT_EXPERT_WEIGHTS, OptimalExpert, demonstrate
from ...irl import ApprenticeshipLearning, projection_points, svm_qp
from ...regret import regret
from ...trajectories import rollout
from ..checker import Exercise, close, pair, register
from ..stored import register_stored

__all__ = ["pair", "irl_runs_record", "build_qlearning_irl", "QLEARNING_IRL_SETTINGS"]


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
    hint="G stacks -mu_E on top of one row mu_i per learner (n + 1 rows, k columns); h is a "
         "column of n + 1 entries, all -1 (eqs. (19b)-(19c) written as G w <= h)",
))


# -- exercise 2: the hyper distance of one iteration (Algorithm 1) --------------------------
def _hyper_distance(irl: ApprenticeshipLearning, iteration: int) -> tuple[float, float]:
    record = irl.history_[iteration - 1]
    return record.hyper_distance, record.distance


register(Exercise(
    key="04-hyper-distance",
    title="the hyper distance D of Algorithm 1 and ||mu_E - mu_i|| of one iteration",
    reference=_hyper_distance,
    inputs=("irl", "iteration"),
    compare=pair("D", "||mu_E - mu_i||", close(rtol=1e-6)),
    hint="D = |w_i . (mu_E - mu_i)| uses the iteration's unit-norm weights; the other is the "
         "Euclidean norm of mu_E - mu_i, with no w in it. Iteration i is history_[i - 1]",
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
    hint="with d = mu_i - mu_bar_(i-1), the step is t = d . (mu_E - mu_bar_(i-1)) / (d . d), "
         "clipped to [0, 1]; mu_bar_i = mu_bar_(i-1) + t d",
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
