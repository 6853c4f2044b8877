"""Training R runs in lockstep: what Algorithms 2 and 3's batched ``fit_runs`` share.

A learner with ``fit_runs(env, weights, random_states)`` trains one run per row of
``weights`` at once, each run restarting when its own episode ends (like a Gymnasium vector
environment), and returns one fitted clone per run. :class:`FitRunsMixin` gives it ``fit``,
the batch of one; :class:`EpisodeReports` calls the training callback as the slowest run
finishes episodes; :func:`due_flights` picks the runs whose greedy policy is flown
(``eval_every``); :func:`record_episodes` turns the flat states visited into
``episode_cells_`` and ``episode_powers_`` (Fig. 9).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._internal.callbacks import TrainingCallback
from ..sim.env import UAVEnv
from ..sim.mdp import resolve_weights

__all__ = ["FitRunsMixin", "adopt_fitted", "EpisodeReports", "due_flights", "record_episodes"]


def adopt_fitted(model: Any, fitted: Any) -> None:
    """Copy the fitted attributes (the names ending in ``_``) of ``fitted`` onto ``model``."""
    model.__dict__.update({k: v for k, v in fitted.__dict__.items() if k.endswith("_")})


class FitRunsMixin:
    """``fit`` of a learner that has ``fit_runs``: :meth:`fit_runs` with the one run
    ``random_state``."""

    random_state: Any

    def fit_runs(self, env: UAVEnv, weights: ArrayLike, random_states: Sequence[Any], *,
                 callback: TrainingCallback | None = None,
                 callback_every: int = 100) -> list[Any]:
        raise NotImplementedError

    def fit(self, env: UAVEnv, weights: ArrayLike | None = None, *,
            callback: TrainingCallback | None = None, callback_every: int = 100) -> Any:
        """Learn a greedy policy for the reward ``weights . phi(s')`` (None: ``env.weights``);
        returns self.

        ``callback(episodes_done, returns_so_far)``, if given, is called after every
        ``callback_every`` episodes and after the last (the live training view); it does not
        change the training. This is :meth:`fit_runs` with the one run ``random_state``."""
        w = resolve_weights(env, weights)
        report: Any = callback  # not callable: rejected by fit_runs with its own message
        if callable(callback):
            report = lambda done, returns: callback(done, returns[0])  # noqa: E731
        (fitted,) = self.fit_runs(env, w[None], [self.random_state], callback=report,
                                  callback_every=callback_every)
        adopt_fitted(self, fitted)
        return self


class EpisodeReports:
    """Calls ``callback(episodes_done, returns)`` at each of the episode counts ``points``
    once every run has finished that many, with ``returns`` the (R, episodes_done) returns
    of those episodes (a copy)."""

    def __init__(self, points: frozenset[int], callback: TrainingCallback | None) -> None:
        self.points, self.callback, self.reported = points, callback, 0

    def update(self, episode: NDArray[np.int64], returns: NDArray[np.float64]) -> None:
        """``episode[r]``: the episodes run r has finished; ``returns``: (R, n_episodes)."""
        fewest = int(episode.min())
        if fewest > self.reported:
            for point in sorted(p for p in self.points if self.reported < p <= fewest):
                self.callback(point, returns[:, :point].copy())  # type: ignore[misc]
            self.reported = fewest


def due_flights(ended: NDArray[np.int64], episode: NDArray[np.int64],
                eval_every: int | None, n_episodes: int) -> NDArray[np.int64]:
    """The runs of ``ended`` (which just finished an episode) whose greedy policy is flown
    now: after every ``eval_every``-th episode and after the last (none when None)."""
    if eval_every is None:
        return ended[:0]
    done = episode[ended]
    return ended[(done % eval_every == 0) | (done == n_episodes)]


def record_episodes(model: Any, env: UAVEnv, visited: NDArray[np.int64]) -> None:
    """Set ``model.episode_cells_`` and ``episode_powers_`` from ``visited``, the flat states
    (:class:`~uavirl_edu.sim.mdp.FlatMDP`) of every step of every episode of a
    run, -1 after its end."""
    cells, _, powers = np.unravel_index(np.maximum(visited, 0),
                                        env.tables.features.values.shape[:3])
    model.episode_cells_ = np.where(visited >= 0, cells, -1)
    model.episode_powers_ = np.where(visited >= 0, powers, -1)
