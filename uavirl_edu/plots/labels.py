"""The words and units the figures put on the metrics of section 4 and on the two channels.

The methods' labels and colours are the registry's (:data:`uavirl_edu.evaluation.methods.LABELS`,
:data:`uavirl_edu.evaluation.methods.COLOURS`); this module holds the rest, typed once: the scale
from each
metric's unit in the environment's info (bit/s, mW, hops) to the unit shown, the axis labels of
the section-4 figures (Figs. 9-11, 13), their short names in panel titles, the compact labels of
the simulator's live panel, and the channels' names.
"""

from __future__ import annotations

__all__ = ["METRIC_SCALE", "METRIC_LABELS", "METRIC_SHORT", "PANEL_METRICS", "CHANNEL_LABELS"]

METRIC_SCALE: dict[str, float] = {
    "throughput_bps": 1e-6,  # eq. (6), bit/s -> Mbit/s
    "interference_mw": 1e3,  # eq. (7) summed over the neighbour UEs, mW -> uW
    "distance_to_destination": 1.0,  # hops
    "hops": 1.0,
}
"""Info key -> factor from the environment's unit to the unit the figures show."""

METRIC_LABELS: dict[str, str] = {
    "throughput_bps": "throughput (Mbit/s)",
    "interference_mw": "interference on neighbour UEs (uW)",
    "distance_to_destination": "distance to destination (hops)",
}
"""The axis label of each per-step metric of Figs. 10, 11 and 13 (and of Fig. 9)."""

METRIC_SHORT: dict[str, str] = {"throughput_bps": "throughput", "interference_mw": "interference",
                                "distance_to_destination": "distance"}
"""Each per-step metric's name in a panel title."""

PANEL_METRICS: dict[str, tuple[str, float]] = {
    key: (label, METRIC_SCALE[key]) for key, label in (
        ("throughput_bps", "throughput (Mbit/s)"),
        ("interference_mw", "interference (µW)"),
        ("distance_to_destination", "distance (hops to go)"),
        ("hops", "hops used"))}
"""The simulator's live metrics: info key -> (compact label, scale to the displayed unit)."""

CHANNEL_LABELS: dict[str, str] = {"probabilistic": "probabilistic channel", "los": "LoS channel"}
"""Each channel of :data:`uavirl_edu.sim.config.CHANNELS` in words."""
