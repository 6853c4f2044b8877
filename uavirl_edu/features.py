"""The five features of section 3.1, each normalised to [0, 1] with bounds taken from the world.

A state is (cell, hops used, power index of the last action). Because the world is small and
deterministic between UE moves, the features of every state are precomputed once into
:class:`FeatureTable`; the environment, the expert and the learners all read that table.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import reference_code
from .world import World

__all__ = ["FEATURE_NAMES", "N_FEATURES", "FeatureTable", "feature_table", "check_weights"]

FEATURE_NAMES = ("distance", "hops", "success", "throughput", "interference")
"""phi_1..phi_5 of eq. (11): distance to destination, hop count, success, throughput,
interference."""
N_FEATURES = len(FEATURE_NAMES)


def check_weights(weights: ArrayLike) -> NDArray[np.float64]:
    """Reward weights w of eq. (12) as a float array; ValueError unless 5 finite numbers."""
    w = np.asarray(weights, dtype=float)
    if w.shape != (N_FEATURES,) or not np.all(np.isfinite(w)):
        raise ValueError(f"weights = {weights!r} is invalid: expected {N_FEATURES} finite "
                         "numbers, one per feature")
    return w


def _min_max(values: NDArray[np.float64]) -> NDArray[np.float64]:
    """Scale to [0, 1] by the array's own range (all zeros when the range is empty)."""
    lo, hi = float(values.min()), float(values.max())
    if hi <= lo:
        return np.zeros_like(values)
    return (values - lo) / (hi - lo)


@dataclass(frozen=True)
class FeatureTable:
    """``values[cell, hops, power_index]`` is phi(s) of eq. (11), float64 within
    [``low``, ``high``] feature by feature ([0, 1] for the paper's features)."""

    values: NDArray[np.float64]
    names: tuple[str, ...] = FEATURE_NAMES
    low: tuple[float, ...] = (0.0,) * N_FEATURES
    high: tuple[float, ...] = (1.0,) * N_FEATURES

    def __call__(self, cell: int, hops: int, power_index: int) -> NDArray[np.float64]:
        return self.values[cell, hops, power_index]


def feature_table(world: World) -> FeatureTable:
    """Eq. (11) for every (cell, hops, power) of ``world``; bounds derived from the world.

    - phi_1: hop distance to the destination / the largest hop distance on the grid;
    - phi_2: hops used / hop limit;
    - phi_3: 1 in the destination cell, else 0;
    - phi_4: UAV throughput (eq. (6)), min-max scaled over all cells and powers;
    - phi_5: interference on neighbour UEs (eq. (7)), min-max scaled over all cells and powers.

    With UE mobility the environment rebuilds this table after every UE move, so the bounds
    always come from the current layout.

    ``config.feature_model = "reference-code"`` gives the authors' code's features instead
    (:func:`uavirl_edu.reference_code.feature_values`, the same for every hop count).
    """
    cfg = world.config
    if cfg.feature_model == "reference-code":
        t = world.tables
        per_state = reference_code.feature_values(
            world.hop_distance_to_destination, cfg.destination_cell, t.neighbour_ue_counts,
            t.throughput_bps, t.interference_mw)
        values = np.repeat(per_state[:, None], cfg.hop_limit + 1, axis=1)
        return FeatureTable(values, reference_code.FEATURE_NAMES, reference_code.FEATURE_LOW,
                            reference_code.FEATURE_HIGH)
    n_cells, n_hops, n_powers = cfg.n_cells, cfg.hop_limit + 1, cfg.n_powers
    hop_dist = world.hop_distance_to_destination.astype(float)
    reachable = hop_dist >= 0
    max_dist = hop_dist[reachable].max() if reachable.any() else 1.0
    distance = np.where(reachable, hop_dist / max(max_dist, 1.0), 1.0)
    success = (np.arange(n_cells) == cfg.destination_cell).astype(float)
    throughput = _min_max(world.tables.throughput_bps)
    interference = _min_max(world.tables.interference_mw)
    values = np.empty((n_cells, n_hops, n_powers, len(FEATURE_NAMES)))
    values[..., 0] = distance[:, None, None]
    values[..., 1] = (np.arange(n_hops) / cfg.hop_limit)[None, :, None]
    values[..., 2] = success[:, None, None]
    values[..., 3] = throughput[:, None, :]
    values[..., 4] = interference[:, None, :]
    return FeatureTable(values)
