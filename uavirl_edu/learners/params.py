"""Parameter checks shared by the policy learners of section 3 (Algorithms 2 and 3).

Each check raises ``ValueError("<name> = <value> is invalid: expected ...")``; booleans are
never numbers here (``True`` is an ``int`` to Python, but never a rate or a count).
:func:`check_run_weights` checks the (R, 5) reward weights and R seeds of a batched
``fit_runs``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, DTypeLike, NDArray

from .._internal.checks import is_integer, is_number
from ..sim.models import N_FEATURES
from ..sim.features import check_weights

__all__ = ["TRUNCATIONS", "check_int", "check_unit", "check_learning_rate", "check_choice",
           "check_eval_every", "check_hidden_sizes", "check_fraction", "check_run_weights",
           "check_obs"]

TRUNCATIONS = ("bootstrap", "terminal")
"""TD targets of a step that cuts an episode short of the destination: eq. (26) as written
(``Q+ = R + gamma max Q``) or ``Q+ = R``."""


def check_int(name: str, value: object, minimum: int) -> None:
    """An integer ``>= minimum``."""
    if not (is_integer(value) and value >= minimum):
        raise ValueError(f"{name} = {value!r} is invalid: expected an integer >= {minimum}")


def check_unit(name: str, value: object) -> None:
    """A number in [0, 1] (a discount, an exploration rate)."""
    if not (is_number(value) and 0.0 <= value <= 1.0):
        raise ValueError(f"{name} = {value!r} is invalid: expected a number in [0, 1]")


def check_learning_rate(value: object) -> None:
    """The step size of eq. (28) or Adam's: a finite number > 0."""
    if not (is_number(value) and np.isfinite(value) and value > 0):
        raise ValueError(f"learning_rate = {value!r} is invalid: expected a finite number > 0")


def check_choice(name: str, value: object, choices: Sequence[str]) -> None:
    """One of ``choices``."""
    if not (isinstance(value, str) and value in choices):
        raise ValueError(f"{name} = {value!r} is invalid: expected one of {list(choices)}")


def check_eval_every(value: object) -> None:
    """None (keep the last episode's model) or an integer k >= 1 (fly every k episodes)."""
    if value is not None and not (is_integer(value) and value >= 1):
        raise ValueError(f"eval_every = {value!r} is invalid: expected None or an integer >= 1")


def check_hidden_sizes(sizes: object) -> None:
    """The hidden layer widths of the Q-network of Fig. 4: a non-empty tuple of integers > 0."""
    if not (isinstance(sizes, tuple) and sizes and all(
            isinstance(s, int) and not isinstance(s, bool) and s > 0 for s in sizes)):
        raise ValueError(f"hidden_sizes = {sizes!r} is invalid: expected a non-empty "
                         "tuple of positive integers")


def check_fraction(fraction: object) -> None:
    """``exploration_fraction``: None (Algorithm 3's schedule) or a number in (0, 1]."""
    if fraction is not None and not (is_number(fraction) and 0.0 < fraction <= 1.0):
        raise ValueError(f"exploration_fraction = {fraction!r} is invalid: expected None "
                         "(Algorithm 3's schedule) or a number in (0, 1]")


def check_run_weights(weights: ArrayLike, random_states: Sequence[Any]
                      ) -> tuple[NDArray[np.float64], list[Any]]:
    """The (R, 5) reward weights of R runs, one row per seed of ``random_states``, each row
    checked by :func:`~uavirl_edu.sim.features.check_weights`; and the seeds as a list."""
    seeds = list(random_states)
    w = np.asarray(weights, dtype=float)
    if not seeds or w.shape != (len(seeds), N_FEATURES):
        raise ValueError(f"weights of shape {w.shape} is invalid with {len(seeds)} "
                         f"random_states: expected ({len(seeds)}, {N_FEATURES}) weights, one "
                         "row per run, and at least one run")
    return np.stack([check_weights(row) for row in w]), seeds


def check_obs(obs: ArrayLike, n_features: int, dtype: DTypeLike = float,
              what: str = "features") -> NDArray[Any]:
    """One observation, shape (n_features,), or many, (n, n_features), of finite numbers, as
    an array of ``dtype``: the features phi(s) of eq. (11), or ``what`` the learner reads (one
    of :data:`~uavirl_edu.sim.observations.OBSERVATIONS`)."""
    x = np.asarray(obs, dtype=dtype)
    noun = "features" if what == "features" else f"{what!r} observations"
    if x.ndim not in (1, 2) or x.shape[-1] != n_features:
        raise ValueError(f"obs of shape {x.shape} is invalid: expected ({n_features},) or "
                         f"(n, {n_features}) {noun}")
    if not np.isfinite(x).all():
        raise ValueError(f"obs is invalid: expected finite {noun}, got NaN or inf")
    return x
