"""The simulated world of section 2: a hexagonal grid of BSs, ground UEs and one UAV.

The classes mirror the paper's object-oriented simulator (section 4.1): :class:`BaseStation`,
:class:`UserEquipment` and :class:`UAV`, held together by :class:`World` on a :class:`HexGrid`.
Everything that depends only on (cell, power) is precomputed in :class:`RadioTables`, so that
the environment's step is a table look-up.
"""

from __future__ import annotations

import csv
import math
from collections import deque
from dataclasses import dataclass, field
from importlib import resources

import numpy as np
from numpy.typing import NDArray

from . import channel, reference_code
from .config import SimConfig

__all__ = ["MOVES", "MOVE_NAMES", "HexGrid", "BaseStation", "UserEquipment", "UAV",
           "RadioTables", "World", "reference_ue_positions"]

MOVE_NAMES = ("N", "NE", "SE", "S", "SW", "NW")
"""The six moves of section 2, in the order of the action encoding (move index 0..5)."""
MOVES = {name: index for index, name in enumerate(MOVE_NAMES)}
_MOVE_ANGLES_DEG = (90.0, 30.0, -30.0, -90.0, -150.0, 150.0)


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
        self.neighbour_table: NDArray[np.int64] = self._build_neighbour_table()
        """``neighbour_table[c, m]``: the cell reached by move ``m`` from ``c``, -1 off the grid."""

    def _build_neighbour_table(self) -> NDArray[np.int64]:
        step = math.sqrt(3) * self.radius_m
        table = np.full((self.n_cells, len(MOVE_NAMES)), -1, dtype=np.int64)
        for m, angle in enumerate(np.radians(_MOVE_ANGLES_DEG)):
            targets = self.centres_m + step * np.array([math.cos(angle), math.sin(angle)])
            gaps = np.linalg.norm(targets[:, None, :] - self.centres_m[None, :, :], axis=2)
            nearest = gaps.argmin(axis=1)
            hit = gaps[np.arange(self.n_cells), nearest] < 1e-6 * self.radius_m
            table[hit, m] = nearest[hit]
        return table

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
        """``adjacency()[a, b]`` is True when cells ``a`` and ``b`` share an edge."""
        adj = np.zeros((self.n_cells, self.n_cells), dtype=bool)
        rows, moves = np.nonzero(self.neighbour_table >= 0)
        adj[rows, self.neighbour_table[rows, moves]] = True
        return adj

    def hop_distances(self, target: int) -> NDArray[np.int64]:
        """Fewest moves from every cell to ``target`` (breadth-first search)."""
        dist = np.full(self.n_cells, -1, dtype=np.int64)
        dist[target] = 0
        queue = deque([target])
        while queue:
            cell = queue.popleft()
            for nxt in self.neighbour_table[cell]:
                if nxt >= 0 and dist[nxt] < 0:
                    dist[nxt] = dist[cell] + 1
                    queue.append(int(nxt))
        return dist

    def nearest_cell(self, points_m: NDArray[np.float64]) -> NDArray[np.int64]:
        """The cell whose centre (BS) is nearest to each point (rows of x, y)."""
        pts = np.asarray(points_m, dtype=float).reshape(-1, 2)
        gaps = np.linalg.norm(pts[:, None, :] - self.centres_m[None, :, :], axis=2)
        return gaps.argmin(axis=1)


@dataclass
class BaseStation:
    """A ground BS at the centre of its cell (section 2)."""

    bs_id: int
    position_m: tuple[float, float]


@dataclass
class UserEquipment:
    """A ground UE served by its nearest BS, transmitting at a fixed power (eq. 8)."""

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
    allowed = np.array([c for c in range(grid.n_cells)
                        if c not in (cfg.source_cell, cfg.destination_cell)])
    if allowed.size == 0 or cfg.n_ues == 0:
        return np.zeros((0, 2))
    weights = rng.gamma(0.6, size=allowed.size) + 1e-9
    counts = rng.multinomial(cfg.n_ues, weights / weights.sum())
    cells = np.repeat(allowed, counts)
    radius = 0.8 * grid.radius_m * np.sqrt(rng.random(cells.size))
    angle = rng.uniform(0.0, 2.0 * math.pi, cells.size)
    offsets = np.column_stack([radius * np.cos(angle), radius * np.sin(angle)])
    return grid.centres_m[cells] + offsets


@dataclass(frozen=True)
class RadioTables:
    """Everything that depends only on (cell, power index), precomputed (eq. 3-9).

    Arrays are indexed ``[cell]`` or ``[cell, power_index]``.
    """

    serving_gain: NDArray[np.float64]  # h_{b_m,l} to the BS below the UAV, linear
    snr_db: NDArray[np.float64]  # eq. (5) per RB, dB, [cell, power]
    throughput_bps: NDArray[np.float64]  # eq. (6), [cell, power]
    interference_mw: NDArray[np.float64]  # eq. (7) summed over neighbour UEs, [cell, power]
    rate_loss_bps: NDArray[np.float64]  # eq. (9) losses summed over neighbour UEs, [cell, power]
    neighbour_ue_counts: NDArray[np.int64]  # UEs served by the neighbour BSs of each cell
    meets_threshold: NDArray[np.bool_]  # eq. (10d): throughput >= T_bar, [cell, power]


class World:
    """The grid, its BSs and UEs, and the UAV (section 2); one BS per cell.

    The main BS is the BS of the UAV's current cell; the neighbour BSs are those of the
    adjacent cells, and the UEs they serve are the ones the UAV interferes with.
    """

    def __init__(self, config: SimConfig | None = None) -> None:
        self.config = cfg = config if config is not None else SimConfig()
        self.grid = HexGrid(cfg.n_rows, cfg.n_cols, cfg.cell_radius_m)
        self.base_stations = [BaseStation(c, (float(x), float(y)))
                              for c, (x, y) in enumerate(self.grid.centres_m)]
        if cfg.ue_layout == "reference":
            positions = reference_ue_positions()
        else:
            positions = _random_ue_positions(self.grid, cfg, np.random.default_rng(cfg.ue_seed))
        self.ue_positions_m: NDArray[np.float64] = positions
        self.uav = UAV(cfg.source_cell, cfg.altitude_m)
        self.uav.reset(cfg.source_cell)
        self.adjacency = self.grid.adjacency()
        self.hop_distance_to_destination = self.grid.hop_distances(cfg.destination_cell)
        # gain from a UAV above cell a to the BS of cell b (eq. 4 and section 2.1)
        horizontal = np.linalg.norm(self.grid.centres_m[:, None] - self.grid.centres_m[None],
                                    axis=2)
        env = cfg.environment
        self.link_gain: NDArray[np.float64]
        if cfg.radio_model == "reference-code":  # the authors' code's |h|^2 = 2 G^2 / d^4
            self.link_gain = reference_code.channel_gain(np.hypot(cfg.altitude_m, horizontal),
                                                         cfg.antenna_gain)
        else:
            self.link_gain = channel.channel_gain(
                channel.path_loss_db(cfg.altitude_m, horizontal, cfg.frequency_hz, env.c1,
                                     env.c2, env.eta_los_db, env.eta_nlos_db, cfg.channel),
                cfg.antenna_gain)
        self.tables = self._radio_tables()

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
    def _radio_tables(self) -> RadioTables:
        cfg = self.config
        if cfg.radio_model == "reference-code":
            return self._reference_code_tables()
        env = cfg.environment
        powers = np.asarray(cfg.powers_mw)
        serving_gain = np.diag(self.link_gain).copy()
        snr = channel.snr_per_rb(powers[None, :], serving_gain[:, None], cfg.noise_dbm,
                                 cfg.n_resource_blocks)
        throughput = channel.throughput_bps(snr, cfg.rb_bandwidth_hz, cfg.n_resource_blocks)
        ue_cells = self.ue_cells
        counts = np.bincount(ue_cells, minlength=self.grid.n_cells)
        neighbour_counts = self.adjacency.astype(np.int64) @ counts
        # per-UE interference at its BS from a UAV above each cell: [cell, ue, power]
        on_neighbour = self.adjacency[:, ue_cells]
        gain_to_ue_bs = np.where(on_neighbour, self.link_gain[:, ue_cells], 0.0)
        per_ue = channel.interference_per_ue_mw(powers[None, None, :], gain_to_ue_bs[:, :, None],
                                                cfg.n_resource_blocks, cfg.rbs_shared_per_ue)
        interference = per_ue.sum(axis=1)
        ue_distance = np.linalg.norm(self.ue_positions_m - self.grid.centres_m[ue_cells], axis=1)
        ue_gain = channel.channel_gain(
            channel.path_loss_db(0.0, np.maximum(ue_distance, 1.0), cfg.frequency_hz, env.c1,
                                 env.c2, env.eta_los_db, env.eta_nlos_db, cfg.channel), 1.0)
        rate_loss = channel.ue_rate_loss_bps(cfg.ue_power_mw, ue_gain[None, :, None], per_ue,
                                             cfg.noise_dbm,
                                             cfg.rb_bandwidth_hz * cfg.rbs_shared_per_ue)
        return RadioTables(
            serving_gain=serving_gain,
            snr_db=10.0 * np.log10(snr),
            throughput_bps=throughput,
            interference_mw=interference,
            rate_loss_bps=rate_loss.sum(axis=1),
            neighbour_ue_counts=neighbour_counts,
            meets_threshold=throughput >= cfg.throughput_threshold_bps,
        )

    def _reference_code_tables(self) -> RadioTables:
        """The authors' code's radio model (:mod:`uavirl_edu.reference_code`): throughput in
        bit/s/Hz, SNR without noise, interference at the neighbour UEs themselves; the code has no
        UE rates, so ``rate_loss_bps`` is 0."""
        cfg = self.config
        powers = np.asarray(cfg.powers_mw)
        serving_gain = np.diag(self.link_gain).copy()
        throughput = reference_code.throughput(powers[None, :], serving_gain[:, None])
        ue_cells = self.ue_cells
        horizontal = np.linalg.norm(self.grid.centres_m[:, None] - self.ue_positions_m[None],
                                    axis=2)
        gain_to_ues = reference_code.channel_gain(np.hypot(cfg.altitude_m, horizontal),
                                                  cfg.antenna_gain)
        return RadioTables(
            serving_gain=serving_gain,
            snr_db=10.0 * np.log10(powers[None, :] * serving_gain[:, None]),
            throughput_bps=throughput,
            interference_mw=reference_code.interference_mw(powers, gain_to_ues,
                                                           self.adjacency[:, ue_cells]),
            rate_loss_bps=np.zeros_like(throughput),
            neighbour_ue_counts=self.adjacency.astype(np.int64) @ self.ue_counts(),
            meets_threshold=throughput >= cfg.throughput_threshold_bps,
        )

    def neighbour_ue_count(self, cell: int) -> int:
        """UEs served by the BSs adjacent to ``cell`` (the ones the UAV interferes with)."""
        return int(self.tables.neighbour_ue_counts[cell])
