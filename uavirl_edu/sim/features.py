"""The five features of section 3.1, computed by the feature model the config names.

A state is (cell, hops used, power index of the last action). Because the world is small and
deterministic between UE moves, the features of every state are precomputed once into
:class:`FeatureTable`; the environment, the expert and the learners all read that table.
"""

from __future__ import annotations

from numbers import Real

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import models
from .models import N_FEATURES, FeatureTable
from .world import World

__all__ = ["feature_table", "check_weights"]


def check_weights(weights: ArrayLike) -> NDArray[np.float64]:
    """Reward weights w of eq. (12) as a float array; ValueError unless 5 finite real numbers
    (not strings, booleans or complex numbers) whose absolute values have a finite sum, so
    that ``w . phi`` is finite for every phi in [0, 1]^5."""
    w = np.full(N_FEATURES, np.nan)  # refused unless replaced below
    try:
        raw = np.asarray(weights)
    except (TypeError, ValueError):  # e.g. a ragged list
        raw = np.asarray(None, dtype=object)
    if raw.shape == (N_FEATURES,) and (raw.dtype.kind in "iuf" or (raw.dtype.kind == "O" and all(
            isinstance(x, Real) and not isinstance(x, (bool, np.bool_)) for x in raw))):
        try:
            w = raw.astype(float)
        except OverflowError:  # an integer beyond float
            pass
    with np.errstate(over="ignore"):
        total = np.abs(w).sum()
    if not np.isfinite(total):  # also when an entry is nan or inf
        raise ValueError(f"weights = {weights!r} is invalid: expected {N_FEATURES} finite "
                         "numbers, one per feature (real numbers, not strings or booleans, "
                         "whose absolute values sum to a finite number)")
    return w


def feature_table(world: World) -> FeatureTable:
    """Eq. (11) for every (cell, hops, power) of ``world``, by ``world.config.feature_model``.

    ``"paper"`` (:class:`~uavirl_edu.sim.models.PaperFeatures`) gives the five features of
    section 3.1 in [0, 1], bounds derived from the world; ``"reference-code"``
    (:class:`~uavirl_edu.sim.models.ReferenceCodeFeatures`) the authors' code's features, the same
    for every hop count. With UE mobility the environment rebuilds this table after every UE
    move, so the bounds always come from the current layout.
    """
    model = models.feature_model(world.config.feature_model)
    return model.table(world.config, world.hop_distance_to_destination, world.tables)
