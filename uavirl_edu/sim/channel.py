"""Pure, vectorised functions of the paper's channel model, eqs. (1)-(9).

Units are in the names: ``_m`` metres, ``_hz`` hertz, ``_db`` decibels, ``_dbm`` dBm, ``_mw``
milliwatts, ``_bps`` bit/s. Every function accepts numpy arrays and broadcasts.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "dbm_to_mw", "mw_to_dbm", "elevation_deg", "los_probability", "free_space_loss_db",
    "path_loss_los_db", "path_loss_nlos_db", "path_loss_db", "channel_gain", "snr_per_rb",
    "throughput_bps", "interference_per_ue_mw", "ue_sinr", "ue_rate_bps", "ue_rate_loss_bps",
]

FloatArray = NDArray[np.float64]


def dbm_to_mw(power_dbm: ArrayLike) -> FloatArray:
    """Convert dBm to mW."""
    return np.power(10.0, np.asarray(power_dbm, dtype=float) / 10.0)


def mw_to_dbm(power_mw: ArrayLike) -> FloatArray:
    """Convert mW to dBm."""
    return 10.0 * np.log10(np.asarray(power_mw, dtype=float))


def elevation_deg(height_m: ArrayLike, horizontal_m: ArrayLike) -> FloatArray:
    """Elevation angle (degrees) of a link ``height_m`` up and ``horizontal_m`` across.

    ``(180/pi) * atan(H / d)`` of eq. (3); 90 degrees straight above the BS.
    """
    return np.degrees(np.arctan2(np.asarray(height_m, float), np.asarray(horizontal_m, float)))


def los_probability(elevation: ArrayLike, c1: float, c2: float) -> FloatArray:
    """Eq. (3): LoS probability ``1 / (1 + c1 exp(-c2 (theta - c1)))`` for elevation in degrees."""
    theta = np.asarray(elevation, dtype=float)
    return 1.0 / (1.0 + c1 * np.exp(-c2 * (theta - c1)))


def free_space_loss_db(distance_m: ArrayLike, frequency_hz: float) -> FloatArray:
    """The common part of eqs. (1)-(2): ``20 log10(d) + 20 log10(f) - 147.55`` in dB."""
    d = np.asarray(distance_m, dtype=float)
    return 20.0 * np.log10(d) + 20.0 * np.log10(frequency_hz) - 147.55


def path_loss_los_db(distance_m: ArrayLike, frequency_hz: float, eta_los_db: float) -> FloatArray:
    """Eq. (1): LoS path loss in dB."""
    return free_space_loss_db(distance_m, frequency_hz) + eta_los_db


def path_loss_nlos_db(distance_m: ArrayLike, frequency_hz: float,
                      eta_nlos_db: float) -> FloatArray:
    """Eq. (2): NLoS path loss in dB."""
    return free_space_loss_db(distance_m, frequency_hz) + eta_nlos_db


def path_loss_db(height_m: ArrayLike, horizontal_m: ArrayLike, frequency_hz: float,
                 c1: float, c2: float, eta_los_db: float, eta_nlos_db: float,
                 channel: str = "probabilistic") -> FloatArray:
    """Eq. (4): the LoS-probability mix of eq. (1) and (2) in dB (``channel="los"``: eq. (1)).

    The distance of eqs. (1)-(2) is the 3-D distance; the elevation of eq. (3) uses the height
    and the horizontal distance.
    """
    height = np.asarray(height_m, dtype=float)
    horizontal = np.asarray(horizontal_m, dtype=float)
    distance = np.hypot(height, horizontal)
    los = path_loss_los_db(distance, frequency_hz, eta_los_db)
    if channel == "los":
        return los
    if channel != "probabilistic":
        raise ValueError(f"channel = {channel!r} is invalid: expected 'probabilistic' or 'los'")
    p_los = los_probability(elevation_deg(height, horizontal), c1, c2)
    return p_los * los + (1.0 - p_los) * path_loss_nlos_db(distance, frequency_hz, eta_nlos_db)


def channel_gain(path_loss: ArrayLike, antenna_gain: float) -> FloatArray:
    """Section 2.1: ``h = G 10^(-path_loss / 10)`` (linear)."""
    return antenna_gain * np.power(10.0, -np.asarray(path_loss, dtype=float) / 10.0)


def snr_per_rb(power_mw: ArrayLike, gain: ArrayLike, noise_dbm: float,
               n_resource_blocks: int) -> FloatArray:
    """Eq. (5): SNR on one RB when ``power_mw`` is split evenly over ``n_resource_blocks``."""
    per_rb_mw = np.asarray(power_mw, dtype=float) / n_resource_blocks
    return per_rb_mw * np.asarray(gain, dtype=float) / dbm_to_mw(noise_dbm)


def throughput_bps(snr: ArrayLike, rb_bandwidth_hz: float, n_resource_blocks: int) -> FloatArray:
    """Eq. (6): ``sum_k B_k log2(1 + SNR_k)`` over equal RBs, in bit/s."""
    return n_resource_blocks * rb_bandwidth_hz * np.log2(1.0 + np.asarray(snr, dtype=float))


def interference_per_ue_mw(power_mw: ArrayLike, gain_to_neighbour_bs: ArrayLike,
                           n_resource_blocks: int, rbs_shared: int = 1) -> FloatArray:
    """Eq. (7): interference (mW) the UAV causes on one neighbour UE's uplink at its BS.

    The UAV sends ``power_mw / n_resource_blocks`` on each RB; the UE shares ``rbs_shared`` of
    them; ``gain_to_neighbour_bs`` is ``h_{b_n,l}``.
    """
    per_rb_mw = np.asarray(power_mw, dtype=float) / n_resource_blocks
    return rbs_shared * per_rb_mw * np.asarray(gain_to_neighbour_bs, dtype=float)


def ue_sinr(ue_power_mw: ArrayLike, ue_gain: ArrayLike, interference_mw: ArrayLike,
            noise_dbm: float) -> FloatArray:
    """Eq. (8): SINR of a neighbour UE's uplink under the UAV's interference."""
    signal = np.asarray(ue_power_mw, dtype=float) * np.asarray(ue_gain, dtype=float)
    return signal / (np.asarray(interference_mw, dtype=float) + dbm_to_mw(noise_dbm))


def ue_rate_bps(sinr: ArrayLike, bandwidth_hz: float) -> FloatArray:
    """Eq. (9): ``B log2(1 + SINR)`` in bit/s."""
    return bandwidth_hz * np.log2(1.0 + np.asarray(sinr, dtype=float))


def ue_rate_loss_bps(ue_power_mw: ArrayLike, ue_gain: ArrayLike, interference_mw: ArrayLike,
                     noise_dbm: float, bandwidth_hz: float) -> FloatArray:
    """Rate (bit/s) a neighbour UE loses to the UAV: eq. (9) without minus with interference."""
    clean = ue_rate_bps(ue_sinr(ue_power_mw, ue_gain, 0.0, noise_dbm), bandwidth_hz)
    jammed = ue_rate_bps(ue_sinr(ue_power_mw, ue_gain, interference_mw, noise_dbm), bandwidth_hz)
    return clean - jammed
