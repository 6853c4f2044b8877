"""Fit one registered method (:mod:`uavirl_edu.evaluation.methods`) on one environment, the way the
simulator app trains a policy when it is first selected.

Every method starts from the exact expert of the environment
(:class:`~uavirl_edu.expert.OptimalExpert`) and its demonstration: apprenticeship learning
(Algorithm 1) runs the method's learner on the expert's trajectory; maximum causal entropy
IRL recovers a reward from it, which the method's learner then learns or plans; behavioural
cloning (section 3.5) fits a tree on windy demonstrations. The experiment of section 4
trains many runs at once instead (:mod:`uavirl_edu.evaluation.training`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import methods as registry
from .budgets import Budget
from ..sim.env import UAVEnv
from ..expert import OptimalExpert, demonstrate
from ..sim.policies import Policy

__all__ = ["fit_method"]


def fit_method(name: str, env: UAVEnv, budget: Budget, *, random_state: int = 0,
               callback: Any = None, callback_every: int = 100,
               progress: bool = False) -> Policy:
    """The fitted policy of the registered method ``name`` on ``env`` at ``budget`` (a
    :class:`~uavirl_edu.evaluation.budgets.Budget`), seeded by ``random_state``.

    Apprenticeship methods return the fitted
    :class:`~uavirl_edu.irl.apprenticeship.ApprenticeshipLearning` (a policy: it flies its returned
    policy), with ``callback(iteration, episodes_done, returns)`` called every
    ``callback_every`` training episodes and tqdm bars when ``progress``; baselines are built
    with ``random_state``; the human pilot is not fitted.
    """
    method = registry.get(name)
    if method.family == registry.HUMAN:
        raise ValueError(f"method = {name!r} is invalid here: the human pilot is not fitted")
    if method.family == registry.BASELINE:
        return method.build(env, random_state)
    expert = OptimalExpert().fit(env)
    if method.family == registry.REFERENCE:
        return expert
    rng = np.random.default_rng(random_state)
    if method.family == registry.CLONING:
        from ..bc import BehavioralCloning

        demos = demonstrate(env, expert, budget.bc_demonstrations, rng, wind=budget.bc_wind)
        return BehavioralCloning(random_state=random_state).fit(demos)
    demonstration = demonstrate(env, expert, 1, rng)
    learner = method.make_learner(budget, random_state=random_state)
    if method.family == registry.MAXENT:
        from ..irl.maxent import MaxEntIRL

        maxent = MaxEntIRL(max_iter=budget.maxent_iterations,
                           random_state=random_state).fit(demonstration, env)
        return learner.fit(env, maxent.unit_weights_)
    from ..irl.apprenticeship import ApprenticeshipLearning

    irl = ApprenticeshipLearning(learner, max_iter=budget.irl_max_iter,
                                 random_state=random_state, progress=progress)
    return irl.fit(demonstration, env, callback=callback, callback_every=callback_every)
