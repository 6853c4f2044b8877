"""The replay memory of Algorithm 3 (section 3.4), for R runs at once."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["ReplayMemory"]


class ReplayMemory:
    """The replay memories of Algorithm 3 for R runs: each run's last ``capacity``
    transitions ``(s, a, R(s'), s', done)`` in a ring, states stored by their index in the
    flat MDP (``phi[s]`` is looked up when a minibatch is drawn)."""

    def __init__(self, n_runs: int, capacity: int) -> None:
        self.capacity = capacity
        self.states = np.zeros((n_runs, capacity), dtype=np.int64)
        self.actions = np.zeros((n_runs, capacity), dtype=np.int64)
        self.rewards = np.zeros((n_runs, capacity), dtype=np.float32)
        self.next_states = np.zeros((n_runs, capacity), dtype=np.int64)
        self.dones = np.zeros((n_runs, capacity), dtype=np.float32)
        self.n_added = np.zeros(n_runs, dtype=np.int64)

    def add(self, runs: NDArray[np.int64], states: NDArray, actions: NDArray, rewards: NDArray,
            next_states: NDArray, dones: NDArray) -> None:
        """One transition for each run in ``runs`` (the oldest row is overwritten first)."""
        slot = self.n_added[runs] % self.capacity
        self.states[runs, slot], self.actions[runs, slot] = states, actions
        self.rewards[runs, slot], self.next_states[runs, slot] = rewards, next_states
        self.dones[runs, slot] = dones
        self.n_added[runs] += 1

    def sample(self, uniforms: NDArray[np.float64]) -> tuple[NDArray, ...]:
        """A minibatch per run, uniformly with replacement: ``uniforms`` (R, B) in [0, 1)
        pick rows ``floor(u * size)``. Returns ``(s, a, R, s', done)``, each (R, B)."""
        size = np.minimum(self.n_added, self.capacity)
        rows = (uniforms * size[:, None]).astype(np.int64)
        runs = np.arange(len(size))[:, None]
        return (self.states[runs, rows], self.actions[runs, rows], self.rewards[runs, rows],
                self.next_states[runs, rows], self.dones[runs, rows])

