"""Wind as Gymnasium wrappers: a gust pushes the UAV into a neighbour cell (section 4.6).

A push is :meth:`~uavirl_edu.sim.env.UAVEnv.push`: the UAV lands in the neighbour without using a
hop, and the step returns the state it was pushed into (its reward included), so a flight
through wind is an ordinary :func:`~uavirl_edu.sim.trajectories.rollout` of the wrapped
environment.

- :class:`RandomWind`: after every move, with probability ``probability``, a gust pushes the
  UAV into a random neighbour (the windy demonstrations of :func:`~uavirl_edu.expert.demonstrate`).
- :class:`Gust`: one gust after move ``step`` (0: before the first move), towards a direction
  (off the map the UAV stays where it is); ``step = 0`` towards SE from the source is the
  paper's wind scenario.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from .._internal.checks import is_integer, is_number
from .env import UAVEnv
from .world import MOVES

__all__ = ["RandomWind", "Gust"]

StepResult = tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]


class RandomWind(gym.Wrapper):
    """After each move that does not end the episode, with probability ``probability``, a gust
    pushes the UAV into a neighbour cell drawn uniformly by ``rng``.

    ``gusts`` lists the gusts of the current episode as ``(move, cell blown from, cell blown
    into)``, ``move`` counting from 1.
    """

    def __init__(self, env: UAVEnv, probability: float, rng: np.random.Generator) -> None:
        if not (is_number(probability) and 0.0 <= probability <= 1.0):
            raise ValueError(f"probability = {probability!r} is invalid: expected a "
                             "probability in [0, 1]")
        if not isinstance(rng, np.random.Generator):
            raise ValueError(f"rng = {rng!r} is invalid: expected a numpy.random.Generator "
                             "(np.random.default_rng(seed))")
        super().__init__(env)
        self.probability, self.rng = float(probability), rng
        self.gusts: list[tuple[int, int, int]] = []
        self._moves = 0

    def reset(self, **kwargs: Any) -> tuple[NDArray[np.float32], dict[str, Any]]:
        self.gusts, self._moves = [], 0
        return self.env.reset(**kwargs)

    def step(self, action: int) -> StepResult:
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._moves += 1
        if (self.probability > 0.0 and not (terminated or truncated)
                and self.rng.random() < self.probability):
            neighbours = self.unwrapped.world.grid.neighbour_table[info["cell"]]
            target = int(self.rng.choice(neighbours[neighbours >= 0]))
            self.gusts.append((self._moves, int(info["cell"]), target))
            obs, reward, terminated, truncated, info = self.unwrapped.push(target)
        return obs, reward, terminated, truncated, info


class Gust(gym.Wrapper):
    """One gust after move ``step`` (0: right after ``reset``, before the first move), one cell
    towards ``direction`` (a name of :data:`~uavirl_edu.sim.world.MOVES`).

    After an episode, ``hit`` is the cell the gust struck and ``landed`` the cell it pushed the
    UAV into (the same cell when the push would leave the map); both are None when the episode
    ended before the gust.
    """

    def __init__(self, env: UAVEnv, step: int, direction: str) -> None:
        hop_limit = env.unwrapped.config.hop_limit
        if not (is_integer(step) and 0 <= step <= hop_limit):
            raise ValueError(f"step = {step!r} is invalid: expected an integer in "
                             f"0..{hop_limit} (the hop limit)")
        if direction not in MOVES:
            raise ValueError(f"direction = {direction!r} is invalid: expected one of "
                             f"{list(MOVES)}")
        super().__init__(env)
        self.gust_step, self.direction = int(step), direction
        self.hit: int | None = None
        self.landed: int | None = None
        self._moves = 0

    def _push(self, cell: int) -> StepResult:
        self.hit = int(cell)
        self.landed = int(self.unwrapped.world.grid.move(cell, MOVES[self.direction]))
        return self.unwrapped.push(self.landed)

    def reset(self, **kwargs: Any) -> tuple[NDArray[np.float32], dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self.hit = self.landed = None
        self._moves = 0
        if self.gust_step == 0 and info["cell"] != self.unwrapped.config.destination_cell:
            obs, _, _, _, info = self._push(info["cell"])
        return obs, info

    def step(self, action: int) -> StepResult:
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._moves += 1
        if self._moves == self.gust_step and not (terminated or truncated):
            obs, reward, terminated, truncated, info = self._push(info["cell"])
        return obs, reward, terminated, truncated, info
