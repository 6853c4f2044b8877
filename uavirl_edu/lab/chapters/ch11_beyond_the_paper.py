"""Chapter 11's exercises: maximum causal entropy IRL beside apprenticeship learning
(Algorithm 1, the max-margin QP of eq. (17)), on the exact MDP."""

from __future__ import annotations

from typing import Any

import numpy as np

from ...sim.models.paper import DEFAULT_EXPERT_WEIGHTS
from ...irl.apprenticeship import feature_expectation
from ...irl.soft_values import expected_feature_expectation, soft_value_iteration
from ...irl.maxent import log_likelihood
from ..checker import Exercise, close, register

SOFT_STATE = (0 * 9 + 7) * 6 + 0
"""The flat index of the state (cell 0, hop 7, power index 0) of exercise 11-soft-value."""


def _soft_value(*, env: Any) -> float:
    return float(soft_value_iteration(env, DEFAULT_EXPERT_WEIGHTS).v[SOFT_STATE])


def _moment_gap(*, env: Any, demo: Any) -> np.ndarray:
    w = np.asarray(DEFAULT_EXPERT_WEIGHTS, dtype=float)
    mu_e = feature_expectation([demo], 0.99, form="reached")  # eq. (15), states reached
    return mu_e - expected_feature_expectation(env, soft_value_iteration(env, w).pi)


STEP_SIZE = 1e-3
"""The step along the moment gap of exercise 11-likelihood-change."""


def _likelihood_change(*, env: Any, demo: Any) -> float:
    """How much one step of :data:`STEP_SIZE` along the moment gap, from the expert's weights,
    changes the demonstration's log-likelihood."""
    w = np.asarray(DEFAULT_EXPERT_WEIGHTS, dtype=float)
    step = w + STEP_SIZE * _moment_gap(env=env, demo=demo)
    return float(log_likelihood(step, [demo], env) - log_likelihood(w, [demo], env))


def _family_cosines(*, families: Any) -> np.ndarray:
    """The cosines between the reward families' recovered rewards, in the order of
    ``REWARD_FAMILIES`` (row and column)."""
    from ...widgets.irl_families import REWARD_FAMILIES

    return np.array([[families.cosine(a, b) for b in REWARD_FAMILIES] for a in REWARD_FAMILIES])


register(Exercise(
    key="11-soft-value",
    title="one soft Bellman backup: V(s) = log sum_a exp Q(s, a) one hop before the limit",
    reference=_soft_value,
    inputs=("env",),
    compare=close(rtol=1e-9, atol=1e-9),
    hint="every successor of (0, 7, 0) sits at the hop limit, where nothing follows, so each "
         "action's Q is the reward of the state it reaches (its cell, its power, the hop "
         "count after the step); the soft value is a log-sum-exp over all 36 actions, not "
         "their max",
))
register(Exercise(
    key="11-moment-gap",
    title="the gradient of maximum causal entropy IRL, mu_E - mu_pi (eq. (15) discounting)",
    reference=_moment_gap,
    inputs=("env", "demo"),
    compare=close(rtol=1e-9, atol=1e-9),
    hint="the gradient is the demonstration's discounted feature counts minus the soft "
         "policy's expected ones, at the expert's weights; both sides must count the same "
         "states (the soft policy's counts the states reached), so check which form of eq. "
         "(15) your mu_E uses",
))
register(Exercise(
    key="11-likelihood-change",
    title="the change of the log-likelihood after a small step along the moment gap",
    reference=_likelihood_change,
    inputs=("env", "demo"),
    compare=close(rtol=1e-6, atol=1e-12),
    hint="measure it: the demonstration's log-likelihood after the step minus before, both at "
         "full precision; if the moment gap is the gradient, the change is close to (not "
         "equal to) the step size times the gap's squared length, a check of your sign",
))
register(Exercise(
    key="11-family-cosines",
    title="the cosines between the three reward families' recovered rewards",
    reference=_family_cosines,
    inputs=("families",),
    compare=close(rtol=1e-9, atol=1e-12),
    hint="each family's weights are a unit vector, so the cosine of two of them needs no "
         "division; the matrix follows the order of REWARD_FAMILIES in rows and columns, is "
         "symmetric and has ones on its diagonal",
))
