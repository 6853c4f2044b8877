"""world.py: the hex grid, its neighbour map, UEs, the UAV and the radio tables."""

import math

import numpy as np
import pytest

from uavirl_edu import MOVE_NAMES, MOVES, UAV, HexGrid, SimConfig, World
from uavirl_edu.sim import channel
from uavirl_edu.sim import config as config_module
from uavirl_edu.sim.models import reference_code as rc
from uavirl_edu.sim import world as world_module

GRID_SHAPES = [(5, 5), (3, 4), (4, 3), (1, 6), (6, 1), (2, 7)]


def brute_force_adjacency(grid: HexGrid) -> np.ndarray:
    """Cells are adjacent when their centres are one apothem pair (sqrt(3) R) apart."""
    gaps = np.linalg.norm(grid.centres_m[:, None] - grid.centres_m[None], axis=2)
    return np.isclose(gaps, math.sqrt(3) * grid.radius_m)


def brute_force_hops(adjacency: np.ndarray, target: int) -> np.ndarray:
    """Hop distances by repeated expansion of the reached set (no queue)."""
    n = adjacency.shape[0]
    dist = np.full(n, -1)
    reached = np.zeros(n, dtype=bool)
    reached[target] = True
    frontier_hops = 0
    dist[target] = 0
    while True:
        grown = reached | adjacency[reached].any(axis=0)
        if grown.sum() == reached.sum():
            return dist
        frontier_hops += 1
        dist[grown & ~reached] = frontier_hops
        reached = grown


def test_default_neighbour_map_matches_the_layout():
    grid = World().grid
    assert grid.n_cells == 25
    assert grid.neighbours(0) == {"N": 1, "NE": 6, "SE": 5}
    assert grid.neighbours(24) == {"S": 23, "SW": 19}
    assert grid.neighbours(12) == {"N": 13, "NE": 18, "SE": 17, "S": 11, "SW": 7, "NW": 8}
    assert grid.neighbours(6) == {"N": 7, "NE": 11, "SE": 10, "S": 5, "SW": 0, "NW": 1}
    assert grid.cell_of(col=4, row=4) == 24 and grid.cell_of(col=1, row=0) == 5
    assert MOVE_NAMES == ("N", "NE", "SE", "S", "SW", "NW") and MOVES["SW"] == 4


def test_move_off_the_grid_stays():
    grid = World().grid
    assert grid.move(0, MOVES["S"]) == 0 and grid.move(0, MOVES["NW"]) == 0
    assert grid.move(0, MOVES["NE"]) == 6
    assert grid.neighbour_table[0, MOVES["S"]] == -1


@pytest.mark.parametrize("rows, cols", GRID_SHAPES)
def test_neighbours_match_geometry_and_are_symmetric(rows, cols):
    grid = HexGrid(rows, cols, 7.0)
    adjacency = brute_force_adjacency(grid)
    np.testing.assert_array_equal(grid.adjacency(), adjacency)
    for cell in range(grid.n_cells):
        for move, target in enumerate(grid.neighbour_table[cell]):
            if target >= 0:  # the opposite move leads back
                assert grid.neighbour_table[target, (move + 3) % 6] == cell
    # a move changes the centre by sqrt(3) R in the move's direction (N = +y)
    cell = np.flatnonzero(grid.neighbour_table[:, MOVES["N"]] >= 0)
    if cell.size:
        step = grid.centres_m[grid.neighbour_table[cell, MOVES["N"]]] - grid.centres_m[cell]
        np.testing.assert_allclose(step, [[0.0, math.sqrt(3) * 7.0]] * cell.size)


@pytest.mark.parametrize("rows, cols", GRID_SHAPES)
def test_hop_distances_match_brute_force(rows, cols):
    grid = HexGrid(rows, cols, 10.0)
    adjacency = brute_force_adjacency(grid)
    for target in range(grid.n_cells):
        np.testing.assert_array_equal(grid.hop_distances(target),
                                      brute_force_hops(adjacency, target))


def test_default_hop_distance_source_to_destination_is_six(world):
    assert world.hop_distance_to_destination[0] == 6
    assert world.hop_distance_to_destination[24] == 0


def test_hexgrid_rejects_bad_shapes():
    with pytest.raises(ValueError, match="n_rows, n_cols >= 1, got 0 and 3"):
        HexGrid(0, 3, 10.0)
    with pytest.raises(ValueError, match="radius_m = -1"):
        HexGrid(2, 2, -1.0)


def test_default_world(world):
    counts = world.ue_counts()
    assert len(world.base_stations) == 25 and counts.sum() == 75
    assert len(world.user_equipments) == 75
    assert counts[0] == 0 and counts[24] == 0
    inner = counts[1:24]
    assert inner.max() >= 3 * inner.min()  # uneven density: dense and sparse cells
    np.testing.assert_allclose([bs.position_m for bs in world.base_stations],
                               world.grid.centres_m)
    neighbour = world.tables.neighbour_ue_counts
    np.testing.assert_array_equal(neighbour, world.grid.adjacency().astype(int) @ counts)
    assert world.neighbour_ue_count(0) == counts[[1, 5, 6]].sum()


def random_config(seed=0, n_ues=75, **kw):
    return SimConfig(ue_layout="random", ue_seed=seed, n_ues=n_ues, **kw)


@pytest.mark.parametrize("seed, n_ues", [(0, 75), (3, 40), (7, 200), (1, 0)])
def test_random_layout_deterministic_per_seed(seed, n_ues):
    a, b = World(random_config(seed, n_ues)), World(random_config(seed, n_ues))
    np.testing.assert_array_equal(a.ue_positions_m, b.ue_positions_m)
    assert a.ue_positions_m.shape == (n_ues, 2)
    assert a.ue_counts().sum() == n_ues
    assert a.ue_counts()[0] == 0 and a.ue_counts()[24] == 0


def test_random_layout_differs_between_seeds_and_is_uneven():
    a, b = World(random_config(0)), World(random_config(1))
    assert not np.array_equal(a.ue_positions_m, b.ue_positions_m)
    counts = a.ue_counts()[1:24]
    assert counts.max() >= 2 * counts.mean()  # Gamma(0.6) cell weights: a few dense cells
    assert counts.std() > 0.5 * counts.mean()


def test_random_layout_on_another_grid_keeps_source_and_destination_empty():
    cfg = random_config(2, 30, n_rows=3, n_cols=4, source_cell=5, destination_cell=11)
    counts = World(cfg).ue_counts()
    assert counts.sum() == 30 and counts[5] == 0 and counts[11] == 0


def test_ues_are_served_by_their_nearest_bs():
    world = World(random_config(4))
    gaps = np.linalg.norm(world.ue_positions_m[:, None] - world.grid.centres_m[None], axis=2)
    np.testing.assert_array_equal(world.ue_cells, gaps.argmin(axis=1))
    for ue in world.user_equipments:
        assert ue.serving_cell == gaps[ue.ue_id].argmin() and ue.power_mw == 2.0


def test_radio_tables_match_the_channel_functions(world):
    """Brute force eq. (4)-(7) for every cell and power of the default world."""
    cfg, env = world.config, world.config.environment
    centres, adjacency = world.grid.centres_m, world.grid.adjacency()
    ue_cells = world.ue_cells
    for cell in range(world.grid.n_cells):
        def gain(bs):
            loss = channel.path_loss_db(cfg.altitude_m, np.linalg.norm(centres[cell] - centres[bs]),
                                        cfg.frequency_hz, env.c1, env.c2, env.eta_los_db,
                                        env.eta_nlos_db)
            return channel.channel_gain(loss, cfg.antenna_gain)
        for p, power in enumerate(cfg.powers_mw):
            snr = channel.snr_per_rb(power, gain(cell), cfg.noise_dbm, cfg.n_resource_blocks)
            assert world.tables.snr_db[cell, p] == pytest.approx(10 * np.log10(snr))
            assert world.tables.throughput_bps[cell, p] == pytest.approx(
                channel.throughput_bps(snr, cfg.rb_bandwidth_hz, cfg.n_resource_blocks))
            interference = sum(channel.interference_per_ue_mw(power, gain(ue_cell),
                                                              cfg.n_resource_blocks)
                               for ue_cell in ue_cells if adjacency[cell, ue_cell])
            assert world.tables.interference_mw[cell, p] == pytest.approx(interference)


def test_radio_tables_monotone_in_power():
    tables = World().tables
    assert np.all(np.diff(tables.throughput_bps, axis=1) > 0)
    ratio = tables.interference_mw / np.asarray(World().config.powers_mw)
    np.testing.assert_allclose(ratio, ratio[:, :1] * np.ones_like(ratio))
    assert np.all(np.diff(tables.rate_loss_bps, axis=1) >= 0)
    assert tables.meets_threshold.all()  # the default threshold is below every rate
    strict = World(SimConfig(throughput_threshold_bps=12e6)).tables
    assert strict.meets_threshold.any() and not strict.meets_threshold.all()


def test_los_channel_gives_more_throughput_than_probabilistic():
    prob, los = World().tables, World(SimConfig(channel="los")).tables
    assert np.all(los.throughput_bps >= prob.throughput_bps)
    assert np.all(los.interference_mw >= prob.interference_mw)


def test_uav_reset_and_fly():
    uav = UAV(cell=0, altitude_m=50.0)
    uav.reset(3, power_index=2)
    uav.fly(4, 5)
    uav.fly(9, 1)
    assert (uav.cell, uav.power_index, uav.hops) == (9, 1, 2)
    assert uav.path == [3, 4, 9] and uav.powers == [2, 5, 1]


def test_ue_mobility_is_seeded_and_updates_tables():
    def moved(seed):
        world = World(random_config(5))
        world.move_ues(np.random.default_rng(seed))
        return world
    a, b, c = moved(1), moved(1), moved(2)
    np.testing.assert_array_equal(a.ue_positions_m, b.ue_positions_m)
    assert not np.array_equal(a.ue_positions_m, c.ue_positions_m)
    still = World(random_config(5))
    assert not np.array_equal(a.ue_positions_m, still.ue_positions_m)
    assert not np.array_equal(a.tables.rate_loss_bps, still.tables.rate_loss_bps)
    lo = a.grid.centres_m.min(axis=0) - a.grid.radius_m
    hi = a.grid.centres_m.max(axis=0) + a.grid.radius_m
    assert np.all((a.ue_positions_m >= lo) & (a.ue_positions_m <= hi))


# -- worlds that grow linearly with the grid ------------------------------------------------

def brute_force_neighbour_table(grid: HexGrid) -> np.ndarray:
    """Move m from c reaches the cell whose centre lies sqrt(3) R away in the move's direction."""
    angles = np.radians([90.0, 30.0, -30.0, -90.0, -150.0, 150.0])  # N, NE, SE, S, SW, NW
    table = np.full((grid.n_cells, 6), -1)
    for m, angle in enumerate(angles):
        targets = grid.centres_m + math.sqrt(3) * grid.radius_m * np.array(
            [math.cos(angle), math.sin(angle)])
        gaps = np.linalg.norm(targets[:, None] - grid.centres_m[None], axis=2)
        hit = gaps.min(axis=1) < 1e-6 * grid.radius_m
        table[hit, m] = gaps.argmin(axis=1)[hit]
    return table


def block_of(table: np.ndarray, grid: HexGrid, col0: int, row0: int, rows: int,
             cols: int) -> np.ndarray:
    """The neighbour table of the rows x cols block of ``grid`` from (col0, row0), in the
    block's own cell ids (targets outside the block are -1)."""
    cells = np.array([grid.cell_of(col0 + c, row0 + r) for c in range(cols) for r in range(rows)])
    col, row = np.divmod(table[cells], grid.n_rows)
    inside = ((table[cells] >= 0) & (col >= col0) & (col < col0 + cols)
              & (row >= row0) & (row < row0 + rows))
    return np.where(inside, rows * (col - col0) + (row - row0), -1)


@pytest.mark.parametrize("rows, cols", GRID_SHAPES + [(9, 8), (8, 9)])
def test_neighbour_table_matches_brute_force(rows, cols):
    grid = HexGrid(rows, cols, 7.0)
    np.testing.assert_array_equal(grid.neighbour_table, brute_force_neighbour_table(grid))


@pytest.mark.parametrize("col0, row0", [(0, 0), (0, 93), (50, 37), (92, 0), (92, 93)])
def test_100x100_neighbour_table_equals_brute_force_on_its_blocks(col0, row0):
    """A block starting at an even column is a small grid of its own (same column parity)."""
    big = HexGrid(100, 100, 10.0)
    small = HexGrid(7, 8, 10.0)
    np.testing.assert_array_equal(block_of(big.neighbour_table, big, col0, row0, 7, 8),
                                  brute_force_neighbour_table(small))


def test_60x60_env_builds_with_consistent_tables():
    from uavirl_edu import UAVEnv

    cfg = SimConfig(n_rows=60, n_cols=60, destination_cell=3599, ue_layout="random",
                    n_ues=3 * 3600, hop_limit=12)
    env = UAVEnv(cfg)
    world, table = env.world, env.world.grid.neighbour_table
    assert env.features.values.shape == (3600, 13, 6, 5)
    assert env.tables.next_cell.shape == (3600, 36)
    for name in ("snr_db", "throughput_bps", "interference_mw", "rate_loss_bps"):
        assert np.all(np.isfinite(getattr(world.tables, name))), name
    # hop distances are shortest paths: 0 at the target, else 1 + the nearest neighbour's
    dist = world.hop_distance_to_destination
    assert dist[3599] == 0 and np.all(dist >= 0)
    nearest = np.where(table >= 0, dist[np.maximum(table, 0)], np.iinfo(np.int64).max).min(axis=1)
    others = np.arange(3600) != 3599
    np.testing.assert_array_equal(dist[others], nearest[others] + 1)
    # every UE counts once for each cell next to its BS
    ue_cells = world.ue_cells
    assert world.tables.neighbour_ue_counts.sum() == (table[ue_cells] >= 0).sum()


def test_nearest_cell_matches_brute_force_for_points_anywhere():
    grid = HexGrid(20, 25, 10.0)
    rng = np.random.default_rng(0)
    lo, hi = grid.centres_m.min(axis=0), grid.centres_m.max(axis=0)
    inside = rng.uniform(lo - 15.0, hi + 15.0, (1000, 2))
    far = rng.uniform(lo - 2000.0, hi + 2000.0, (300, 2))
    a, b = rng.integers(grid.n_cells, size=(2, 300))
    midpoints = (grid.centres_m[a] + grid.centres_m[b]) / 2  # ties between two centres
    edges = (grid.centres_m + grid.centres_m[np.maximum(grid.neighbour_table[:, 1], 0)]) / 2
    points = np.vstack([inside, far, midpoints, edges, grid.centres_m])
    gaps = np.linalg.norm(points[:, None] - grid.centres_m[None], axis=2)
    np.testing.assert_array_equal(grid.nearest_cell(points), gaps.argmin(axis=1))
    with pytest.raises(ValueError, match="points_m"):
        grid.nearest_cell([[0.0, np.nan]])


@pytest.mark.parametrize("radio_model", ["paper", "reference-code"])
def test_radio_tables_match_the_dense_computation(radio_model):
    """Per-neighbour tables equal the all-cells x all-UEs sums on an uneven 8x7 world."""
    cfg = random_config(6, 300, n_rows=8, n_cols=7, destination_cell=55,
                        radio_model=radio_model)
    world = World(cfg)
    centres, ue_cells = world.grid.centres_m, world.ue_cells
    on_neighbour = world.adjacency[:, ue_cells]  # [cell, ue]
    powers = np.asarray(cfg.powers_mw)
    np.testing.assert_array_equal(world.tables.neighbour_ue_counts, on_neighbour.sum(axis=1))
    if radio_model == "paper":
        gain = np.where(on_neighbour, world.link_gain[:, ue_cells], 0.0)
        expected = gain.sum(axis=1)[:, None] * powers / cfg.n_resource_blocks
    else:
        gaps = np.linalg.norm(centres[:, None] - world.ue_positions_m[None], axis=2)
        gain = rc.channel_gain(np.hypot(cfg.altitude_m, gaps), cfg.antenna_gain)
        expected = np.where(on_neighbour, gain, 0.0).sum(axis=1)[:, None] * powers
    np.testing.assert_allclose(world.tables.interference_mw, expected, rtol=1e-12)


def test_link_gains_are_the_dense_matrix_on_and_next_to_the_diagonal(world):
    dense, table = world.link_gain, world.grid.neighbour_table
    np.testing.assert_array_equal(world.serving_link_gain, np.diag(dense))
    cell, move = np.nonzero(table >= 0)
    np.testing.assert_array_equal(world.neighbour_link_gain[cell, move],
                                  dense[cell, table[cell, move]])
    assert np.all(world.neighbour_link_gain[table < 0] == 0.0)


@pytest.mark.parametrize("cfg", [SimConfig(), SimConfig.from_model_preset("reference-code"),
                                 random_config(3, 60, ue_mobility=True)])
def test_building_and_stepping_never_uses_the_dense_matrices(cfg, monkeypatch):
    from uavirl_edu import UAVEnv

    def refuse(*args):
        raise AssertionError("a dense n_cells x n_cells matrix was built")
    monkeypatch.setattr(HexGrid, "adjacency", refuse)
    monkeypatch.setattr(World, "link_gain", property(refuse))
    env = UAVEnv(cfg)
    env.reset(seed=0)
    env.step(0)


def test_dense_conveniences_refuse_grids_beyond_the_memory_bound(monkeypatch):
    with pytest.raises(ValueError, match=r"HexGrid.adjacency\(\) would need 7.5 GiB.*"
                                         "MAX_TABLE_BYTES = 2.0 GiB"):
        HexGrid(300, 300, 10.0).adjacency()
    monkeypatch.setattr(world_module, "MAX_TABLE_BYTES", 25 * 25 * 8 - 1)
    world = World()
    assert world.adjacency.shape == (25, 25)  # 625 bytes of bools still fit
    with pytest.raises(ValueError, match=r"World.link_gain would need 4.9 KiB"):
        world.link_gain


def test_non_finite_radio_tables_name_the_fields(monkeypatch):
    """Outside PHYSICAL_RANGES (widened here) the world itself refuses inf or NaN tables."""
    monkeypatch.setitem(config_module.PHYSICAL_RANGES, "noise_dbm",
                        config_module.PhysicalRange(-200.0, 1e7, "dBm", "widened"))
    with pytest.raises(ValueError, match=r"noise_dbm = 1000000.0.*World.tables.snr_db finite"):
        World(SimConfig(noise_dbm=1e6))
