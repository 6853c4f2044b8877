"""The paper's model: the radio tables of eqs. (1)-(9) and the features of section 3.1.

The radio model computes with the pure functions of :mod:`uavirl_edu.sim.channel`; the feature
model scales each of the five features of eq. (11) to [0, 1] with bounds taken from the world.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import channel
from ..config import SimConfig
from .base import FEATURE_NAMES, FeatureTable, RadioGeometry, RadioTables

__all__ = ["PaperRadio", "PaperFeatures", "DEFAULT_EXPERT_WEIGHTS"]

DEFAULT_EXPERT_WEIGHTS: tuple[float, ...] = (-0.1, -0.1, 0.5, 0.2, -0.6)
"""Reward weights of the default expert, for (distance, hops, success, throughput,
interference); ``||w||_2 = 0.82 <= 1`` as section 3.1 asks.

Why these values (checked by ``tests/test_expert.py``, shown in notebook 03):

- *power*: phi_4 grows like ``log P`` (eq. (6) at high SNR) while phi_5 grows like ``P * n_c``,
  ``n_c`` the UEs of the neighbour cells (eq. (7)). The power only affects the reward of the
  step it is used in, so the expert picks ``argmax_P 0.2 phi_4 - 0.6 phi_5`` in each cell,
  which is about ``P* = 1350 mW / n_c``: 200 mW over the sparsest neighbourhoods (n_c <= 6),
  the minimum 50 mW over the densest (n_c >= 24), 80-170 mW in between;
- *path*: the success weight pays on arrival and the small distance and hop weights make
  wandering unprofitable, so the expert reaches the destination from every state that can
  still reach it. Because sparse cells let it transmit loudly, it takes one extra hop
  (0-1-2-3-9-14-19-24, 7 moves) around the two dense cells 8 and 13 (14 neighbour UEs each)
  of the best 6-move path: a cheap detour. A two-hop detour is not worth it, and with
  hop weight -0.2 the expert keeps to the 6-move path at lower power.
"""

_LINK_FIELDS = ("powers_mw", "altitude_m", "antenna_gain", "frequency_hz")


def _min_max(values: NDArray[np.float64]) -> NDArray[np.float64]:
    """Scale to [0, 1] by the array's own range (all zeros when the range is empty)."""
    lo, hi = float(values.min()), float(values.max())
    if hi <= lo:
        return np.zeros_like(values)
    return (values - lo) / (hi - lo)


class PaperRadio:
    """Eqs. (1)-(9): the LoS/NLoS path loss of eq. (4) (or eq. (1) alone under
    ``channel="los"``), SNR and throughput to the BS below (eqs. (5)-(6)), interference at
    the neighbour BSs (eq. (7)) and the rate their UEs lose (eqs. (8)-(9))."""

    name = "paper"
    table_fields = {
        "snr_db": (*_LINK_FIELDS, "noise_dbm", "n_resource_blocks"),
        "throughput_bps": (*_LINK_FIELDS, "noise_dbm", "n_resource_blocks", "rb_bandwidth_hz"),
        "interference_mw": (*_LINK_FIELDS, "cell_radius_m", "n_resource_blocks",
                            "rbs_shared_per_ue"),
        "rate_loss_bps": (*_LINK_FIELDS, "noise_dbm", "cell_radius_m", "n_resource_blocks",
                          "rbs_shared_per_ue", "ue_power_mw", "rb_bandwidth_hz"),
    }

    def link_gain(self, config: SimConfig, horizontal_m: ArrayLike) -> NDArray[np.float64]:
        """Eq. (4) and section 2.1: ``G 10^(-PL / 10)`` at the UAV's altitude."""
        return self._gain(config, config.altitude_m, horizontal_m, config.antenna_gain)

    @staticmethod
    def _gain(config: SimConfig, height_m: float, horizontal_m: ArrayLike,
              antenna_gain: float) -> NDArray[np.float64]:
        env = config.environment
        return channel.channel_gain(
            channel.path_loss_db(height_m, np.asarray(horizontal_m, dtype=float),
                                 config.frequency_hz, env.c1, env.c2, env.eta_los_db,
                                 env.eta_nlos_db, config.channel),
            antenna_gain)

    def tables(self, geometry: RadioGeometry, config: SimConfig) -> RadioTables:
        """Eqs. (5)-(9): SNR and throughput to the BS below, interference at the neighbour
        BSs and the rate their UEs lose (a UE's own link: eq. (4) at height 0, gain 1)."""
        powers = np.asarray(config.powers_mw)
        serving_gain = geometry.serving_link_gain.copy()
        snr = channel.snr_per_rb(powers[None, :], serving_gain[:, None], config.noise_dbm,
                                 config.n_resource_blocks)
        throughput = channel.throughput_bps(snr, config.rb_bandwidth_hz, config.n_resource_blocks)
        ue_cells = geometry.ue_cells
        pairs = geometry.neighbour_ue_pairs()
        # interference of a UAV above pairs.cell on the uplink of UE pairs.ue: [pair, power]
        per_pair = channel.interference_per_ue_mw(powers[None, :], pairs.gain[:, None],
                                                  config.n_resource_blocks,
                                                  config.rbs_shared_per_ue)
        ue_distance = np.linalg.norm(geometry.ue_positions_m - geometry.centres_m[ue_cells],
                                     axis=1)
        ue_gain = self._gain(config, 0.0, np.maximum(ue_distance, 1.0), 1.0)
        rate_loss = channel.ue_rate_loss_bps(config.ue_power_mw, ue_gain[pairs.ue][:, None],
                                             per_pair, config.noise_dbm,
                                             config.rb_bandwidth_hz * config.rbs_shared_per_ue)
        return RadioTables(
            serving_gain=serving_gain,
            snr_db=10.0 * np.log10(snr),
            throughput_bps=throughput,
            interference_mw=pairs.sum_by_cell(per_pair, geometry.n_cells),
            rate_loss_bps=pairs.sum_by_cell(rate_loss, geometry.n_cells),
            neighbour_ue_counts=geometry.neighbour_ue_counts(),
            meets_threshold=throughput >= config.throughput_threshold_bps,
        )


class PaperFeatures:
    """Eq. (11) with every feature in [0, 1], bounds derived from the world (section 3.1):

    - phi_1: hop distance to the destination / the largest hop distance on the grid;
    - phi_2: hops used / hop limit;
    - phi_3: 1 in the destination cell, else 0;
    - phi_4: UAV throughput (eq. (6)), min-max scaled over all cells and powers;
    - phi_5: interference on neighbour UEs (eq. (7)), min-max scaled over all cells and powers.
    """

    name = "paper"
    expert_weights = DEFAULT_EXPERT_WEIGHTS

    def table(self, config: SimConfig, hop_distance: NDArray[np.int64],
              radio: RadioTables) -> FeatureTable:
        """The features of every (cell, hops, power)."""
        n_cells, n_hops, n_powers = config.n_cells, config.hop_limit + 1, config.n_powers
        hop_dist = hop_distance.astype(float)
        reachable = hop_dist >= 0
        max_dist = hop_dist[reachable].max() if reachable.any() else 1.0
        distance = np.where(reachable, hop_dist / max(max_dist, 1.0), 1.0)
        success = (np.arange(n_cells) == config.destination_cell).astype(float)
        throughput = _min_max(radio.throughput_bps)
        interference = _min_max(radio.interference_mw)
        values = np.empty((n_cells, n_hops, n_powers, len(FEATURE_NAMES)))
        values[..., 0] = distance[:, None, None]
        values[..., 1] = (np.arange(n_hops) / config.hop_limit)[None, :, None]
        values[..., 2] = success[:, None, None]
        values[..., 3] = throughput[:, None, :]
        values[..., 4] = interference[:, None, :]
        return FeatureTable(values)
