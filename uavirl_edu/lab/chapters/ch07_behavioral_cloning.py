"""Chapter 7's exercises: behavioural cloning with a Gini decision tree (section 3.5,
eqs. (30)-(31)).

Exercises: the BC training set (features -> action label) of one demonstration, the Gini
impurity of a node's labels, and the start cells from which the cloned policy reaches the
destination, most of them starts the expert never flew from. The references are computed by
:mod:`uavirl_edu.bc`, by scikit-learn's tree (the one ``BehavioralCloning`` fits) and by
:func:`uavirl_edu.sim.trajectories.rollout`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from sklearn.tree import DecisionTreeClassifier

from ...bc import demonstration_dataset
from ...sim.trajectories import Trajectory, rollout
from ..checker import Exercise, close, pair, register, same_list

__all__ = ["bc_arrivals", "root_gini"]


# -- exercise 1: the BC training set of one demonstration (eq. (30)) ------------------------
def _dataset(trajectory: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    return demonstration_dataset([trajectory])


register(Exercise(
    key="07-bc-dataset",
    title="the (phi(s_t), a_t) pairs of one demonstration, eq. (30), as BC's training set",
    reference=_dataset,
    inputs=("trajectory",),
    compare=pair("X", "y"),
    hint="a trajectory of T moves has T + 1 observations and T actions: which state was each "
         "action chosen in, and which state has no action at all? (X has one row per action)",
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
    hidden_cases=[([13, 13, 20, 20],), ([1, 2, 3, 4, 5],)],
    compare=close(rtol=1e-9, atol=1e-12),
    hint="the fractions p_k come from counting how often each distinct label occurs; a pure "
         "node has impurity 0 and two equally frequent classes give 1/2",
))


# -- exercise 3: the starts from which BC arrives -----------------------------------------
def bc_arrivals(*, env: Any, policy: Any) -> list[int]:
    """The start cells, in increasing order, from which ``policy`` flown greedily in ``env``
    (:func:`~uavirl_edu.sim.trajectories.rollout`) reaches the destination; the destination
    itself is not a start."""
    return [cell for cell in range(env.config.n_cells)
            if cell != env.config.destination_cell
            and rollout(env, policy, start_cell=cell).terminal]


register(Exercise(
    key="07-bc-arrivals",
    title="the start cells from which the cloned policy reaches the destination",
    reference=bc_arrivals,
    inputs=("env", "policy"),
    compare=same_list("the list of the starts from which the clone arrives"),
    hint="fly the cloned policy from every start cell but the destination, with the rollout "
         "that flew the expert's own path in part 1, and keep the starts whose flight ends by "
         "arriving rather than at "
         "the hop limit; return them as a sorted list of ints",
))
