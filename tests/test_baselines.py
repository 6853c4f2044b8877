"""baselines.fewest_turn_moves: a shortest path with the fewest turns, checked by brute force."""

import itertools

import pytest

from uavirl_edu import HexGrid, World
from uavirl_edu.baselines import fewest_turn_moves


def turns(moves, heading=None):
    headings = ([] if heading is None else [heading]) + list(moves)
    return sum(a != b for a, b in zip(headings, headings[1:]))


def end_cell(grid, start, moves):
    """The cell reached by ``moves``, or -1 if one of them leaves the grid."""
    cell = start
    for move in moves:
        cell = int(grid.neighbour_table[cell, move])
        if cell < 0:
            return -1
    return cell


def all_shortest_paths(grid, start, goal):
    """Every sequence of on-grid moves of the shortest length from ``start`` to ``goal``."""
    length = int(grid.hop_distances(goal)[start])
    return [list(moves) for moves in itertools.product(range(6), repeat=length)
            if end_cell(grid, start, moves) == goal]


def test_default_route_is_six_hops_with_the_fewest_turns():
    grid = World().grid
    moves = fewest_turn_moves(grid, 0, 24)
    candidates = all_shortest_paths(grid, 0, 24)  # brute force over all 6^6 move sequences
    assert len(moves) == 6 and moves in candidates
    assert turns(moves) == min(turns(c) for c in candidates) == 1


@pytest.mark.parametrize("rows, cols, start, goal, heading", [
    (5, 5, 5, 24, None), (5, 5, 24, 0, None), (5, 5, 0, 24, 3), (3, 4, 0, 11, None),
    (4, 3, 3, 8, 1), (5, 5, 12, 12, None),
])
def test_fewest_turns_against_brute_force(rows, cols, start, goal, heading):
    grid = HexGrid(rows, cols, 10.0)
    moves = fewest_turn_moves(grid, start, goal, last_move=heading)
    candidates = all_shortest_paths(grid, start, goal)
    assert moves in candidates
    assert turns(moves, heading) == min(turns(c, heading) for c in candidates)


def test_unreachable_goal():
    grid = HexGrid(1, 2, 10.0)
    grid.neighbour_table[:] = -1  # cut the only edge
    with pytest.raises(ValueError, match="goal cell 1 cannot be reached from cell 0"):
        fewest_turn_moves(grid, 0, 1)


# -- the baseline policies of section 4.5 ----------------------------------------------------
import numpy as np  # noqa: E402

from uavirl_edu import decode_action, rollout  # noqa: E402
from uavirl_edu.sim.policies import RandomPolicy
from uavirl_edu.baselines import ShortestPathPolicy  # noqa: E402


@pytest.mark.parametrize("start_cell", [0, 5])  # the source and the wind scenario's cell
def test_shortest_path_policy_flies_six_hops_with_the_fewest_turns(env, start_cell):
    traj = rollout(env, ShortestPathPolicy(env, random_state=0), start_cell=start_cell)
    moves = [decode_action(int(a))[0] for a in traj.acts]
    candidates = all_shortest_paths(env.world.grid, start_cell, env.config.destination_cell)
    assert traj.terminal and len(traj) == 6
    assert moves in candidates
    assert turns(moves) == min(turns(c) for c in candidates)


def test_shortest_path_policy_draws_random_powers_on_a_fixed_route(env):
    trajs = [rollout(env, ShortestPathPolicy(env, random_state=seed)) for seed in range(10)]
    assert len({tuple(t.cells) for t in trajs}) == 1  # the route ignores the power draws
    assert {p for t in trajs for p in t.power_indices[1:]} == set(range(6))
    fixed = rollout(env, ShortestPathPolicy(env, power_index=2, random_state=0))
    assert set(fixed.power_indices[1:]) == {2}


def test_shortest_path_policy_is_seeded_and_replans_after_a_reset(env):
    policy = ShortestPathPolicy(env, random_state=3)
    first = rollout(env, policy, start_cell=5)
    again = rollout(env, policy)  # hops == 0 again: the heading of the last episode is dropped
    assert again.cells == rollout(env, ShortestPathPolicy(env, random_state=0)).cells
    np.testing.assert_array_equal(
        first.acts, rollout(env, ShortestPathPolicy(env, random_state=3), start_cell=5).acts)


def test_shortest_path_policy_rejects_a_bad_power(env):
    with pytest.raises(ValueError, match=r"power_index = 6.*None or 0\.\.5"):
        ShortestPathPolicy(env, power_index=6)


def test_random_policy_makes_random_valid_moves_and_powers(env):
    policy = RandomPolicy(env, random_state=0)
    moves, powers = set(), set()
    for seed in range(30):
        traj = rollout(env, policy, seed=seed)
        assert all(env.world.adjacency[a, b] for a, b in zip(traj.cells, traj.cells[1:]))
        for action in traj.acts:
            move, power = decode_action(int(action))
            moves.add(move)
            powers.add(power)
    assert moves == set(range(6)) and powers == set(range(6))


def test_random_policy_is_seeded(env):
    a, b = (rollout(env, RandomPolicy(env, random_state=7)).acts for _ in range(2))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, rollout(env, RandomPolicy(env, random_state=8)).acts)
