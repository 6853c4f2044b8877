"""Chapter 9's exercises: look-alike cells at any hop count, the gust's cell, where a copied action
lands."""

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
    # a plausible wrong answer: the neighbour table's -1 off the map kept
    assert lab.check("09-gust-cell", lambda cell, direction: int(
        env.world.grid.neighbour_table[cell, MOVE_NAMES.index(direction)]), env=env
    ).status == "not yet right"
    assert gust_cell(19, "SE", env=env) == 23


def test_clone_lands_after_a_gust(setup):
    env, expert = setup
    plan = expert.plan(env.config.source_cell)
    names = list(MOVE_NAMES)

    def pushed(cell, direction):
        target = int(env.world.grid.neighbour_table[cell, names.index(direction)])
        return cell if target < 0 else target

    def mine(cell, direction):
        action = plan.actions[plan.cells.index(cell)]
        return int(env.tables.next_cell[pushed(cell, direction), action])

    assert clone_lands(19, "SE", env=env, expert=expert) == 23
    assert lab.check("09-clone-lands", mine, env=env, expert=expert).solved
    # plausible wrong answers: the cell the gust pushed into, and the expert's own next cell
    assert lab.check("09-clone-lands", pushed, env=env, expert=expert).status == "not yet right"
    assert lab.check("09-clone-lands", lambda cell, direction: plan.cells[
        plan.cells.index(cell) + 1], env=env, expert=expert).status == "not yet right"
    assert lab.check("09-clone-lands", 23, env=env, expert=expert).status == "malformed"
    with pytest.raises(ValueError, match="cell = 7"):
        clone_lands(7, "N", env=env, expert=expert)
