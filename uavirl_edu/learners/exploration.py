"""Exploration of the policy learners: epsilon schedules and each run's random numbers.

Algorithms 2 and 3 act epsilon-greedily: with probability epsilon a random joint action,
otherwise the greedy one of eq. (24). :func:`epsilon_schedule` is the paper's schedule,
:func:`exploration_rates` adds the linear decay of the DQN's defaults. Every run draws its
random numbers from its own Generator in blocks (:func:`draw_block`), so a run gives the same
bits in a batch of runs as alone.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .._internal.constraints import ConstraintLike, Interval, validate_params

__all__ = ["SCHEDULE_CONSTRAINTS", "epsilon_schedule", "exploration_rates", "draw_block"]

SCHEDULE_CONSTRAINTS: dict[str, ConstraintLike] = {
    "n_episodes": Interval(int, 1, None, closed="left"),
    "epsilon_min": Interval(float, 0, 1, closed="both"),
}
"""NUM_EPS and the floor of epsilon of :func:`epsilon_schedule`, parameters of both learners."""


def epsilon_schedule(n_episodes: int, epsilon_min: float = 0.1) -> NDArray[np.float64]:
    """The exploration rate of every episode, as Algorithms 2 and 3 update it.

    epsilon starts at 1; after each episode ``e > n_episodes / 10`` it drops by
    ``1 / n_episodes`` while above ``epsilon_min``. (With the paper's 1e4 episodes it reaches
    0.1002 in the last episode.)
    """
    validate_params({"n_episodes": n_episodes, "epsilon_min": epsilon_min},
                    SCHEDULE_CONSTRAINTS)
    episodes = np.arange(n_episodes)
    decays = np.maximum(episodes - 1 - n_episodes // 10, 0)  # episodes j < e with j > N/10
    return np.maximum(1.0 - decays / n_episodes, epsilon_min)


def exploration_rates(n_episodes: int, epsilon_min: float,
                      exploration_fraction: float | None) -> NDArray[np.float64]:
    """epsilon of every episode: Algorithm 3's schedule (:func:`epsilon_schedule`) when
    ``exploration_fraction`` is None, else a linear decay from 1 to ``epsilon_min`` over the
    first ``exploration_fraction * n_episodes`` episodes, then ``epsilon_min``."""
    if exploration_fraction is None:
        return epsilon_schedule(n_episodes, epsilon_min)
    span = max(exploration_fraction * n_episodes, 1.0)
    return np.maximum(1.0 - (1.0 - epsilon_min) * np.arange(n_episodes) / span, epsilon_min)


def draw_block(rng: np.random.Generator, n_actions: int, n_steps: int,
               batch_size: int = 0) -> tuple[NDArray[np.float64], ...]:
    """One run's random numbers for its next ``n_steps`` steps, drawn in this order: the
    uniforms ``u`` (the step explores when ``u < epsilon``), the random actions and, when
    ``batch_size > 0``, the (n_steps, batch_size) uniforms that pick the minibatch rows of
    Algorithm 3's replay memory."""
    draws = (rng.random(n_steps), rng.integers(n_actions, size=n_steps))
    if batch_size:
        return (*draws, rng.random((n_steps, batch_size)))
    return draws

