"""The two interfaces of the model layer, and the tables they produce.

A *radio model* (:class:`RadioModel`) turns the world's geometry (:class:`RadioGeometry`) and
the config into the :class:`RadioTables` of eqs. (3)-(9); a *feature model*
(:class:`FeatureModel`) turns those tables into the :class:`FeatureTable` of eq. (11). The
paper's models (:mod:`.paper`) and the authors' code's (:mod:`.reference_code`) implement
them side by side.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..config import SimConfig, _fail_together

__all__ = ["FEATURE_NAMES", "N_FEATURES", "RadioGeometry", "NeighbourUEPairs", "RadioTables",
           "FeatureTable", "RadioModel", "FeatureModel", "check_finite"]

FEATURE_NAMES = ("distance", "hops", "success", "throughput", "interference")
"""phi_1..phi_5 of eq. (11): distance to destination, hop count, success, throughput,
interference (a :class:`FeatureTable`'s names unless its model gives others)."""
N_FEATURES = len(FEATURE_NAMES)
"""Every feature model gives five features."""


@dataclass(frozen=True)
class NeighbourUEPairs:
    """Every (UAV cell, UE) pair where the UE's BS is adjacent to the cell, ordered by UE."""

    cell: NDArray[np.int64]  # the cell below the UAV
    ue: NDArray[np.int64]  # a UE served by a BS adjacent to that cell
    gain: NDArray[np.float64]  # gain from the UAV above `cell` to the UE's BS

    def sum_by_cell(self, values: NDArray[np.float64], n_cells: int) -> NDArray[np.float64]:
        """``values[pair, k]`` summed over each cell's pairs in UE order: ``[cell, k]``."""
        return np.column_stack([np.bincount(self.cell, weights=values[:, k], minlength=n_cells)
                                for k in range(values.shape[1])])


@dataclass(frozen=True)
class RadioGeometry:
    """What a radio model reads of the world (section 2): the BSs, the UEs and the link gains
    from a UAV above each cell to the BS below it and to the BSs next to it."""

    centres_m: NDArray[np.float64]  # [cell, 2]: the BS at the centre of each cell
    neighbour_table: NDArray[np.int64]  # [cell, move]: the cell a move reaches, -1 off the grid
    # (moves in the order of world.MOVE_NAMES: move m + n_moves / 2 undoes move m)
    ue_positions_m: NDArray[np.float64]  # [ue, 2]
    ue_cells: NDArray[np.int64]  # [ue]: the serving (nearest) cell of each UE
    serving_link_gain: NDArray[np.float64]  # [cell]: gain to the BS straight below
    neighbour_link_gain: NDArray[np.float64]  # [cell, move]: gain to the BS a move reaches

    @property
    def n_cells(self) -> int:
        return len(self.centres_m)

    def neighbour_ue_pairs(self) -> NeighbourUEPairs:
        """The UEs the UAV interferes with (eq. (7)), paired with each cell it may hover over."""
        table = self.neighbour_table[self.ue_cells]  # [ue, move]: cells next to the UE's BS
        ue, move = np.nonzero(table >= 0)
        cell = table[ue, move]
        # the UAV above `cell` reaches the UE's BS by the opposite move
        n_moves = self.neighbour_table.shape[1]
        opposite = (move + n_moves // 2) % n_moves
        return NeighbourUEPairs(cell, ue, self.neighbour_link_gain[cell, opposite])

    def neighbour_ue_counts(self) -> NDArray[np.int64]:
        """UEs served by the BSs adjacent to each cell."""
        counts = np.bincount(self.ue_cells, minlength=self.n_cells)
        table = self.neighbour_table
        return np.where(table >= 0, counts[table], 0).sum(axis=1)


@dataclass(frozen=True)
class RadioTables:
    """Everything that depends only on (cell, power index), precomputed (eqs. (3)-(9)).

    Arrays are indexed ``[cell]`` or ``[cell, power_index]``.
    """

    serving_gain: NDArray[np.float64]  # h_{b_m,l} to the BS below the UAV, linear
    snr_db: NDArray[np.float64]  # eq. (5) per RB, dB, [cell, power]
    throughput_bps: NDArray[np.float64]  # eq. (6), [cell, power]
    interference_mw: NDArray[np.float64]  # eq. (7) summed over neighbour UEs, [cell, power]
    rate_loss_bps: NDArray[np.float64]  # eq. (9) losses summed over neighbour UEs, [cell, power]
    neighbour_ue_counts: NDArray[np.int64]  # UEs served by the neighbour BSs of each cell
    meets_threshold: NDArray[np.bool_]  # eq. (10d): throughput >= T_bar, [cell, power]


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


@runtime_checkable
class RadioModel(Protocol):
    """A radio model: the link gain of section 2.1 and the radio tables of eqs. (5)-(9)."""

    name: str
    table_fields: Mapping[str, tuple[str, ...]]
    """Radio table -> the config fields it depends on (named when the table is not finite)."""

    def link_gain(self, config: SimConfig, horizontal_m: ArrayLike) -> NDArray[np.float64]:
        """Gain from the UAV (at ``config.altitude_m``) to a BS ``horizontal_m`` away."""
        ...

    def tables(self, geometry: RadioGeometry, config: SimConfig) -> RadioTables:
        """The radio tables of every (cell, power) of the world."""
        ...


@runtime_checkable
class FeatureModel(Protocol):
    """A feature model: phi(s) of eq. (11) for every state (cell, hops, power index)."""

    name: str
    expert_weights: tuple[float, ...]
    """The default expert's reward weights over this model's five features."""

    def table(self, config: SimConfig, hop_distance: NDArray[np.int64],
              radio: RadioTables) -> FeatureTable:
        """The features of every state, from the hop distance of every cell to the
        destination (-1 where unreachable) and the world's radio tables."""
        ...


def check_finite(tables: RadioTables, config: SimConfig,
                 table_fields: Mapping[str, tuple[str, ...]]) -> None:
    """Reject a config whose radio tables hold inf or NaN, naming the fields they depend on."""
    for name, fields in table_fields.items():
        if not np.all(np.isfinite(getattr(tables, name))):
            _fail_together({f: getattr(config, f) for f in fields},
                           f"values that keep World.tables.{name} finite (it holds inf or NaN)")
