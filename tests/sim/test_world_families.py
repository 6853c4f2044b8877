"""world_families.py: seeded families of unseen worlds, each a validated SimConfig."""

import numpy as np
import pytest

from uavirl_edu import SimConfig, UAVEnv
from uavirl_edu.expert import OptimalExpert
from uavirl_edu.sim.world_families import (FAMILIES, HOP_SLACK, MIN_ENDPOINT_HOPS, UES_PER_CELL,
                                           endpoint_hops, unseen_worlds)

PAPER = SimConfig()


def test_the_paper_fixes_the_density_and_the_hop_slack():
    assert UES_PER_CELL == 3  # 75 UEs over 25 cells
    assert endpoint_hops(PAPER) == 6 and HOP_SLACK == 2  # hop limit 8 = 6 + 2


@pytest.mark.parametrize("family", FAMILIES)
def test_each_world_is_a_valid_world_with_room_to_arrive(family):
    worlds = unseen_worlds(family, 20, seed=3)
    assert all(isinstance(w, SimConfig) for w in worlds)
    for world in worlds:
        assert world.hop_limit == endpoint_hops(world) + HOP_SLACK
        assert world != PAPER
        assert world.replace() == world  # it passes SimConfig's validation again
    env = UAVEnv(worlds[0])  # the first one builds and has an exact expert
    expert = OptimalExpert().fit(env)
    assert np.isfinite(expert.value_[worlds[0].source_cell, 0])


@pytest.mark.parametrize("family", FAMILIES)
def test_a_family_is_reproducible_from_its_seed_world_by_world(family):
    assert unseen_worlds(family, 5, seed=7) == unseen_worlds(family, 5, seed=7)
    assert unseen_worlds(family, 8, seed=7)[:5] == unseen_worlds(family, 5, seed=7)
    assert unseen_worlds(family, 5, seed=7) != unseen_worlds(family, 5, seed=8)


def test_new_ue_layouts_keep_everything_else_of_the_paper():
    worlds = unseen_worlds("ue_layouts", 30)
    assert len({w.ue_seed for w in worlds}) == 30
    for world in worlds:
        assert world.ue_layout == "random" and world.n_ues == PAPER.n_ues
        assert world.replace(ue_layout="reference", ue_seed=0) == PAPER


def test_other_endpoints_are_far_enough_and_never_the_papers():
    worlds = unseen_worlds("endpoints", 100)
    pairs = {(w.source_cell, w.destination_cell) for w in worlds}
    assert (PAPER.source_cell, PAPER.destination_cell) not in pairs and len(pairs) > 50
    for world in worlds:
        assert endpoint_hops(world) >= MIN_ENDPOINT_HOPS
        assert world.ue_layout == "reference" and (world.n_rows, world.n_cols) == (5, 5)


@pytest.mark.parametrize("family, size", [("grid_7x7", 7), ("grid_10x10", 10)])
def test_larger_grids_keep_the_papers_density_corner_to_corner(family, size):
    for world in unseen_worlds(family, 10):
        assert (world.n_rows, world.n_cols) == (size, size)
        assert world.n_ues == UES_PER_CELL * size * size
        assert (world.source_cell, world.destination_cell) == (0, size * size - 1)
        assert world.ue_layout == "random"


@pytest.mark.parametrize("kwargs, message", [
    ({"family": "mars"}, "family = 'mars' is invalid: expected one of"),
    ({"family": 3}, "family = 3 is invalid"),
    ({"n_worlds": 0}, "n_worlds = 0 is invalid: expected an integer >= 1"),
    ({"n_worlds": 2.5}, "n_worlds = 2.5 is invalid"),
    ({"n_worlds": True}, "n_worlds = True is invalid"),
    ({"seed": -1}, "seed = -1 is invalid: expected an integer >= 0"),
    ({"seed": "0"}, "seed = '0' is invalid"),
])
def test_bad_arguments_name_the_parameter(kwargs, message):
    arguments = {"family": "ue_layouts", "n_worlds": 2, "seed": 0, **kwargs}
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        unseen_worlds(**arguments)
