"""Chapter 12's exercises (the capstone): a hand-flown demonstration, its feature expectation
mu_E of eq. (15), and apprenticeship learning (Algorithm 1) on it."""

from __future__ import annotations

from typing import Any


from ...irl import feature_expectation
from ...trajectories import rollout
from ..checker import Exercise, close, equal, register

register(Exercise(
    key="12-mu-e",
    title="eq. (15), the feature expectation mu_E of your demonstration (gamma = 0.99)",
    reference=lambda *, demonstration: feature_expectation([demonstration], 0.99),
    inputs=("demonstration",),
    compare=close(rtol=1e-6, atol=1e-9),
    hint="mu_E = sum_{t=0}^{T} gamma^t phi(s_t), eq. (15) as printed: the features of every "
         "state from the start, demonstration.obs, the first one undiscounted",
))


def _apprentice_matches(*, al: Any, env: Any, demonstration: Any) -> bool:
    """True when the apprentice's greedy flight from the source flies the demonstration's
    cells."""
    return list(rollout(env, al).cells) == list(demonstration.cells)


register(Exercise(
    key="12-predict-match",
    title="predict whether the apprentice flies exactly the cells of your demonstration",
    reference=_apprentice_matches,
    inputs=("al", "env", "demonstration"),
    compare=equal(),
    hint="Algorithm 1 sees your flight only through mu_E and stops once D < epsilon_IRL; the "
         "exact planner then flies the optimum of the recovered reward: are your cells optimal "
         "for it? (matching feature expectations neither forces nor forbids matching cells)",
))
register(Exercise(
    key="12-hyper-distance",
    title="the hyper distance D = |w . (mu_E - mu_i)| of the last iteration of Algorithm 1",
    reference=lambda *, al: float(al.hyper_distances_[-1]),
    inputs=("al",),
    compare=close(rtol=1e-6, atol=1e-9),
    hint="take w and mu of al.history_[-1] and mu_E from al.mu_expert_; D is the absolute "
         "value of the dot product of w with mu_E - mu",
))
