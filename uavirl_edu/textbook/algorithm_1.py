"""Algorithm 1 of the paper, apprenticeship learning via IRL (sections 3.1-3.2), one run.

Read it beside the pseudo-code: each step carries the number of its line in Algorithm 1 and
of its equation. The expert's feature expectation mu_E is eq. (15) as printed (the start
state included); each iteration solves the max-margin QP of eqs. (19a)-(19c) in the standard
form of eqs. (20a)-(20c), P = 2 I, q = 0, G of eq. (21), h of eq. (22), with cvxopt, trains a
policy on the reward w . phi with the given ``inner_rl`` (line 9), flies it once through
``env.reset()`` / ``env.step()`` and stops when the hyper distance D = |w . (mu_E - mu_i)|
falls below epsilon_IRL. Returned, as in the paper: the stopping iteration's w_i, mu_i and
pi_i (the last iteration's when no D fell below epsilon within ``max_iter``).

When no w separates mu_E from the learners (mu_E in their cone), the QP is infeasible; as in
the authors' code, the oldest learner row is dropped until it is not.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from cvxopt import matrix, solvers
from numpy.typing import NDArray

from .._internal.checks import is_number
from ..sim.env import UAVEnv
from ..sim.policies import Policy, RandomPolicy
from .arguments import check_integer, check_number

__all__ = ["Algorithm1Result", "apprenticeship_learning", "expert_feature_expectation",
           "run_simulation", "solve_qp"]

Vector = NDArray[np.float64]


def discounted_sum(observations: Sequence[NDArray], gamma: float) -> Vector:
    """sum_t gamma^t phi(s_t) over one trajectory's states s_0 .. s_T (eq. (15), inner sum)."""
    return gamma ** np.arange(len(observations)) @ np.asarray(observations, dtype=float)


def expert_feature_expectation(demonstrations: Sequence[Any], gamma: float) -> Vector:
    """Eq. (15): mu_E = (1/N) sum_j sum_t gamma^t phi(s_t^j), over each demonstration's obs."""
    return sum(discounted_sum(t.obs, gamma) for t in demonstrations) / len(demonstrations)


def run_simulation(env: UAVEnv, policy: Policy, gamma: float, seed: int | None = None) -> Vector:
    """Lines 10-11: reset the environment, fly ``policy`` from the source, mu of eq. (15)."""
    obs, info = env.reset(seed=seed)
    observations = [obs]
    done = info["cell"] == env.config.destination_cell
    while not done:
        obs, _, terminated, truncated, info = env.step(int(policy.act(obs, info)))
        observations.append(obs)
        done = terminated or truncated
    return discounted_sum(observations, gamma)


def solve_qp(mu_expert: Vector, mu_learners: Sequence[Vector]) -> Vector:
    """Lines 7-8: the unit-norm w of min ||w||^2 s.t. w . mu_E >= 1, w . mu_i <= -1 (19a)-(19c)."""
    k = len(mu_expert)
    P, q = 2.0 * np.eye(k), np.zeros(k)                          # eq. (20a): ||w||^2
    for oldest in range(len(mu_learners) + 1):                    # rows kept: mu_oldest .. mu_n
        G = np.vstack([-mu_expert, *mu_learners[oldest:]])       # eq. (21)
        h = -np.ones(len(G))                                      # eq. (22)
        if oldest == len(mu_learners):                            # mu_E alone: closed form
            w = mu_expert / (mu_expert @ mu_expert)
            break
        try:
            found = solvers.qp(matrix(P), matrix(q), matrix(G), matrix(h),
                               options={"show_progress": False})   # eq. (20b): G w <= h
        except (ArithmeticError, ValueError):                     # cvxopt on an infeasible QP
            continue
        w = np.array(found["x"]).ravel()
        if found["status"] == "optimal" and np.max(G @ w - h) <= 1e-6:
            break                                                 # feasible: done
    return w / np.linalg.norm(w)                                  # line 8: Weights / norm


@dataclass(frozen=True)
class Algorithm1Result:
    """What one run of Algorithm 1 found.

    ``weights[i - 1]``, ``hyper_distances[i - 1]`` and ``policies[i - 1]`` are w_i, D_i and
    pi_i of iteration i = 1 .. n; ``mus`` holds mu_0 (the random first policy's, line 5) then
    mu_1 .. mu_n; ``stopping_iteration`` is the i whose D_i < epsilon broke the loop (n when
    none did, ``converged`` False); ``weights_``, ``mu_`` and ``policy_`` are what line 17
    returns, those of the stopping iteration.
    """

    mu_expert: Vector
    mus: list[Vector]
    weights: list[Vector]
    hyper_distances: list[float]
    policies: list[Policy]
    stopping_iteration: int
    converged: bool

    @property
    def weights_(self) -> Vector:
        return self.weights[self.stopping_iteration - 1]

    @property
    def mu_(self) -> Vector:
        return self.mus[self.stopping_iteration]

    @property
    def policy_(self) -> Policy:
        return self.policies[self.stopping_iteration - 1]


def apprenticeship_learning(demonstrations: Sequence[Any], env: UAVEnv,
                            inner_rl: Callable[[UAVEnv, Vector], Policy], epsilon: float = 0.1,
                            max_iter: int = 10, gamma: float = 0.99,
                            random_state: int | None = None) -> Algorithm1Result:
    """Algorithm 1: ``inner_rl(env, w)`` returns a policy (``act(obs, info)``) trained on the
    reward w . phi; ``demonstrations`` hold the expert's ``obs`` (rows phi(s_0) .. phi(s_T));
    ``random_state`` seeds the random first policy and the flights."""
    check_number("epsilon", epsilon, 0, low_open=True)
    check_integer("max_iter", max_iter, 1)
    if not (is_number(gamma) and 0 < gamma <= 1):
        raise ValueError(f"gamma = {gamma!r} is invalid: expected a discount in (0, 1]")
    if len(demonstrations) == 0:
        raise ValueError("demonstrations = [] is invalid: expected at least one trajectory")
    if not callable(inner_rl):
        raise ValueError(f"inner_rl = {inner_rl!r} is invalid: expected a function "
                         "inner_rl(env, w) -> policy")
    seeds = np.random.default_rng(random_state).integers(2**31 - 1, size=max_iter + 1)
    # Initialization (lines 1-5): the environment and the expert trajectories are given
    mu_E = expert_feature_expectation(demonstrations, gamma)                      # line 4
    first = RandomPolicy(env, random_state=int(seeds[0]))
    mus = [run_simulation(env, first, gamma, int(seeds[0]))]                      # line 5
    weights, distances, policies = [], [], []
    for i in range(1, max_iter + 1):                          # line 6: while True (max_iter)
        w = solve_qp(mu_E, mus)                                # lines 7-8, eqs. (19)-(22)
        policy = inner_rl(env, w)                             # line 9: pi_i = learner(w_i)
        mu_i = run_simulation(env, policy, gamma, int(seeds[i]))  # lines 10-11
        mus.append(mu_i)                                      # line 12
        D = abs(w @ (mu_E - mu_i))                            # line 13: hyper distance
        weights.append(w)
        distances.append(float(D))
        policies.append(policy)
        if D < epsilon:                                       # line 14
            break                                             # line 15
    return Algorithm1Result(mu_E, mus, weights, distances, policies,          # line 17
                            stopping_iteration=i, converged=bool(D < epsilon))
