"""Chapter 9's exercises: look-alike cells at any hop count, the gust's cell, a late gust."""

from __future__ import annotations

import numpy as np
import pytest

from uavirl_edu import MOVE_NAMES, lab
from uavirl_edu.lab.chapters.ch09_unseen_states import clone_lands, feature_twins, gust_cell


@pytest.fixture(scope="module")
def setup(env, expert):
    return env, expert


def test_feature_twins(setup, capsys):
    env, _ = setup
    values = env.features.values
    assert feature_twins(0, 0, env=env) == [0, 5]
    assert feature_twins(19, 6, env=env) == [19, 23]

    def twins(cell, hops):
        return [c for c in range(values.shape[0])
                if np.array_equal(values[c, hops], values[cell, hops])]

    assert lab.check("09-feature-twins", twins, env=env).solved
    assert lab.check("09-feature-twins", lambda cell, hops: [0, 5], env=env
                     ).status in ("not yet right", "malformed")
    assert lab.check("09-feature-twins", lambda cell, hops: cell.missing, env=env
                     ).status == "malformed"
    assert lab.check("09-feature-twins", [0, 5], env=env).status == "malformed"
    assert lab.check("09-feature-twins", None, env=env).status == "not solved yet"
    assert "Traceback" not in capsys.readouterr().out


def test_gust_cell(setup):
    env, _ = setup
    def mine(cell, direction):
        target = int(env.world.grid.neighbour_table[cell, MOVE_NAMES.index(direction)])
        return cell if target < 0 else target
    assert lab.check("09-gust-cell", mine, env=env).solved
    assert gust_cell(19, "SE", env=env) == 23


def test_clone_lands_after_a_late_gust(setup):
    env, expert = setup
    plan = expert.plan(env.config.source_cell)
    action = plan.actions[plan.cells.index(19)]
    truth = int(env.tables.next_cell[gust_cell(19, "SE", env=env), action])
    assert clone_lands(env=env, expert=expert) == truth
    assert lab.check("09-clone-lands", truth, env=env, expert=expert).solved
    # the paper's gust (first action, cell 5) is not this exercise's answer
    first_from_5 = int(env.tables.next_cell[5, plan.actions[0]])
    if first_from_5 != truth:
        assert lab.check("09-clone-lands", first_from_5, env=env, expert=expert
                         ).status == "not yet right"
    assert lab.check("09-clone-lands", "23", env=env, expert=expert).status == "malformed"
    with pytest.raises(ValueError, match="cell=7"):
        clone_lands(env=env, expert=expert, cell=7)
