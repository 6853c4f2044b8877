"""Training callbacks: a learner reports its returns every N episodes (the live training view).

A learner's ``fit(..., callback=f, callback_every=n)`` calls ``f(episodes_done, returns)``
after every ``n`` training episodes and after the last one, with ``returns`` a copy of the
accumulated reward of each episode so far (the prefix of ``episode_returns_``).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from .constraints import ConstraintLike, Interval, Predicate, validate_params

__all__ = ["TrainingCallback", "CALLBACK_CONSTRAINTS", "check_callback", "callback_points"]

TrainingCallback = Callable[[int, NDArray[np.float64]], None]
"""``callback(episodes_done, returns_so_far)``."""

CALLBACK_CONSTRAINTS: dict[str, ConstraintLike] = {
    "callback_every": Interval(int, 1, None, closed="left"),
    "callback": [None, Predicate(callable, "a function callback(episodes_done, returns_so_far)")],
}
"""What ``fit(..., callback=f, callback_every=n)`` accepts."""


def check_callback(callback: object, callback_every: object) -> None:
    """ValueError unless ``callback_every`` is an integer >= 1 and ``callback`` None or a
    function (:data:`CALLBACK_CONSTRAINTS`)."""
    validate_params({"callback_every": callback_every, "callback": callback},
                    CALLBACK_CONSTRAINTS)


def callback_points(n_episodes: int, callback: TrainingCallback | None,
                    callback_every: object) -> frozenset[int]:
    """Validate ``callback`` and ``callback_every`` (:func:`check_callback`); the episode
    counts after which the callback is called: every ``callback_every`` episodes and the last
    (none without one)."""
    check_callback(callback, callback_every)
    if callback is None:
        return frozenset()
    return frozenset([*range(int(callback_every), n_episodes + 1, int(callback_every)),
                      n_episodes])
