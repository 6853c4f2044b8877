"""Chapter 9's exercises: the wind experiment of section 4.6.

Which cells look alike to a learner at a given hop count (the features of eq. (11)), which
neighbour a gust pushes the UAV into, and where a policy that copies the expert lands when a
gust pushes it off the expert's path (into a cell that may look like the expert's).
"""

from __future__ import annotations

import numpy as np

from ...sim.env import UAVEnv
from ...expert import OptimalExpert
from ...sim.world import MOVES
from ..checker import Exercise, equal, register


def feature_twins(cell: int, hops: int, *, env: UAVEnv) -> list[int]:
    """The cells whose features at ``hops`` hops equal ``cell``'s at every power (eq. (11)),
    in increasing order (``cell`` among them)."""
    values = env.features.values
    return [c for c in range(env.config.n_cells)
            if np.array_equal(values[c, int(hops)], values[int(cell), int(hops)])]


def gust_cell(cell: int, direction: str, *, env: UAVEnv) -> int:
    """The cell a gust blowing towards ``direction`` (a move name) pushes the UAV into from
    ``cell``; off the grid the UAV stays (:meth:`~uavirl_edu.sim.world.HexGrid.move`)."""
    return env.world.grid.move(int(cell), MOVES[direction])


def clone_lands(cell: int, direction: str, *, env: UAVEnv, expert: OptimalExpert) -> int:
    """Where the expert's action from ``cell`` (on its path from the source) leads when a gust
    towards ``direction`` has pushed the UAV into the neighbour on that side first: what a
    policy that copies the expert plays in a look-alike cell (the transition table)."""
    plan = expert.plan(env.config.source_cell)
    if cell not in plan.cells[:-1]:
        raise ValueError(f"cell = {cell!r} is invalid: the expert's path from the source acts "
                         f"only in cells {list(plan.cells[:-1])}")
    action = int(plan.actions[plan.cells.index(cell)])
    return int(env.tables.next_cell[gust_cell(cell, direction, env=env), action])


register(Exercise(
    key="09-feature-twins",
    title="the cells that look alike to a learner at a hop count (the features of eq. (11))",
    reference=feature_twins,
    cases=[(19, 6), (2, 2), (3, 5), (1, 1), (24, 7), (5, 4), (12, 3)],
    hidden_cases=[(7, 2), (16, 4)],
    inputs=("env",),
    compare=equal(),
    hint="a learner sees a state only through its features, at every power it might use: "
         "two cells look alike at a hop count when their whole feature rows agree exactly, "
         "not just nearly; return the look-alikes as a sorted list of ints, the cell itself "
         "among them",
))

register(Exercise(
    key="09-gust-cell",
    title="which neighbour a gust pushes the UAV into",
    reference=gust_cell,
    cases=[(0, "SE"), (0, "N"), (0, "S"), (12, "NW"), (12, "SW"), (24, "N"), (7, "NE")],
    hidden_cases=[(6, "S"), (18, "NE")],
    inputs=("env",),
    compare=equal(),
    hint="a direction name is a move: its index is its place in MOVE_NAMES, and the grid's "
         "neighbour table gives the neighbour on that side, with a special value off the map, "
         "where the UAV stays put; return an int",
))

register(Exercise(
    key="09-clone-lands",
    title="where the expert's action from a cell of its path leads after a gust pushed the UAV",
    reference=clone_lands,
    cases=[(19, "SE"), (0, "N"), (3, "N"), (9, "S"), (14, "NW"), (2, "SW"), (1, "NE")],
    inputs=("env", "expert"),
    compare=equal(),
    hint="two steps: first where the gust puts the UAV (your exercise 2), then where the "
         "action the expert chose in the cell it was blown out of leads from there; the "
         "transition table answers the second, off the map included; return an int",
))
