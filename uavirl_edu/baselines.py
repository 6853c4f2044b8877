"""Baselines of section 4.5: the shortest path with the fewest turns, and the random policy
(:class:`~uavirl_edu.sim.policies.RandomPolicy`, with the other policies)."""

from __future__ import annotations

import heapq
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .sim.env import UAVEnv, encode_action
from .sim.world import HexGrid

__all__ = ["fewest_turn_moves", "ShortestPathPolicy"]


def fewest_turn_moves(grid: HexGrid, start: int, goal: int,
                      last_move: int | None = None) -> list[int]:
    """Moves of a shortest path from ``start`` to ``goal`` with the fewest changes of heading.

    Dijkstra over (cell, heading) with cost (hops, turns) in lexicographic order, which is the
    paper's "shortest path with minimum yaw". ``last_move`` is the current heading (None:
    the first move is free).
    """
    if start == goal:
        return []
    first = -1 if last_move is None else last_move
    best: dict[tuple[int, int], tuple[int, int]] = {(start, first): (0, 0)}
    parent: dict[tuple[int, int], tuple[int, int]] = {}
    queue: list[tuple[int, int, int, int]] = [(0, 0, start, first)]
    while queue:
        hops, turns, cell, heading = heapq.heappop(queue)
        if best.get((cell, heading)) != (hops, turns):
            continue
        if cell == goal:
            moves = []
            node = (cell, heading)
            while node in parent:
                moves.append(node[1])
                node = parent[node]
            return moves[::-1]
        for move, nxt in enumerate(grid.neighbour_table[cell]):
            if nxt < 0:
                continue
            cost = (hops + 1, turns + int(heading not in (-1, move)))
            key = (int(nxt), move)
            if key not in best or cost < best[key]:
                best[key] = cost
                parent[key] = (cell, heading)
                heapq.heappush(queue, (*cost, int(nxt), move))
    raise ValueError(f"goal cell {goal} cannot be reached from cell {start}")


class ShortestPathPolicy:
    """Fly the fewest-turn shortest path to the destination with a random power each step.

    ``power_index=None`` draws a uniformly random power (the paper's baseline); an integer
    fixes it. The route is re-planned from wherever the UAV is, so it recovers from wind.
    """

    def __init__(self, env: UAVEnv, power_index: int | None = None,
                 random_state: int | np.random.Generator | None = None) -> None:
        n_powers = env.config.n_powers
        if power_index is not None and not 0 <= power_index < n_powers:
            raise ValueError(f"power_index = {power_index!r} is invalid: expected None or "
                             f"0..{n_powers - 1}")
        self.grid, self.goal, self.n_powers = env.world.grid, env.config.destination_cell, n_powers
        self.power_index = power_index
        self.rng = np.random.default_rng(random_state)
        self._last_move: int | None = None

    def act(self, obs: NDArray[np.float32], info: dict[str, Any]) -> int:
        if info["hops"] == 0:
            self._last_move = None
        moves = fewest_turn_moves(self.grid, info["cell"], self.goal, self._last_move)
        move = moves[0] if moves else 0
        self._last_move = move
        power = (int(self.rng.integers(self.n_powers)) if self.power_index is None
                 else self.power_index)
        return encode_action(move, power, self.n_powers)
