"""Chapter 9's exercises: the wind experiment of section 4.6.

Which cells look alike to a learner at a given hop count (the features of eq. (11)), which
neighbour a gust pushes the UAV into, and where a policy that copies the expert lands when a
late gust pushes it into a cell that looks like the expert's.
"""

from __future__ import annotations

import numpy as np

from ...env import UAVEnv
from ...expert import OptimalExpert
from ...world import MOVES
from ..checker import Exercise, equal, register


def feature_twins(cell: int, hops: int, *, env: UAVEnv) -> list[int]:
    """The cells whose features at ``hops`` hops equal ``cell``'s at every power (eq. (11)),
    in increasing order (``cell`` among them)."""
    values = env.features.values
    return [c for c in range(env.config.n_cells)
            if np.array_equal(values[c, int(hops)], values[int(cell), int(hops)])]


def gust_cell(cell: int, direction: str, *, env: UAVEnv) -> int:
    """The cell a gust blowing towards ``direction`` (a move name) pushes the UAV into from
    ``cell``; off the grid the UAV stays (:meth:`~uavirl_edu.world.HexGrid.move`)."""
    return env.world.grid.move(int(cell), MOVES[direction])


def clone_lands(*, env: UAVEnv, expert: OptimalExpert, cell: int = 19,
                direction: str = "SE") -> int:
    """Where the expert's action from ``cell`` (on its path from the source) leads when a gust
    towards ``direction`` has pushed the UAV into the neighbour on that side first."""
    plan = expert.plan(env.config.source_cell)
    if cell not in plan.cells[:-1]:
        raise ValueError(f"cell={cell!r}: the expert's path from the source acts only in "
                         f"cells {list(plan.cells[:-1])}")
    action = int(plan.actions[plan.cells.index(cell)])
    env.reset(options={"start_cell": gust_cell(cell, direction, env=env)})
    _, _, _, _, info = env.step(action)
    return int(info["cell"])


register(Exercise(
    key="09-feature-twins",
    title="the cells that look alike to a learner at a hop count (the features of eq. (11))",
    reference=feature_twins,
    cases=[(19, 6), (2, 2), (3, 5), (1, 1), (24, 7), (5, 4), (12, 3)],
    inputs=("env",),
    compare=equal(),
    hint="compare env.features.values[c, hops] (every power) with values[cell, hops] using "
         "np.array_equal, for every cell c, and return the equal ones as a sorted list of ints "
         "(cell itself among them)",
))

register(Exercise(
    key="09-gust-cell",
    title="which neighbour a gust pushes the UAV into",
    reference=gust_cell,
    cases=[(0, "SE"), (0, "N"), (0, "S"), (12, "NW"), (12, "SW"), (24, "N"), (7, "NE")],
    inputs=("env",),
    compare=equal(),
    hint="env.world.grid.neighbour_table[cell, MOVES[direction]] is the neighbour, -1 off "
         "the grid, where the UAV stays in cell; return an int",
))

register(Exercise(
    key="09-clone-lands",
    title="where the expert's action from cell 19 leads after a late gust towards SE",
    reference=clone_lands,
    inputs=("env", "expert"),
    compare=equal(),
    hint="the expert's action in cell 19 is nominal.actions[nominal.cells.index(19)]; look up "
         "env.tables.next_cell[23, that action] (a move off the map leaves the UAV where it "
         "is); return an int",
))
