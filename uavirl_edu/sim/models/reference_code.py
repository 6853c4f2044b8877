"""The authors' public code's model: its channel and its five features.

The authors' simulator does not implement the paper's equations exactly. This module holds
what their code computes, as pure vectorised functions, so that the ``"reference-code"``
model preset (``SimConfig.from_model_preset("reference-code")``) reproduces the numbers the
code stored, e.g. the feature expectation of their human demonstration. The preset sets
``radio_model="reference-code"`` (:class:`ReferenceCodeRadio`, the radio tables of
:class:`~uavirl_edu.sim.world.World`), ``feature_model="reference-code"``
(:class:`ReferenceCodeFeatures`, :func:`~uavirl_edu.sim.features.feature_table`) and the code's
powers; either model can also be switched alone, to see what each difference does.

- Channel: ``|h|^2 = 2 G^2 / d^4`` with ``G`` the UAV antenna gain (100) and ``d`` the 3-D
  distance in metres; no LoS/NLoS mix, no noise, no resource blocks.
- Throughput to the serving BS (straight below, ``d = H = 50 m``): ``T = log2(1 + P_mW |h|^2)``,
  a spectral efficiency (bit/s/Hz): the code has no bandwidth term. It depends on power only.
- Interference: the sum over every UE served by (nearest to) a BS adjacent to the UAV's cell
  of ``P_mW |h(UAV, UE)|^2``, at the UE's own position (the paper's eq. (7) puts it at the
  neighbour BS instead).
- Features of the state reached (cell ``c``, power ``P``), in the code's order: see
  :func:`feature_values`. Unlike the paper's they are squared and the success feature is 5.
- Discounts: feature expectations with ``FEATURE_GAMMA = 0.999``, Q-learning targets with
  ``TD_GAMMA = 0.9``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..config import REFERENCE_CODE_POWERS_MW, SimConfig
from .base import FeatureTable, RadioGeometry, RadioTables

__all__ = ["POWERS_MW", "SUCCESS_VALUE", "FEATURE_GAMMA", "TD_GAMMA", "FEATURE_NAMES",
           "FEATURE_LOW", "FEATURE_HIGH", "DEMO_CELLS", "DEMO_POWERS_MW", "DEMO_MU",
           "REFERENCE_CODE_EXPERT_WEIGHTS",
           "channel_gain", "throughput", "interference_mw", "interference_bounds",
           "feature_values", "demonstration_actions", "ReferenceCodeRadio",
           "ReferenceCodeFeatures"]

POWERS_MW = REFERENCE_CODE_POWERS_MW
"""The code's six UAV transmit powers (mW). The demonstration uses 150 and 200 mW, which the
evenly spaced paper default (50, 80, ..., 200) lacks; the stored feature expectation is
reproduced with this set (its ends 50 and 200 mW fix the interference and throughput scales)."""
SUCCESS_VALUE = 5.0
"""The code's success feature in the destination cell (the paper's is 1)."""
FEATURE_GAMMA = 0.999
"""The code's discount of the feature expectation mu (eq. (15)): use it in
``ApprenticeshipLearning(gamma=FEATURE_GAMMA)``."""
TD_GAMMA = 0.9
"""The code's discount of the Q-learning / DQN targets (eq. (26)): the learners' ``gamma``."""
FEATURE_NAMES = ("distance", "success", "neighbour_ues", "throughput", "interference")
"""The code's five features, in its order (no hop-count feature; a UE-density one instead)."""
FEATURE_LOW = (0.0, 0.0, 0.0, 0.0, 0.0)
FEATURE_HIGH = (1.0, SUCCESS_VALUE, 1.0, 1.0, 1.0)
"""Bounds of each feature by construction (the observation space of the environment)."""

DEMO_CELLS = (0, 1, 2, 3, 9, 14, 19, 24)
DEMO_POWERS_MW = (150.0, 150.0, 150.0, 150.0, 200.0, 150.0, 200.0)
"""The authors' stored human demonstration: the cells flown and the power of each move."""
DEMO_MU = (1.969558, 4.970075, 0.290486, 5.123328, 0.312990)
"""Its feature expectation as the code stored it (6 decimals), with :data:`FEATURE_GAMMA`."""

REFERENCE_CODE_EXPERT_WEIGHTS: tuple[float, ...] = (-0.1, 0.5, -0.1, 0.2, -0.6)
"""The default expert's weights for the authors' code's features (distance, success,
neighbour_ues, throughput, interference; :data:`FEATURE_NAMES`): the paper's default weights
(:data:`~uavirl_edu.sim.models.paper.DEFAULT_EXPERT_WEIGHTS`) placed by feature name, the code's
UE-density feature (which the paper lacks) taking the hop count's -0.1."""


FloatArray = NDArray[np.float64]


def channel_gain(distance_m: ArrayLike, antenna_gain: float = 100.0) -> FloatArray:
    """The code's channel power gain ``|h|^2 = 2 G^2 / d^4`` at 3-D distance ``distance_m``."""
    d = np.asarray(distance_m, dtype=float)
    return 2.0 * antenna_gain ** 2 / d ** 4


def throughput(power_mw: ArrayLike, gain: ArrayLike) -> FloatArray:
    """The code's throughput ``log2(1 + P_mW |h|^2)`` (bit/s/Hz; no noise, no bandwidth)."""
    return np.log2(1.0 + np.asarray(power_mw, dtype=float) * np.asarray(gain, dtype=float))


def interference_mw(power_mw: ArrayLike, gain_to_ues: ArrayLike,
                    on_neighbour: ArrayLike) -> FloatArray:
    """The code's interference ``sum_u P_mW |h(UAV, u)|^2`` over the neighbour-cell UEs ``u``.

    ``gain_to_ues[c, u]`` is the gain from a UAV above cell ``c`` to UE ``u``;
    ``on_neighbour[c, u]`` is True when ``u``'s nearest BS is adjacent to ``c``. Returns
    ``[cell, power]``.
    """
    gains = np.where(np.asarray(on_neighbour, dtype=bool), np.asarray(gain_to_ues, float), 0.0)
    return gains.sum(axis=1)[:, None] * np.asarray(power_mw, dtype=float)[None, :]


def interference_bounds(neighbour_ue_counts: ArrayLike,
                        interference: ArrayLike) -> tuple[float, float]:
    """The code's ``(I_min, I_max)``: the interference above the cell with the fewest
    neighbour UEs at the lowest power, and above the one with the most at the highest power."""
    counts = np.asarray(neighbour_ue_counts)
    table = np.asarray(interference, dtype=float)
    return float(table[counts.argmin(), 0]), float(table[counts.argmax(), -1])


def _scaled_squared(values: FloatArray, lo: float, hi: float) -> FloatArray:
    """``((values - lo) / (hi - lo))^2``, clipped to [0, 1] (all zeros when hi <= lo)."""
    if hi <= lo:
        return np.zeros_like(values, dtype=float)
    return np.clip((values - lo) / (hi - lo), 0.0, 1.0) ** 2


def feature_values(hop_distance: ArrayLike, destination_cell: int,
                   neighbour_ue_counts: ArrayLike, throughput_table: ArrayLike,
                   interference_table: ArrayLike) -> FloatArray:
    """The code's features of every state reached (cell, power): ``[cell, power, 5]``.

    1. ``(hop_distance(c, destination) / max hop distance)^2`` (the code: ``/ 6``);
    2. :data:`SUCCESS_VALUE` in the destination cell, else 0;
    3. ``((n(c) - n_min) / (n_max - n_min))^2``, ``n(c)`` the UEs of the neighbour cells of
       ``c`` (the code: ``n_min, n_max = 4, 29``);
    4. ``(T(c, P) / max T)^2`` (the code: ``T(P) / T(200 mW)``);
    5. ``((I(c, P) - I_min) / (I_max - I_min))^2`` with :func:`interference_bounds`.

    Every bound is derived from the tables passed in. Clipping to [0, 1] before squaring
    only acts when UEs have moved away from the layout the bounds came from.
    """
    hops = np.asarray(hop_distance, dtype=float)
    counts = np.asarray(neighbour_ue_counts, dtype=float)
    rate = np.asarray(throughput_table, dtype=float)
    interference = np.asarray(interference_table, dtype=float)
    n_cells, n_powers = rate.shape
    reachable = hops >= 0
    max_hops = hops[reachable].max() if reachable.any() else 0.0
    distance = np.where(reachable, _scaled_squared(hops, 0.0, max_hops), 1.0)
    success = np.where(np.arange(n_cells) == destination_cell, SUCCESS_VALUE, 0.0)
    density = _scaled_squared(counts, counts.min(), counts.max())
    values = np.empty((n_cells, n_powers, len(FEATURE_NAMES)))
    values[..., 0] = distance[:, None]
    values[..., 1] = success[:, None]
    values[..., 2] = density[:, None]
    values[..., 3] = _scaled_squared(rate, 0.0, rate.max())
    values[..., 4] = _scaled_squared(interference, *interference_bounds(counts, interference))
    return values


def demonstration_actions(neighbour_table: ArrayLike, powers_mw: Sequence[float],
                          cells: Sequence[int] = DEMO_CELLS,
                          demo_powers_mw: Sequence[float] = DEMO_POWERS_MW) -> list[int]:
    """The joint actions (``power_index * 6 + move``) that fly ``cells`` with ``demo_powers_mw``.

    ``neighbour_table`` is :attr:`HexGrid.neighbour_table <uavirl_edu.sim.world.HexGrid>` and
    ``powers_mw`` the config's power set. Raises ``ValueError`` when two consecutive cells are
    not adjacent or a power is not in the set (the paper's default set lacks 150 mW).
    """
    table = np.asarray(neighbour_table)
    powers = [float(p) for p in powers_mw]
    if len(demo_powers_mw) != len(cells) - 1:
        raise ValueError(f"demo_powers_mw has {len(demo_powers_mw)} powers: expected one per "
                         f"move, {len(cells) - 1}")
    actions = []
    for a, b, power in zip(cells[:-1], cells[1:], demo_powers_mw):
        moves = np.flatnonzero(table[a] == b)
        if moves.size == 0:
            raise ValueError(f"cells = {tuple(cells)!r} is invalid: {b} is not adjacent to {a}")
        if float(power) not in powers:
            raise ValueError(f"demo_powers_mw holds {power!r} mW: expected powers of the "
                             f"config's set {tuple(powers)}")
        actions.append(powers.index(float(power)) * table.shape[1] + int(moves[0]))
    return actions


class ReferenceCodeRadio:
    """The code's radio model: ``|h|^2`` of :func:`channel_gain`, throughput in bit/s/Hz
    (:func:`throughput`), SNR without noise, interference at the neighbour UEs themselves
    (:func:`interference_mw`); the code has no UE rates, so ``rate_loss_bps`` is 0."""

    name = "reference-code"
    table_fields = {
        "snr_db": ("powers_mw", "altitude_m", "antenna_gain"),
        "throughput_bps": ("powers_mw", "altitude_m", "antenna_gain"),
        "interference_mw": ("powers_mw", "altitude_m", "antenna_gain", "cell_radius_m"),
    }

    def link_gain(self, config: SimConfig, horizontal_m: ArrayLike) -> FloatArray:
        """``2 G^2 / d^4`` at the 3-D distance from the UAV to a BS ``horizontal_m`` away."""
        horizontal = np.asarray(horizontal_m, dtype=float)
        return channel_gain(np.hypot(config.altitude_m, horizontal), config.antenna_gain)

    def tables(self, geometry: RadioGeometry, config: SimConfig) -> RadioTables:
        """The code's throughput and interference of every (cell, power)."""
        powers = np.asarray(config.powers_mw)
        serving_gain = geometry.serving_link_gain.copy()
        rate = throughput(powers[None, :], serving_gain[:, None])
        pairs = geometry.neighbour_ue_pairs()
        horizontal = np.linalg.norm(geometry.centres_m[pairs.cell]
                                    - geometry.ue_positions_m[pairs.ue], axis=1)
        gain_to_ues = channel_gain(np.hypot(config.altitude_m, horizontal), config.antenna_gain)
        # interference_mw sums the gains of a [cell, ue] matrix and scales them by the power;
        # given the per-cell sums as a one-column matrix it only scales them
        summed_gain = pairs.sum_by_cell(gain_to_ues[:, None], geometry.n_cells)
        return RadioTables(
            serving_gain=serving_gain,
            snr_db=10.0 * np.log10(powers[None, :] * serving_gain[:, None]),
            throughput_bps=rate,
            interference_mw=interference_mw(powers, summed_gain,
                                            np.ones_like(summed_gain, bool)),
            rate_loss_bps=np.zeros_like(rate),
            neighbour_ue_counts=geometry.neighbour_ue_counts(),
            meets_threshold=rate >= config.throughput_threshold_bps,
        )


class ReferenceCodeFeatures:
    """The code's five features (:func:`feature_values`), the same for every hop count."""

    name = "reference-code"
    expert_weights = REFERENCE_CODE_EXPERT_WEIGHTS

    def table(self, config: SimConfig, hop_distance: NDArray[np.int64],
              radio: RadioTables) -> FeatureTable:
        """:func:`feature_values` of every (cell, power), repeated over the hop counts."""
        per_state = feature_values(hop_distance, config.destination_cell,
                                   radio.neighbour_ue_counts, radio.throughput_bps,
                                   radio.interference_mw)
        values = np.repeat(per_state[:, None], config.hop_limit + 1, axis=1)
        return FeatureTable(values, FEATURE_NAMES, FEATURE_LOW, FEATURE_HIGH)
