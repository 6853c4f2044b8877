"""Chapter 11's exercises: maximum causal entropy IRL beside apprenticeship learning
(Algorithm 1, the max-margin QP of eq. (17)), on the exact MDP."""

from __future__ import annotations

from typing import Any

import numpy as np

from ...expert import DEFAULT_EXPERT_WEIGHTS
from ...irl import feature_expectation
from ...maxent import expected_feature_expectation, log_likelihood, soft_value_iteration
from ..checker import Exercise, close, equal, register

SOFT_STATE = (0 * 9 + 7) * 6 + 0
"""The flat index of the state (cell 0, hop 7, power index 0) of exercise 11-soft-value."""


def _soft_value(*, env: Any) -> float:
    return float(soft_value_iteration(env, DEFAULT_EXPERT_WEIGHTS).v[SOFT_STATE])


def _moment_gap(*, env: Any, demo: Any) -> np.ndarray:
    w = np.asarray(DEFAULT_EXPERT_WEIGHTS, dtype=float)
    mu_e = feature_expectation([demo], 0.99, form="reached")  # eq. (15), states reached
    return mu_e - expected_feature_expectation(env, soft_value_iteration(env, w).pi)


def _step_raises_likelihood(*, env: Any, demo: Any) -> bool:
    w = np.asarray(DEFAULT_EXPERT_WEIGHTS, dtype=float)
    step = w + 1e-3 * _moment_gap(env=env, demo=demo)
    return bool(log_likelihood(step, [demo], env) > log_likelihood(w, [demo], env))


def _closest_pair(*, families: Any) -> tuple[str, str]:
    from ...widgets.irl_families import REWARD_FAMILIES

    pairs = [(a, b) for i, a in enumerate(REWARD_FAMILIES) for b in REWARD_FAMILIES[i + 1:]]
    return max(pairs, key=lambda pair: families.cosine(*pair))


register(Exercise(
    key="11-soft-value",
    title="one soft Bellman backup: V(s) = log sum_a exp Q(s, a) one hop before the limit",
    reference=_soft_value,
    inputs=("env",),
    compare=close(rtol=1e-9, atol=1e-9),
    hint="the successors of (0, 7, 0) are at hop 8, the hop limit, where V = 0, so "
         "Q(s, a) = w . phi(next_cell[0, a], 8, power_of_action[a]); then log-sum-exp over "
         "the 36 actions",
))
register(Exercise(
    key="11-moment-gap",
    title="the gradient of maximum causal entropy IRL, mu_E - mu_pi (eq. (15) discounting)",
    reference=_moment_gap,
    inputs=("env", "demo"),
    compare=close(rtol=1e-9, atol=1e-9),
    hint="mu_E is feature_expectation([demo], 0.99, form='reached') (the states reached, as "
         "mu_pi counts them); mu_pi is "
         "expected_feature_expectation(env, soft_value_iteration(env, w).pi) at the expert's "
         "weights w",
))
register(Exercise(
    key="11-likelihood-step",
    title="predict whether a small step along the moment gap raises the log-likelihood",
    reference=_step_raises_likelihood,
    inputs=("env", "demo"),
    compare=equal(),
    hint="the moment gap is the gradient of the (discounted) log-likelihood; a small enough "
         "step along a gradient goes uphill",
))
register(Exercise(
    key="11-closest-families",
    title="the two reward families whose recovered rewards point in the closest directions",
    reference=_closest_pair,
    inputs=("families",),
    compare=equal(),
    hint="compare families.cosine(a, b) over the three pairs of REWARD_FAMILIES, each pair in "
         "the order of REWARD_FAMILIES",
))
