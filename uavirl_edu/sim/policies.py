"""Policies and learners: the interfaces every method of the package meets, and the simple
policies (random, scripted, the human pilot's).

A :class:`Policy` picks a joint action from what :class:`~uavirl_edu.UAVEnv` returns; a
:class:`Learner` is a scikit-learn estimator that becomes a policy for a reward
``w . phi(s')`` once fitted; a :class:`BatchLearner` also trains many runs at once
(``fit_runs``), which Algorithm 1 uses when the learner has it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import clone

from .env import N_MOVES, UAVEnv, decode_action, encode_action

__all__ = ["Policy", "Learner", "BatchLearner", "fit_each", "RandomPolicy", "ScriptedPolicy",
           "HumanPolicy"]


@runtime_checkable
class Policy(Protocol):
    """Anything that picks a joint action from what :class:`~uavirl_edu.UAVEnv` returns.

    Feature-based learners read ``obs`` (eq. (11)); planners and baselines read the true state
    in ``info`` (``info["cell"]``, ``info["hops"]``).
    """

    def act(self, obs: NDArray[np.float32], info: dict[str, Any]) -> int: ...


@runtime_checkable
class Learner(Policy, Protocol):
    """A policy learner: ``fit(env, weights)`` trains it on the reward ``weights . phi(s')``
    (None: ``env.weights``) and returns it, fitted; scikit-learn's ``get_params`` /
    ``set_params`` let Algorithm 1 clone it for every iteration. Fitted, it holds
    ``weights_``, the reward weights it was trained for."""

    def fit(self, env: UAVEnv, weights: ArrayLike | None = None) -> Learner: ...

    def get_params(self, deep: bool = True) -> dict[str, Any]: ...

    def set_params(self, **params: Any) -> Learner: ...


@runtime_checkable
class BatchLearner(Learner, Protocol):
    """A learner that trains one run per row of ``weights`` (and seed) at once and returns the
    fitted runs, each what ``fit`` would give alone."""

    def fit_runs(self, env: UAVEnv, weights: ArrayLike, random_states: Any, *,
                 callback: Any = None, callback_every: int = 100) -> list[Any]: ...


def fit_each(learner: Learner, env: UAVEnv, weights: ArrayLike, random_states: Sequence[Any],
             *, callback: Any = None, callback_every: int = 100) -> list[Any]:
    """One fitted copy of ``learner`` per row of ``weights``, run r seeded with
    ``random_states[r]`` when the learner has a ``random_state``: one batch (``fit_runs``,
    reporting to ``callback``) for a :class:`BatchLearner`, else one ``fit`` per run."""
    seeded = "random_state" in learner.get_params()
    seeds = list(random_states) if seeded else [None] * len(random_states)
    if isinstance(learner, BatchLearner):
        return learner.fit_runs(env, weights, seeds, callback=callback,
                                callback_every=callback_every)
    return [(clone(learner).set_params(random_state=seed) if seeded else clone(learner)
             ).fit(env, weights=w) for w, seed in zip(weights, seeds)]


class RandomPolicy:
    """A random valid move (one that stays on the grid) and a random power, each step."""

    def __init__(self, env: UAVEnv, random_state: int | np.random.Generator | None = None) -> None:
        self.grid, self.n_powers = env.world.grid, env.config.n_powers
        self.rng = np.random.default_rng(random_state)

    def act(self, obs: NDArray[np.float32], info: dict[str, Any]) -> int:
        valid = np.flatnonzero(self.grid.neighbour_table[info["cell"]] >= 0)
        move = int(self.rng.choice(valid)) if valid.size else int(self.rng.integers(N_MOVES))
        return encode_action(move, int(self.rng.integers(self.n_powers)), self.n_powers)

    def action_probabilities(self, obs: NDArray[np.float32], info: dict[str, Any]
                             ) -> NDArray[np.float64]:
        """The probability of each joint action ``power_index * 6 + move`` that ``act`` draws
        in this state: uniform over the moves that stay on the grid times uniform over the
        powers."""
        valid = self.grid.neighbour_table[info["cell"]] >= 0
        moves = valid / valid.sum() if valid.any() else np.full(N_MOVES, 1.0 / N_MOVES)
        return np.outer(np.full(self.n_powers, 1.0 / self.n_powers), moves).ravel()


class ScriptedPolicy:
    """Replays a fixed list of joint actions: the action at ``info["hops"]``."""

    def __init__(self, actions: Sequence[int]) -> None:
        self.actions = [int(a) for a in actions]

    def act(self, obs: NDArray[np.float32], info: dict[str, Any]) -> int:
        hops = int(info["hops"])
        if not 0 <= hops < len(self.actions):
            raise ValueError(f"info['hops'] = {hops} is invalid: the script has "
                             f"{len(self.actions)} actions")
        return self.actions[hops]


class HumanPolicy:
    """The human pilot: the move and power chosen in the app, the same at every step."""

    def __init__(self, n_powers: int, move: int = 0, power_index: int = 0) -> None:
        self.n_powers = n_powers
        self.action = encode_action(move, power_index, n_powers)

    def set(self, move: int, power_index: int) -> None:
        """Choose the next move (0..5, N NE SE S SW NW) and power index."""
        self.action = encode_action(move, power_index, self.n_powers)

    @property
    def move(self) -> int:
        return decode_action(self.action, self.n_powers)[0]

    @property
    def power_index(self) -> int:
        return decode_action(self.action, self.n_powers)[1]

    def act(self, obs: NDArray[np.float32], info: dict[str, Any]) -> int:
        return self.action
