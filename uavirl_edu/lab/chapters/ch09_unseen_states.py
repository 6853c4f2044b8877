"""Chapter 9's exercises: the wind experiment of section 4.6.

Which cells look like the source to a learner at hop 0 (the features of eq. (11)), which
neighbour a gust pushes the UAV into, and where a policy that plays the expert's first action
from the source lands when it starts in the gust's cell.
"""

from __future__ import annotations

import numpy as np

from ...env import UAVEnv
from ...expert import OptimalExpert
from ...world import MOVES
from ..checker import Exercise, equal, register


def _feature_twins(*, env: UAVEnv) -> list[int]:
    """The cells whose hop-0 features equal the source cell's at every power."""
    values = env.features.values
    source = env.config.source_cell
    return [c for c in range(env.config.n_cells) if np.array_equal(values[c, 0], values[source, 0])]


def gust_cell(cell: int, direction: str, *, env: UAVEnv) -> int:
    """The cell a gust blowing towards ``direction`` (a move name) pushes the UAV into from
    ``cell``; off the grid the UAV stays (:meth:`~uavirl_edu.world.HexGrid.move`)."""
    return env.world.grid.move(int(cell), MOVES[direction])


def _clone_lands(*, env: UAVEnv, expert: OptimalExpert, wind_cell: int = 5) -> int:
    """The cell reached from ``wind_cell`` by the expert's first action from the source."""
    first = expert.plan(env.config.source_cell).actions[0]
    env.reset(options={"start_cell": wind_cell})
    _, _, _, _, info = env.step(int(first))
    return int(info["cell"])


register(Exercise(
    key="09-feature-twins",
    title="the cells that look like the source cell at hop 0 (the features of eq. (11))",
    reference=_feature_twins,
    inputs=("env",),
    compare=equal(),
    hint="compare env.features.values[c, 0] (every power at hop 0) with the source's "
         "values[0, 0] using np.array_equal, for every cell c, and list the equal ones in order",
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
    title="where the expert's first action from the source leads from the gust's cell",
    reference=_clone_lands,
    inputs=("env", "expert"),
    compare=equal(),
    hint="take a = expert.plan(0).actions[0] and look up env.tables.next_cell[5, a] (or reset "
         "the environment in cell 5 and step it); return an int",
))
