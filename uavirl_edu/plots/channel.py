"""The wireless channel of section 2.1 drawn: the LoS probability of eq. (3), the path losses of
eqs. (1), (2) and (4), and the UAV's SNR of eq. (5) or throughput of eq. (6) against its transmit
power. Each function takes an ``ax`` and returns the artists it added."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes

from ..sim import channel
from ..sim.config import PRESETS, SimConfig
from ..sim.world import World

__all__ = ["plot_los_probability", "plot_path_loss", "plot_power_sweep"]


def plot_los_probability(ax: Axes, presets: Sequence[str] | None = None, *,
                         highlight: str | None = None,
                         marks_deg: Sequence[float] = ()) -> list:
    """Eq. (3): LoS probability against the elevation angle, one curve per Al-Hourani preset.

    ``highlight`` draws one preset thicker; ``marks_deg`` adds vertical lines (e.g. the
    elevation of the links to the neighbour BSs).
    """
    elevation = np.linspace(0.0, 90.0, 181)
    artists: list = []
    for name in presets if presets is not None else PRESETS:
        env = PRESETS[name]
        (line,) = ax.plot(elevation, channel.los_probability(elevation, env.c1, env.c2),
                          label=name.replace("_", " "), linewidth=3 if name == highlight else 1.5)
        artists.append(line)
    artists += [ax.axvline(mark, color="0.5", linestyle=":") for mark in marks_deg]
    ax.set_xlabel("elevation angle θ (degrees)")
    ax.set_ylabel("P_LoS")
    ax.set_xlim(0, 90)
    ax.set_ylim(0, 1.02)
    return artists


def plot_path_loss(ax: Axes, config: SimConfig, max_horizontal_m: float = 200.0, *,
                   marks_m: Sequence[float] = ()) -> list:
    """Eq. (1), (2) and (4): path loss (dB) against the horizontal distance to a BS, for the
    UAV at ``config.altitude_m``, the config's frequency and Al-Hourani preset."""
    env = config.environment
    horizontal = np.linspace(0.0, max_horizontal_m, 201)
    distance = np.hypot(config.altitude_m, horizontal)
    curves = {
        "LoS, eq. (1)": channel.path_loss_los_db(distance, config.frequency_hz, env.eta_los_db),
        "NLoS, eq. (2)": channel.path_loss_nlos_db(distance, config.frequency_hz,
                                                   env.eta_nlos_db),
        "probabilistic, eq. (4)": channel.path_loss_db(
            config.altitude_m, horizontal, config.frequency_hz, env.c1, env.c2,
            env.eta_los_db, env.eta_nlos_db),
    }
    artists = [ax.plot(horizontal, loss, label=label, linestyle=style)[0]
               for (label, loss), style in zip(curves.items(), ("--", ":", "-"))]
    artists += [ax.axvline(mark, color="0.5", linestyle=":") for mark in marks_m]
    ax.set_xlabel("horizontal distance to the BS (m)")
    ax.set_ylabel("path loss (dB)")
    return artists


def plot_power_sweep(ax: Axes, world: World, cell: int | None = None,
                     quantity: str = "throughput",
                     power_range_mw: tuple[float, float] | None = None) -> list:
    """The UAV's eq. (6) throughput in Mbit/s (``quantity="throughput"``), or its per-RB SNR
    of eq. (5) in dB (``quantity="snr"``), above ``cell`` (default: the source) against its transmit
    power over ``power_range_mw`` (default: around the action set's powers, which dots mark)."""
    if quantity not in ("throughput", "snr"):
        raise ValueError(f"quantity = {quantity!r} is invalid: expected 'throughput' or 'snr'")
    cfg = world.config
    cell = cfg.source_cell if cell is None else cell
    low, high = power_range_mw or (min(cfg.powers_mw) / 2, max(cfg.powers_mw) * 1.25)
    powers = np.linspace(low, high, 100)
    snr = channel.snr_per_rb(powers, world.tables.serving_gain[cell], cfg.noise_dbm,
                             cfg.n_resource_blocks)
    if quantity == "snr":
        curve, dots, label = 10 * np.log10(snr), world.tables.snr_db[cell], "SNR per RB (dB)"
    else:
        curve = channel.throughput_bps(snr, cfg.rb_bandwidth_hz, cfg.n_resource_blocks) / 1e6
        dots, label = world.tables.throughput_bps[cell] / 1e6, "throughput (Mbit/s)"
    artists = [ax.plot(powers, curve, label=f"cell {cell}")[0],
               ax.scatter(cfg.powers_mw, dots, zorder=3)]
    ax.set_xlabel("UAV transmit power (mW)")
    ax.set_ylabel(label)
    return artists
