"""The transfer experiment drawn (:mod:`uavirl_edu.evaluation.transfer`): each method's
optimality gaps in a family of unseen worlds, and every method's flight in one world. Each
function takes an ``ax`` and returns the artists it added."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes

from ..evaluation.transfer_records import TRANSFER_COLOURS, TRANSFER_LABELS, WorldRecord
from ..sim.world import World
from .world import draw_path, draw_world

__all__ = ["plot_transfer_gaps", "plot_transfer_flights"]


def plot_transfer_gaps(ax: Axes, gaps: dict[str, Sequence[float]], title: str = "") -> list:
    """A box of optimality gaps per method (``gaps[method]``: one gap per flight, the
    methods in the order given); the methods without flights are left out."""
    methods = [m for m, values in gaps.items() if len(values)]
    if not methods:
        return [ax.text(0.5, 0.5, "no flights", ha="center", va="center",
                        transform=ax.transAxes)]
    boxes = ax.boxplot([np.asarray(gaps[m], dtype=float) for m in methods], vert=False,
                       patch_artist=True, widths=0.6, showfliers=True,
                       flierprops={"markersize": 2, "alpha": 0.4})
    for patch, method in zip(boxes["boxes"], methods):
        patch.set_facecolor(TRANSFER_COLOURS[method])
        patch.set_alpha(0.55)
    ax.set_yticks(range(1, len(methods) + 1), [TRANSFER_LABELS[m] for m in methods],
                  fontsize=7)
    ax.set_ylim(len(methods) + 0.5, 0.5)  # the first method on top (idempotent: sharey)
    ax.set_xlabel("optimality gap V*(source) - V(source), world expert's weights")
    ax.set_title(title, fontsize=9)
    ax.grid(axis="x", alpha=0.3)
    return [*boxes["boxes"], *boxes["medians"]]


def plot_transfer_flights(ax: Axes, world: World, record: WorldRecord, seed: int | None = None,
                          methods: Sequence[str] | None = None) -> list:
    """The map of ``world`` (the world of ``record``) with each method's flight from the
    source: of the run ``seed`` (default: the first seed flown), the methods in ``methods``
    (default: every method flown there)."""
    artists = draw_world(ax, world)
    flown = [f for f in record.flights if methods is None or f.method in methods]
    seeds = [f.seed for f in flown if f.seed is not None]
    chosen = seed if seed is not None else (seeds[0] if seeds else None)
    shown = [f for f in flown if f.seed is None or f.seed == chosen]
    shift = 0.06 * world.grid.radius_m
    for k, flight in enumerate(shown):  # offset each path a little: they often overlap
        artists += draw_path(ax, world, flight.cells, colour=TRANSFER_COLOURS[flight.method],
                             label=f"{TRANSFER_LABELS[flight.method]}: gap {flight.gap:.3f}"
                             f"{'' if flight.arrived else ', does not arrive'}",
                             show_uav=False, offset_m=shift * (k - (len(shown) - 1) / 2))
    ax.set_title(f"{record.family} world {record.index}"
                 + ("" if chosen is None else f", run {chosen}"), fontsize=9)
    return artists

