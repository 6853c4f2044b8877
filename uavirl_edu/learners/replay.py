"""The replay memory of Algorithm 3 (section 3.4), for R runs at once."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["ReplayMemory"]


class ReplayMemory:
    """The replay memories of Algorithm 3 for R runs that step in lockstep: each run's last
    ``capacity`` transitions in a ring.

    The MDP is deterministic and its reward a function of the state reached, so a transition
    ``(s, a, R(s'), s', done)`` is stored as the index ``s * n_actions + a`` of its
    state-action pair; :meth:`sample` looks up s' in ``next_state`` (n_states, n_actions), R in
    ``reward`` (R, n_states) and done in ``done`` (n_states,)."""

    def __init__(self, n_runs: int, capacity: int, next_state: NDArray[np.int64],
                 reward: NDArray[np.float32], done: NDArray[np.float32]) -> None:
        self.capacity, self.n_actions = capacity, next_state.shape[1]
        self.next_state, self.reward, self.done = next_state.reshape(-1), reward, done
        n_states = next_state.shape[0]  # s and a of each pair index, looked up
        self._state = np.repeat(np.arange(n_states), self.n_actions)
        self._action = np.tile(np.arange(self.n_actions), n_states)
        self.pairs = np.zeros((capacity, n_runs), dtype=np.int64)  # row: one step of all runs
        self.n_added = 0
        self._runs = np.arange(n_runs)

    def add(self, states: NDArray[np.int64], actions: NDArray[np.int64]) -> None:
        """One transition of every run: the state s and action a of each, (R,) (the oldest
        row is overwritten first)."""
        self.pairs[self.n_added % self.capacity] = states * self.n_actions + actions
        self.n_added += 1

    def sample(self, uniforms: NDArray[np.float64]) -> tuple[NDArray, ...]:
        """A minibatch per run, uniformly with replacement: ``uniforms`` (R, B) in [0, 1)
        pick rows ``floor(u * size)``. Returns ``(s, a, R, s', done)``, each (R, B)."""
        rows = (uniforms * min(self.n_added, self.capacity)).astype(np.int64)
        pairs = self.pairs[rows, self._runs[:, None]]
        next_states = self.next_state[pairs]
        return (self._state[pairs], self._action[pairs],
                self.reward[self._runs[:, None], next_states], next_states, self.done[next_states])
