"""The simulated world of section 2: a hexagonal grid of BSs, ground UEs and one UAV.

The classes mirror the paper's object-oriented simulator (section 4.1): :class:`BaseStation`,
:class:`UserEquipment` and :class:`UAV`, held together by :class:`World` on a :class:`HexGrid`.
Everything that depends only on (cell, power) is precomputed in :class:`RadioTables` by the
radio model the config names (:mod:`uavirl_edu.sim.models`), so that the environment's step is a
table look-up.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from importlib import resources

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import models
from .config import MAX_TABLE_BYTES, SimConfig, _format_bytes
from .models import RadioGeometry, RadioTables

__all__ = ["MOVES", "MOVE_NAMES", "HexGrid", "BaseStation", "UserEquipment", "UAV", "World",
           "reference_ue_positions"]

MOVE_NAMES = ("N", "NE", "SE", "S", "SW", "NW")
"""The six moves of section 2, in the order of the action encoding (move index 0..5)."""
MOVES = {name: index for index, name in enumerate(MOVE_NAMES)}
_MOVE_OFFSETS = np.array([  # (column step, row step from an even column, from an odd column)
    (0, 1, 1), (1, 1, 0), (1, 0, -1), (0, -1, -1), (-1, 0, -1), (-1, 1, 0)])
"""The offset-coordinate step of each move of :data:`MOVE_NAMES` (odd columns sit half a
cell lower, so a diagonal move changes the row by 1 or 0 depending on the column's parity)."""
_OVERFLOW_REPORTED_BY_CHECK = {"over": "ignore", "divide": "ignore", "invalid": "ignore"}
"""``np.errstate`` of the radio computations: a non-finite table raises a ``ValueError`` naming
the config fields (:func:`~uavirl_edu.sim.models.check_finite`) instead of numpy warnings."""


def _check_dense_size(what: str, n_bytes: int, instead: str) -> None:
    """Refuse a dense convenience matrix larger than :data:`MAX_TABLE_BYTES`."""
    if n_bytes > MAX_TABLE_BYTES:
        raise ValueError(f"{what} would need {_format_bytes(n_bytes)}, more than "
                         f"MAX_TABLE_BYTES = {_format_bytes(MAX_TABLE_BYTES)}: it is for small "
                         f"grids; use {instead} instead")


class HexGrid:
    """Flat-topped hexagons in an "odd-q" offset layout (odd columns shifted down).

    Cell id = ``n_rows * column + row`` (``5 * column + row`` on the default 5x5 grid), centres
    ``x = 1.5 R col``, ``y = sqrt(3) R row - (col mod 2) sqrt(3)/2 R`` as in the authors' code.
    """

    def __init__(self, n_rows: int, n_cols: int, radius_m: float) -> None:
        if n_rows < 1 or n_cols < 1:
            raise ValueError(f"HexGrid needs n_rows, n_cols >= 1, got {n_rows} and {n_cols}")
        if radius_m <= 0:
            raise ValueError(f"HexGrid radius_m = {radius_m!r} is invalid: expected > 0")
        self.n_rows, self.n_cols, self.radius_m = n_rows, n_cols, float(radius_m)
        self.n_cells = n_rows * n_cols
        cells = np.arange(self.n_cells)
        col, row = np.divmod(cells, n_rows)
        self.centres_m: NDArray[np.float64] = np.column_stack([
            1.5 * radius_m * col,
            math.sqrt(3) * radius_m * row - (col % 2) * math.sqrt(3) / 2 * radius_m,
        ])
        self.neighbour_table: NDArray[np.int64] = self._build_neighbour_table(col, row)
        """``neighbour_table[c, m]``: the cell reached by move ``m`` from ``c``, -1 off the grid."""

    def _build_neighbour_table(self, col: NDArray[np.int64],
                               row: NDArray[np.int64]) -> NDArray[np.int64]:
        """Every move's target from the offset coordinates (column, row) of every cell."""
        d_col, d_row_even, d_row_odd = _MOVE_OFFSETS.T
        odd = (col % 2 == 1)[:, None]
        target_col = col[:, None] + d_col[None, :]
        target_row = row[:, None] + np.where(odd, d_row_odd[None, :], d_row_even[None, :])
        inside = ((target_col >= 0) & (target_col < self.n_cols)
                  & (target_row >= 0) & (target_row < self.n_rows))
        return np.where(inside, self.n_rows * target_col + target_row, -1)

    def cell_of(self, col: int, row: int) -> int:
        """Cell id of an offset coordinate."""
        return self.n_rows * col + row

    def move(self, cell: int, move: int) -> int:
        """The cell after ``move`` from ``cell``; off the grid the UAV stays where it is."""
        target = int(self.neighbour_table[cell, move])
        return cell if target < 0 else target

    def neighbours(self, cell: int) -> dict[str, int]:
        """The adjacent cells of ``cell`` by move name (moves that leave the grid omitted)."""
        return {MOVE_NAMES[m]: int(c) for m, c in enumerate(self.neighbour_table[cell]) if c >= 0}

    def adjacency(self) -> NDArray[np.bool_]:
        """``adjacency()[a, b]`` is True when cells ``a`` and ``b`` share an edge.

        A dense ``n_cells x n_cells`` matrix, for inspecting small grids (``ValueError`` above
        :data:`~uavirl_edu.sim.config.MAX_TABLE_BYTES`); the world itself uses
        :attr:`neighbour_table`.
        """
        _check_dense_size("HexGrid.adjacency()", self.n_cells ** 2, "HexGrid.neighbour_table")
        adj = np.zeros((self.n_cells, self.n_cells), dtype=bool)
        rows, moves = np.nonzero(self.neighbour_table >= 0)
        adj[rows, self.neighbour_table[rows, moves]] = True
        return adj

    def hop_distances(self, target: int) -> NDArray[np.int64]:
        """Fewest moves from every cell to ``target`` (breadth-first search, one ring of cells
        per round); -1 for cells that cannot reach it."""
        dist = np.full(self.n_cells, -1, dtype=np.int64)
        dist[target] = 0
        frontier = np.array([target], dtype=np.int64)
        hops = 0
        while frontier.size:
            hops += 1
            reached = self.neighbour_table[frontier].ravel()
            reached = reached[reached >= 0]
            frontier = np.unique(reached[dist[reached] < 0])
            dist[frontier] = hops
        return dist

    def nearest_cell(self, points_m: ArrayLike) -> NDArray[np.int64]:
        """The cell whose centre (BS) is nearest to each point (rows of x, y); on a tie the
        lowest cell id.

        Only a 3x3 window of cells can hold the nearest centre: the columns next to the
        point's rounded column (any other column has a same-parity column in the window that
        is strictly nearer) and, in each, the rows next to the point's rounded row.
        """
        pts = np.asarray(points_m, dtype=float).reshape(-1, 2)
        if not np.all(np.isfinite(pts)):
            raise ValueError("points_m is invalid: expected finite coordinates (metres)")
        window = np.arange(-1, 2)
        guess_col = np.clip(np.rint(pts[:, 0] / (1.5 * self.radius_m)), 0, self.n_cols - 1)
        cols = np.clip(guess_col.astype(np.int64)[:, None] + window, 0, self.n_cols - 1)
        row_of_y = (pts[:, 1:] + (cols % 2) * (math.sqrt(3) / 2 * self.radius_m)) / (
            math.sqrt(3) * self.radius_m)
        guess_row = np.clip(np.rint(row_of_y), 0, self.n_rows - 1).astype(np.int64)
        rows = np.clip(guess_row[:, :, None] + window, 0, self.n_rows - 1)
        candidates = (self.n_rows * cols[:, :, None] + rows).reshape(len(pts), window.size ** 2)
        gaps = np.linalg.norm(pts[:, None, :] - self.centres_m[candidates], axis=2)
        nearest = gaps == gaps.min(axis=1, keepdims=True)
        return np.where(nearest, candidates, self.n_cells).min(axis=1)


@dataclass
class BaseStation:
    """A ground BS at the centre of its cell (section 2)."""

    bs_id: int
    position_m: tuple[float, float]


@dataclass
class UserEquipment:
    """A ground UE served by its nearest BS, transmitting at a fixed power (eq. (8))."""

    ue_id: int
    position_m: tuple[float, float]
    serving_cell: int
    power_mw: float


@dataclass
class UAV:
    """The cellular-connected UAV: it hovers at ``altitude_m`` over the centre of its cell."""

    cell: int
    altitude_m: float
    power_index: int = 0
    hops: int = 0
    path: list[int] = field(default_factory=list)
    powers: list[int] = field(default_factory=list)

    def reset(self, cell: int, power_index: int = 0) -> None:
        self.cell, self.power_index, self.hops = cell, power_index, 0
        self.path, self.powers = [cell], [power_index]

    def fly(self, cell: int, power_index: int) -> None:
        self.cell, self.power_index = cell, power_index
        self.hops += 1
        self.path.append(cell)
        self.powers.append(power_index)


def reference_ue_positions() -> NDArray[np.float64]:
    """The authors' 75 fixed UE positions (metres), from ``uavirl_edu/data``."""
    text = resources.files("uavirl_edu").joinpath("data/ues_reference_code.csv").read_text()
    rows = list(csv.DictReader(text.splitlines()))
    return np.array([[float(r["x_m"]), float(r["y_m"])] for r in rows])


def _random_ue_positions(grid: HexGrid, cfg: SimConfig,
                         rng: np.random.Generator) -> NDArray[np.float64]:
    """Uneven seeded layout: cell densities ~ Gamma(0.6), UEs uniform in a disc of 0.8 R.

    The source and destination cells hold no UE (as in the authors' code). Gamma(0.6) weights
    give a few dense cells and many sparse ones, the "uneven density" of section 4.1.
    """
    allowed = np.setdiff1d(np.arange(grid.n_cells), [cfg.source_cell, cfg.destination_cell])
    if allowed.size == 0 or cfg.n_ues == 0:
        return np.zeros((0, 2))
    weights = rng.gamma(0.6, size=allowed.size) + 1e-9
    counts = rng.multinomial(cfg.n_ues, weights / weights.sum())
    cells = np.repeat(allowed, counts)
    radius = 0.8 * grid.radius_m * np.sqrt(rng.random(cells.size))
    angle = rng.uniform(0.0, 2.0 * math.pi, cells.size)
    offsets = np.column_stack([radius * np.cos(angle), radius * np.sin(angle)])
    return grid.centres_m[cells] + offsets


class World:
    """The grid, its BSs and UEs, and the UAV (section 2); one BS per cell.

    The main BS is the BS of the UAV's current cell; the neighbour BSs are those of the
    adjacent cells, and the UEs they serve are the ones the UAV interferes with. Every table
    is per cell, per (cell, move) or per (UE, neighbour cell of its BS), so the world grows
    linearly with the grid.
    """

    def __init__(self, config: SimConfig | None = None) -> None:
        self.config = cfg = config if config is not None else SimConfig()
        self.grid = HexGrid(cfg.n_rows, cfg.n_cols, cfg.cell_radius_m)
        if cfg.ue_layout == "reference":
            positions = reference_ue_positions()
        else:
            positions = _random_ue_positions(self.grid, cfg, np.random.default_rng(cfg.ue_seed))
        self.ue_positions_m: NDArray[np.float64] = positions
        self.uav = UAV(cfg.source_cell, cfg.altitude_m)
        self.uav.reset(cfg.source_cell)
        self.hop_distance_to_destination = self.grid.hop_distances(cfg.destination_cell)
        table = self.grid.neighbour_table
        on_grid = table >= 0
        neighbour = np.where(on_grid, table, np.arange(self.grid.n_cells)[:, None])
        horizontal = np.linalg.norm(self.grid.centres_m[:, None] - self.grid.centres_m[neighbour],
                                    axis=2)
        with np.errstate(**_OVERFLOW_REPORTED_BY_CHECK):
            self.serving_link_gain: NDArray[np.float64] = self.link_gain_at(
                np.zeros(self.grid.n_cells))
            """Gain from a UAV above each cell to the BS of that cell (straight below)."""
            self.neighbour_link_gain: NDArray[np.float64] = np.where(
                on_grid, self.link_gain_at(horizontal), 0.0)
            """``neighbour_link_gain[c, m]``: gain from a UAV above cell ``c`` to the BS of the
            cell that move ``m`` reaches (0 where the move leaves the grid)."""
        self.tables = self._radio_tables()

    @property
    def adjacency(self) -> NDArray[np.bool_]:
        """Dense cell adjacency (:meth:`HexGrid.adjacency`), for inspecting small grids."""
        return self.grid.adjacency()

    @property
    def link_gain(self) -> NDArray[np.float64]:
        """``link_gain[a, b]``: gain from a UAV above cell ``a`` to the BS of cell ``b``.

        A dense ``n_cells x n_cells`` matrix, for inspecting small grids (``ValueError`` above
        :data:`~uavirl_edu.sim.config.MAX_TABLE_BYTES`); the radio tables use
        :attr:`serving_link_gain` and :attr:`neighbour_link_gain`.
        """
        _check_dense_size("World.link_gain", 8 * self.grid.n_cells ** 2,
                          "World.serving_link_gain and World.neighbour_link_gain")
        centres = self.grid.centres_m
        return self.link_gain_at(np.linalg.norm(centres[:, None] - centres[None], axis=2))

    def link_gain_at(self, horizontal_m: ArrayLike) -> NDArray[np.float64]:
        """Gain from the UAV (at the configured altitude) to a BS ``horizontal_m`` away, by the
        configured radio model (eq. (4) and section 2.1 for ``radio_model="paper"``)."""
        return models.radio_model(self.config.radio_model).link_gain(self.config, horizontal_m)

    @property
    def base_stations(self) -> list[BaseStation]:
        """One BS per cell, at the cell's centre."""
        return [BaseStation(c, (float(x), float(y)))
                for c, (x, y) in enumerate(self.grid.centres_m)]

    # -- UEs -------------------------------------------------------------------------------
    @property
    def ue_cells(self) -> NDArray[np.int64]:
        """The serving (nearest) cell of each UE."""
        return self.grid.nearest_cell(self.ue_positions_m)

    @property
    def user_equipments(self) -> list[UserEquipment]:
        cells = self.ue_cells
        return [UserEquipment(i, (float(x), float(y)), int(cells[i]), self.config.ue_power_mw)
                for i, (x, y) in enumerate(self.ue_positions_m)]

    def ue_counts(self) -> NDArray[np.int64]:
        """Number of UEs served by each cell's BS."""
        return np.bincount(self.ue_cells, minlength=self.grid.n_cells)

    def move_ues(self, rng: np.random.Generator) -> None:
        """Seeded random walk of every UE (section 2: "terrestrial UE with random movement").

        UEs stay inside the grid's bounding box and re-associate with their nearest BS; the
        radio tables are recomputed.
        """
        step = rng.normal(0.0, self.config.ue_step_m, self.ue_positions_m.shape)
        lo = self.grid.centres_m.min(axis=0) - self.grid.radius_m
        hi = self.grid.centres_m.max(axis=0) + self.grid.radius_m
        self.ue_positions_m = np.clip(self.ue_positions_m + step, lo, hi)
        self.tables = self._radio_tables()

    # -- radio -----------------------------------------------------------------------------
    @property
    def geometry(self) -> RadioGeometry:
        """What the radio model reads of the world: BSs, UEs and link gains."""
        return RadioGeometry(self.grid.centres_m, self.grid.neighbour_table, self.ue_positions_m,
                             self.ue_cells, self.serving_link_gain, self.neighbour_link_gain)

    def _radio_tables(self) -> RadioTables:
        """The tables of the configured radio model; ``ValueError`` naming the config fields
        if one of them is not finite (an overflow is reported by that error, not a warning)."""
        model = models.radio_model(self.config.radio_model)
        with np.errstate(**_OVERFLOW_REPORTED_BY_CHECK):
            tables = model.tables(self.geometry, self.config)
        models.check_finite(tables, self.config, model.table_fields)
        return tables

    def neighbour_ue_count(self, cell: int) -> int:
        """UEs served by the BSs adjacent to ``cell`` (the ones the UAV interferes with)."""
        return int(self.tables.neighbour_ue_counts[cell])
