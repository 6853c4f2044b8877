"""Behavioural cloning (paper section 3.5): a gini decision tree from features to actions.

The expert's demonstrations (eq. (30)) become a multi-class classification dataset: each step
``t`` of a trajectory gives one sample ``(phi(s_t), a_t)``. A
``sklearn.tree.DecisionTreeClassifier(criterion="gini")`` fitted on it is the policy
``pi_BC`` of eq. (31). It mimics the expert blindly: where the UAV meets a state the expert
never showed it, the tree answers with whatever leaf that feature vector falls into; nothing
here corrects or patches that answer, which is exactly the weakness section 4 measures.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator
from sklearn.model_selection import train_test_split
from sklearn.tree import DecisionTreeClassifier
from sklearn.utils.validation import check_is_fitted

from ._internal.constraints import ConstraintLike, Interval, ValidatedParams
from .sim.trajectories import Trajectory

__all__ = ["demonstration_dataset", "BehavioralCloning", "accuracy_by_depth"]


def demonstration_dataset(trajectories: Sequence[Trajectory]
                          ) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Every step t of every trajectory as a pair ``(phi(s_t), a_t)``: ``X`` (n, 5), ``y`` (n,)."""
    trajs = list(trajectories)
    if not trajs or not all(isinstance(t, Trajectory) for t in trajs):
        raise ValueError(f"trajectories = {trajectories!r} is invalid: expected a non-empty "
                         "sequence of Trajectory objects")
    if sum(len(t) for t in trajs) < 2:
        raise ValueError("trajectories hold fewer than 2 steps in all: expected at least 2 "
                         "(state, action) pairs to split into a training and a test set")
    x = np.concatenate([t.obs[:-1] for t in trajs])
    y = np.concatenate([t.acts for t in trajs])
    return x, y


def _split_seed(random_state: int | np.random.Generator | None) -> int:
    """One integer seed for scikit-learn, drawn from ``random_state``."""
    return int(np.random.default_rng(random_state).integers(2**31 - 1))


class BehavioralCloning(ValidatedParams, BaseEstimator):
    """Behavioural cloning with a gini decision tree (section 3.5), scikit-learn style.

    Parameters
    ----------
    max_depth : the tree's maximum depth (None: grow until the leaves are pure).
    test_size : fraction of the (state, action) pairs held out to measure the accuracy.
    random_state : seed of the train/test split and of the tree's tie-breaking.

    Attributes
    ----------
    tree_ : the fitted ``DecisionTreeClassifier`` (trained on the training split).
    accuracy_ : its accuracy on the held-out split (the paper reports 89.08 %).
    depth_, n_leaves_ : read from the fitted tree (the paper: depth 5, 7 leaves).
    n_samples_ : the number of (state, action) pairs, before the split.
    test_mask_ : bool (n_samples_,), True for the pairs held out (in
        :func:`demonstration_dataset` order).
    episode_returns_ : empty array (BC runs no training episodes).
    """

    _parameter_constraints: ClassVar[Mapping[str, ConstraintLike]] = {
        "max_depth": [None, Interval(int, 1, None, closed="left")],
        "test_size": Interval(float, 0, 1, closed="neither", description="a fraction in (0, 1)"),
    }

    def __init__(self, max_depth: int | None = None, test_size: float = 0.2,
                 random_state: int | np.random.Generator | None = None) -> None:
        self.max_depth = max_depth
        self.test_size = test_size
        self.random_state = random_state

    def fit(self, trajectories: Sequence[Trajectory]) -> "BehavioralCloning":
        """Fit the tree on a seeded training split of the demonstrations' (phi(s), a) pairs."""
        self._validate_params()
        x, y = demonstration_dataset(trajectories)
        seed = _split_seed(self.random_state)
        train, test = train_test_split(np.arange(len(y)), test_size=self.test_size,
                                       random_state=seed)
        if len(test) == 0 or len(train) == 0:
            raise ValueError(f"test_size = {self.test_size!r} leaves an empty split of "
                             f"{len(y)} samples: expected both splits non-empty")
        tree = DecisionTreeClassifier(criterion="gini", max_depth=self.max_depth,
                                      random_state=seed).fit(x[train], y[train])
        self.tree_ = tree
        self.accuracy_ = float(tree.score(x[test], y[test]))
        self.test_mask_ = np.isin(np.arange(len(y)), test)
        self.depth_ = int(tree.get_depth())
        self.n_leaves_ = int(tree.get_n_leaves())
        self.n_samples_ = int(len(y))
        self.episode_returns_ = np.zeros(0)
        return self

    def predict(self, obs: ArrayLike) -> NDArray[np.int64]:
        """The tree's action for each row of ``obs`` (n, 5)."""
        check_is_fitted(self, "tree_")
        return self.tree_.predict(np.atleast_2d(np.asarray(obs, dtype=float))).astype(np.int64)

    def act(self, obs: ArrayLike, info: dict[str, Any] | None = None) -> int:
        """``pi_BC`` of eq. (31): the action of the leaf ``phi(s)`` falls into; reads only obs."""
        return int(self.predict(obs)[0])


def accuracy_by_depth(trajectories: Sequence[Trajectory], depths: Sequence[int | None], *,
                      test_size: float = 0.2,
                      random_state: int | np.random.Generator | None = None
                      ) -> NDArray[np.float64]:
    """Held-out accuracy of a :class:`BehavioralCloning` tree for each ``max_depth``.

    Every depth uses the same split, so the curve shows the depth's effect alone: an integer
    ``random_state`` is passed to every tree as it is (the accuracies equal those of
    ``BehavioralCloning(max_depth=d, random_state=random_state)``); from a Generator or None one
    integer seed is drawn first.
    """
    seed = (int(random_state) if isinstance(random_state, (int, np.integer))
            else _split_seed(random_state))
    return np.array([BehavioralCloning(max_depth=d, test_size=test_size, random_state=seed)
                     .fit(trajectories).accuracy_ for d in depths])
