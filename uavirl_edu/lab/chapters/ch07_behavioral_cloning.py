"""Chapter 7's exercises: behavioural cloning with a Gini decision tree (section 3.5,
eqs. (30)-(31)).

Exercises: the BC training set (features -> action label) of one demonstration, the Gini
impurity of a node's labels, and a prediction of whether the cloned policy reaches the
destination from a start the expert never flew from. The references are computed by
:mod:`uavirl_edu.bc`, by scikit-learn's tree (the one ``BehavioralCloning`` fits) and by
:func:`uavirl_edu.trajectories.rollout`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from sklearn.tree import DecisionTreeClassifier

from ...bc import demonstration_dataset
from ...trajectories import Trajectory, rollout
from ..checker import Exercise, close, equal, pair, register

__all__ = ["root_gini"]


# -- exercise 1: the BC training set of one demonstration (eq. (30)) ------------------------
def _dataset(trajectory: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    return demonstration_dataset([trajectory])


register(Exercise(
    key="07-bc-dataset",
    title="the (phi(s_t), a_t) pairs of one demonstration, eq. (30), as BC's training set",
    reference=_dataset,
    inputs=("trajectory",),
    compare=pair("X", "y"),
    hint="a trajectory of T moves has T + 1 observations obs[0..T] and T actions acts[0..T-1]; "
         "action a_t is taken in the state of obs[t], so X pairs obs[:-1] with y = acts (the "
         "last state, where the flight ends, has no action)",
))


# -- exercise 2: the Gini impurity of a node's labels ---------------------------------------
def root_gini(labels: Any) -> float:
    """The Gini impurity of ``labels`` as scikit-learn's ``DecisionTreeClassifier(criterion=
    "gini")`` computes it: the impurity of the root of a tree grown on them (one leaf, as the
    features are constant)."""
    y = np.asarray(labels).ravel()
    if y.size == 0:
        raise ValueError("labels = [] is invalid: expected at least one class label")
    tree = DecisionTreeClassifier(criterion="gini").fit(np.zeros((y.size, 1)), y)
    return float(tree.tree_.impurity[0])


register(Exercise(
    key="07-gini",
    title="the Gini impurity of a node's labels",
    reference=root_gini,
    cases=[([24, 24, 24, 24],), ([24, 18],), ([24, 18, 13, 20, 31],),
           ([24, 24, 24, 18, 18, 13],), ([7] * 9 + [3],)],
    compare=close(rtol=1e-9, atol=1e-12),
    hint="Gini = 1 - sum_k p_k^2, p_k the fraction of the labels equal to class k (count each "
         "distinct label once); a pure node has Gini 0",
))


# -- exercise 3: predict whether BC arrives from an unseen start ----------------------------
def _reaches(env: Any, policy: Any, start_cell: int) -> bool:
    return bool(rollout(env, policy, start_cell=start_cell).terminal)


register(Exercise(
    key="07-bc-reaches",
    title="whether the cloned policy reaches the destination from the given start cell",
    reference=_reaches,
    inputs=("env", "policy", "start_cell"),
    compare=equal(),
    hint="True or False; fly it: rollout(env, bc, start_cell=...).terminal, and look at which "
         "cells of that path the expert's demonstrations visited",
))
