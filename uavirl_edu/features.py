"""The five features of section 3.1, computed by the feature model the config names.

A state is (cell, hops used, power index of the last action). Because the world is small and
deterministic between UE moves, the features of every state are precomputed once into
:class:`FeatureTable`; the environment, the expert and the learners all read that table.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import models
from .models import FEATURE_NAMES, N_FEATURES, FeatureTable
from .world import World

__all__ = ["FEATURE_NAMES", "N_FEATURES", "FeatureTable", "feature_table", "check_weights"]


def check_weights(weights: ArrayLike) -> NDArray[np.float64]:
    """Reward weights w of eq. (12) as a float array; ValueError unless 5 finite numbers."""
    w = np.asarray(weights, dtype=float)
    if w.shape != (N_FEATURES,) or not np.all(np.isfinite(w)):
        raise ValueError(f"weights = {weights!r} is invalid: expected {N_FEATURES} finite "
                         "numbers, one per feature")
    return w


def feature_table(world: World) -> FeatureTable:
    """Eq. (11) for every (cell, hops, power) of ``world``, by ``world.config.feature_model``.

    ``"paper"`` (:class:`~uavirl_edu.models.PaperFeatures`) gives the five features of
    section 3.1 in [0, 1], bounds derived from the world; ``"reference-code"``
    (:class:`~uavirl_edu.models.ReferenceCodeFeatures`) the authors' code's features, the same
    for every hop count. With UE mobility the environment rebuilds this table after every UE
    move, so the bounds always come from the current layout.
    """
    model = models.feature_model(world.config.feature_model)
    return model.table(world.config, world.hop_distance_to_destination, world.tables)
