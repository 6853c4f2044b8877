"""Chapter 1's exercises: the simulator of sections 2 and 4.1 and the MDP's actions
(section 3.1)."""

from __future__ import annotations

from ...sim.env import UAVEnv, encode_action
from ...sim.world import HexGrid
from ..checker import Exercise, equal, register

register(Exercise(
    key="01-joint-action",
    title="the joint action id of a (move, power index) pair, as UAVEnv encodes it",
    reference=lambda move, power_index: encode_action(move, power_index),
    cases=[(0, 0), (1, 5), (5, 0), (0, 5), (3, 2), (5, 5), (2, 4)],
    hidden_cases=[(4, 3), (2, 0), (1, 1)],
    compare=equal(),
    hint="the 36 joint actions list the 6 moves at the lowest power first, then the 6 moves "
         "at the next power, and so on: how many ids come before the block of a power index, "
         "and where in its block does a move sit? (compare with encode_action and "
         "decode_action of part 4; return an int)",
))


def _neighbour(cell: int, move: int, *, grid: HexGrid) -> int:
    """The cell ``move`` leads to from ``cell``, -1 off the grid (the neighbour table)."""
    return int(grid.neighbour_table[cell, move])


register(Exercise(
    key="01-hex-neighbour",
    title="the neighbour of a hexagonal cell in the odd-q layout, -1 off the grid",
    reference=_neighbour,
    cases=[(0, 0), (0, 1), (0, 2), (0, 3), (6, 1), (6, 2), (6, 5), (12, 0), (12, 1), (12, 2),
           (12, 3), (12, 4), (12, 5), (7, 4), (4, 0), (4, 1), (20, 1), (24, 4), (19, 1)],
    hidden_cases=[(18, 0), (9, 3), (23, 5), (10, 2)],
    compare=equal(),
    inputs=("grid",),
    hint="cell = 5 * column + row and N is row + 1; odd columns sit half a cell lower than "
         "even ones, so NE and SE change the row differently in even and odd columns "
         "(compare with the neighbour table printed in part 3 of the chapter); a row or "
         "column outside 0..4 gives -1",
))


def _always_north(*, env: UAVEnv) -> tuple[int, int]:
    """Steps and final cell of an episode that flies N at the lowest power every step (in a
    fresh environment of ``env``'s configuration, so the chapter's ``env`` is left as it is)."""
    fresh = UAVEnv(env.config)
    _, info = fresh.reset()
    steps, done = 0, False
    while not done:
        _, _, terminated, truncated, info = fresh.step(encode_action(0, 0))
        steps, done = steps + 1, terminated or truncated
    return steps, int(info["cell"])


register(Exercise(
    key="01-always-north",
    title="the length and the last cell of an episode that always flies N",
    reference=_always_north,
    compare=equal(),
    inputs=("env",),
    hint="follow move N from cell 0 in the neighbour table of part 3; part 4 says what a move "
         "off the grid does to the cell and to the hops used, and when an episode that never "
         "arrives ends; answer (steps, last_cell) as two ints",
))
