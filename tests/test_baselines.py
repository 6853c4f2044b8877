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
