"""Training callbacks: a learner reports its returns every N episodes (the live training view).

A learner's ``fit(..., callback=f, callback_every=n)`` calls ``f(episodes_done, returns)``
after every ``n`` training episodes and after the last one, with ``returns`` a copy of the
accumulated reward of each episode so far (the prefix of ``episode_returns_``).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

__all__ = ["TrainingCallback", "callback_points"]

TrainingCallback = Callable[[int, NDArray[np.float64]], None]
"""``callback(episodes_done, returns_so_far)``."""


def callback_points(n_episodes: int, callback: TrainingCallback | None,
                    callback_every: object) -> frozenset[int]:
    """Validate ``callback`` and ``callback_every``; the episode counts after which the
    callback is called: every ``callback_every`` episodes and the last (none without one)."""
    if isinstance(callback_every, bool) or not isinstance(callback_every, (int, np.integer)) \
            or callback_every < 1:
        raise ValueError(f"callback_every = {callback_every!r} is invalid: expected an "
                         "integer >= 1")
    if callback is None:
        return frozenset()
    if not callable(callback):
        raise ValueError(f"callback = {callback!r} is invalid: expected None or a function "
                         "callback(episodes_done, returns_so_far)")
    return frozenset([*range(int(callback_every), n_episodes + 1, int(callback_every)),
                      n_episodes])
