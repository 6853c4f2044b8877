"""What the radio models read of the world (RadioGeometry), and the two feature models."""

from __future__ import annotations

import numpy as np
import pytest

from uavirl_edu import SimConfig, World
from uavirl_edu.sim.models import PaperFeatures, ReferenceCodeFeatures


@pytest.fixture(scope="module")
def world():
    return World(SimConfig(n_rows=6, n_cols=7, destination_cell=40, ue_layout="random",
                           n_ues=120, ue_seed=4))


def test_neighbour_ue_pairs_are_the_ues_of_the_adjacent_bss_in_ue_order(world):
    geometry = world.geometry
    pairs = geometry.neighbour_ue_pairs()
    ue_cells = world.ue_cells
    adjacency = world.adjacency
    assert np.all(adjacency[pairs.cell, ue_cells[pairs.ue]])
    assert np.all(np.diff(pairs.ue) >= 0)
    np.testing.assert_array_equal(np.bincount(pairs.cell, minlength=geometry.n_cells),
                                  adjacency[:, ue_cells].sum(axis=1))
    np.testing.assert_array_equal(pairs.gain, world.link_gain[pairs.cell, ue_cells[pairs.ue]])
    np.testing.assert_array_equal(geometry.neighbour_ue_counts(),
                                  adjacency[:, ue_cells].sum(axis=1))


def test_sum_by_cell_adds_each_cells_pairs_column_by_column(world):
    pairs = world.geometry.neighbour_ue_pairs()
    values = np.column_stack([np.ones(len(pairs.ue)), pairs.ue.astype(float)])
    summed = pairs.sum_by_cell(values, world.grid.n_cells)
    assert summed.shape == (world.grid.n_cells, 2)
    for cell in (0, 17, 41):
        mine = pairs.cell == cell
        np.testing.assert_array_equal(summed[cell], [mine.sum(), pairs.ue[mine].sum()])


def test_the_paper_features_lie_in_their_bounds(world):
    table = PaperFeatures().table(world.config, world.hop_distance_to_destination,
                                  world.tables)
    assert table.values.shape == (world.grid.n_cells, world.config.hop_limit + 1,
                                  world.config.n_powers, 5)
    assert np.all(table.values >= np.array(table.low))
    assert np.all(table.values <= np.array(table.high))


def test_the_reference_code_features_do_not_depend_on_the_hop_count(world):
    table = ReferenceCodeFeatures().table(world.config, world.hop_distance_to_destination,
                                          world.tables)
    assert np.all(table.values == table.values[:, :1])
    assert np.all(table.values >= np.array(table.low))
    assert np.all(table.values <= np.array(table.high))
