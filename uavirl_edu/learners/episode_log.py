"""The training record of R runs that step in lockstep, written a block of steps at a time.

The DQN's loop (Algorithm 3) keeps, per global step, only the state each run reached and the
loss of its gradient step, if it took one. :meth:`EpisodeLog.write` turns a block of such
steps into the per-episode record: the states of every episode (Fig. 9), its accumulated
reward (Fig. 8), its mean minibatch loss and the gradient steps of each run, counting only
the first ``n_episodes`` episodes of each run (a run that has finished keeps stepping with the
others, unrecorded).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["EpisodeLog"]


class EpisodeLog:
    """Per-episode record of ``n_runs`` runs of ``n_episodes`` episodes of at most
    ``hop_limit`` steps, all starting in ``start``; ``done[s]`` ends an episode in s."""

    def __init__(self, n_runs: int, n_episodes: int, hop_limit: int, start: int,
                 done: NDArray[np.bool_], reward: NDArray[np.floating]) -> None:
        self.n_episodes, self.done, self.reward = n_episodes, done, reward
        self.visited = np.full((n_runs, n_episodes, hop_limit + 1), -1, dtype=np.int64)
        self.visited[:, :, 0] = start
        self.returns = np.zeros((n_runs, n_episodes))
        self.loss_sums = np.zeros((n_runs, n_episodes))
        self.loss_counts = np.zeros((n_runs, n_episodes), dtype=np.int64)
        self.episode = np.zeros(n_runs, dtype=np.int64)  # at the start of the next block
        self.step = np.zeros(n_runs, dtype=np.int64)  # steps taken in that episode

    def write(self, reached: NDArray[np.int64], trained: NDArray[np.bool_],
              losses: NDArray[np.floating]) -> None:
        """Record a block of K steps: ``reached`` (R, K), the state each run entered at each
        step; ``trained`` (R, K), whether a gradient step followed, and ``losses`` (R, K) its
        loss."""
        n_runs, n_steps = reached.shape
        ended = self.done[reached]
        before = np.cumsum(ended, axis=1) - ended  # episodes ended earlier in the block
        episode = self.episode[:, None] + before
        index = np.arange(n_steps)
        # the step of the block that began each step's episode (-1: it began before)
        began = np.maximum.accumulate(np.where(np.c_[np.zeros((n_runs, 1), bool),
                                                     ended[:, :-1]], index, -1), axis=1)
        position = np.where(began < 0, self.step[:, None] + index + 1, index - began + 1)
        runs = np.broadcast_to(np.arange(n_runs)[:, None], reached.shape)
        kept = episode < self.n_episodes
        at = runs[kept], episode[kept]
        self.visited[(*at, position[kept])] = reached[kept]
        np.add.at(self.returns, at, self.reward[runs[kept], reached[kept]])
        trained = kept & trained
        at = runs[trained], episode[trained]
        np.add.at(self.loss_sums, at, losses[trained])
        np.add.at(self.loss_counts, at, 1)
        self.episode += ended.sum(axis=1)
        self.step = np.where(ended[:, -1], 0, np.where(began[:, -1] < 0, self.step + n_steps,
                                                      n_steps - began[:, -1]))

    @property
    def losses(self) -> NDArray[np.float64]:
        """The mean minibatch loss of each episode (NaN where no gradient step was taken)."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(self.loss_counts > 0, self.loss_sums / self.loss_counts, np.nan)

    @property
    def gradient_steps(self) -> NDArray[np.int64]:
        """The gradient steps of each run in its ``n_episodes`` episodes."""
        return self.loss_counts.sum(axis=1)
