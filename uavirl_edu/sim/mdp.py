"""The environment's MDP as flat state-indexed arrays, for learners that simulate fast.

:class:`~uavirl_edu.sim.env.UAVEnv` is a Gymnasium environment; stepping it costs a few
microseconds of Python per call. Training loops run on these arrays instead, with exactly the
semantics of ``env.step``: from state ``(cell, hops, power)`` action ``a`` leads to
``(next_cell[cell, a], hops + 1, power_of_action[a])``, the reward is ``w . phi`` of the state
reached, and the episode ends at the destination or when ``hops + 1`` reaches the hop limit.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .env import UAVEnv
from .models import N_FEATURES
from .features import check_weights

__all__ = ["FlatMDP", "greedy_returns", "resolve_weights"]


def resolve_weights(env: UAVEnv, weights: ArrayLike | None) -> NDArray[np.float64]:
    """The learner contract's reward weights: ``weights``, or ``env.weights`` when None."""
    chosen = env.weights if weights is None else weights
    if chosen is None:
        raise ValueError("weights = None is invalid when env.weights is None too: expected "
                         f"{N_FEATURES} reward weights (fit(env, weights=w) or "
                         "env.set_weights(w))")
    return check_weights(chosen)


@dataclass(frozen=True)
class FlatMDP:
    """State ``s = (cell * (hop_limit + 1) + hops) * n_powers + power`` of ``env.tables``.

    ``phi[s]``: the features (n_states, 5); ``next_state[s, a]``; ``reward[s]``: w . phi(s);
    ``at_destination[s]`` and ``done[s]`` (destination or hop limit reached); ``start``: the
    reset state (source cell, zero hops, power index 0).
    """

    phi: NDArray[np.float64]
    next_state: NDArray[np.int64]
    reward: NDArray[np.float64]
    at_destination: NDArray[np.bool_]
    done: NDArray[np.bool_]
    start: int

    @property
    def n_actions(self) -> int:
        return self.next_state.shape[1]

    @classmethod
    def from_env(cls, env: UAVEnv, weights: ArrayLike) -> "FlatMDP":
        """Flatten ``env.tables`` (at call time) with the reward ``weights . phi``."""
        tables = env.tables
        values = tables.features.values  # [cell, hops, power, feature]
        n_cells, n_hops, n_powers, _ = values.shape
        cell, hops, _ = np.unravel_index(np.arange(n_cells * n_hops * n_powers),
                                         (n_cells, n_hops, n_powers))
        after = np.minimum(hops + 1, tables.hop_limit)  # states at the limit are never left
        next_state = ((tables.next_cell[cell] * n_hops + after[:, None]) * n_powers
                      + tables.power_of_action[None, :])
        phi = values.reshape(-1, values.shape[-1])
        at_destination = cell == tables.destination_cell
        start = (tables.source_cell * n_hops + 0) * n_powers + 0
        return cls(phi=phi, next_state=next_state.astype(np.int64),
                   reward=phi @ np.asarray(weights, dtype=float), at_destination=at_destination,
                   done=at_destination | (hops == tables.hop_limit), start=int(start))


def greedy_returns(mdp: FlatMDP, reward: NDArray[np.floating],
                   greedy_actions: Callable[[NDArray[np.int64]], NDArray[np.int64]],
                   gamma: float, hop_limit: int) -> NDArray[np.float64]:
    """The discounted return of each of n runs' greedy flights from the source.

    ``reward`` is (n, n_states), run r's ``w_r . phi``; ``greedy_actions(states)`` maps the
    n runs' current states to their greedy actions (eq. (24)). Every step uses one hop, so
    ``hop_limit`` steps end every flight.
    """
    n_runs = reward.shape[0]
    s, runs = np.full(n_runs, mdp.start), np.arange(n_runs)
    total, discount = np.zeros(n_runs), np.ones(n_runs)
    for _ in range(hop_limit):
        s = mdp.next_state[s, greedy_actions(s)]
        total += discount * reward[runs, s]
        discount *= np.where(mdp.done[s], 0.0, gamma)
    return total
