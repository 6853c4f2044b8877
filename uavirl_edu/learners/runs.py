"""Training R runs in lockstep: what the learners of Algorithms 2 and 3 share.

A learner with ``fit_runs(env, weights, random_states)`` trains one run per row of
``weights`` at once, each run restarting when its own episode ends (like a Gymnasium vector
environment), and returns one fitted clone per run. :class:`FitRunsMixin` gives it ``fit``,
the batch of one, and the constraints of the parameters both learners have;
:func:`check_run_weights` checks the (R, 5) weights and R seeds ``fit_runs`` is given, and
:func:`check_obs` the observations ``q_values`` reads. :class:`EpisodeReports` calls the
training callback as the slowest run finishes episodes; :func:`due_flights` picks the runs
whose greedy policy is flown (``eval_every``); :func:`record_episodes` turns the flat states
visited into ``episode_cells_`` and ``episode_powers_`` (Fig. 9).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, DTypeLike, NDArray

from .._internal.callbacks import TrainingCallback
from .._internal.constraints import (CheckedBy, ConstraintLike, Interval, Options,
                                     ValidatedParams)
from ..sim.env import UAVEnv
from ..sim.features import check_weights
from ..sim.mdp import resolve_weights
from ..sim.models import N_FEATURES
from ..sim.observations import check_observation
from .exploration import SCHEDULE_CONSTRAINTS

__all__ = ["TRUNCATIONS", "FitRunsMixin", "check_run_weights", "check_obs", "adopt_fitted",
           "EpisodeReports", "due_flights", "record_episodes"]

TRUNCATIONS = ("bootstrap", "terminal")
"""TD targets of a step that cuts an episode short of the destination: eq. (26) as written
(``Q+ = R + gamma max Q``) or ``Q+ = R``."""


def check_run_weights(weights: ArrayLike, random_states: Sequence[Any]
                      ) -> tuple[NDArray[np.float64], list[Any]]:
    """The (R, 5) reward weights of R runs, one row per seed of ``random_states``, each row
    checked by :func:`~uavirl_edu.sim.features.check_weights`; and the seeds as a list."""
    seeds = list(random_states)
    w = np.asarray(weights, dtype=float)
    if not seeds or w.shape != (len(seeds), N_FEATURES):
        raise ValueError(f"weights of shape {w.shape} is invalid with {len(seeds)} "
                         f"random_states: expected ({len(seeds)}, {N_FEATURES}) weights, one "
                         "row per run, and at least one run")
    return np.stack([check_weights(row) for row in w]), seeds


def check_obs(obs: ArrayLike, n_features: int, dtype: DTypeLike = float,
              what: str = "features") -> NDArray[Any]:
    """One observation, shape (n_features,), or many, (n, n_features), of finite numbers, as
    an array of ``dtype``: the features phi(s) of eq. (11), or ``what`` the learner reads (one
    of :data:`~uavirl_edu.sim.observations.OBSERVATIONS`)."""
    x = np.asarray(obs, dtype=dtype)
    noun = "features" if what == "features" else f"{what!r} observations"
    if x.ndim not in (1, 2) or x.shape[-1] != n_features:
        raise ValueError(f"obs of shape {x.shape} is invalid: expected ({n_features},) or "
                         f"(n, {n_features}) {noun}")
    if not np.isfinite(x).all():
        raise ValueError(f"obs is invalid: expected finite {noun}, got NaN or inf")
    return x


def adopt_fitted(model: Any, fitted: Any) -> None:
    """Copy the fitted attributes (the names ending in ``_``) of ``fitted`` onto ``model``."""
    model.__dict__.update({k: v for k, v in fitted.__dict__.items() if k.endswith("_")})


class FitRunsMixin(ValidatedParams):
    """``fit`` of a learner that has ``fit_runs``: :meth:`fit_runs` with the one run
    ``random_state``; and the constraints of the parameters both learners have (a learner
    extends them: ``{**FitRunsMixin._parameter_constraints, ...}``)."""

    _parameter_constraints: ClassVar[Mapping[str, ConstraintLike]] = {
        **SCHEDULE_CONSTRAINTS,  # n_episodes, epsilon_min
        "gamma": Interval(float, 0, 1, closed="both"),
        "learning_rate": Interval(float, 0, None, closed="neither", finite=True),
        "truncation": Options(TRUNCATIONS),
        "eval_every": [None, Interval(int, 1, None, closed="left")],
        "observation": CheckedBy(check_observation),
    }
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
