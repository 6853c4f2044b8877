"""Soft value iteration and its forward pass on the UAV's finite-horizon MDP (exact, tabular).

The two passes of each iteration of maximum causal entropy IRL (:mod:`uavirl_edu.irl.maxent`), on
the flat MDP of :class:`~uavirl_edu.sim.mdp.FlatMDP` cut into hop layers
(:class:`HopLayers`), with the reward ``r(s') = w . phi(s')`` of eq. (12)::

    # backward, over the hop layers h = H-1 .. 0 (V = 0 if terminal)
    Q(s, a) = r(s') + gamma * (1 - done(s')) * V(s'),     s' = next_state[s, a]
    V(s)    = logsumexp_a Q(s, a);   pi(a | s) = exp(Q(s, a) - V(s))
    # forward, from the start distribution D_0; flows stop at terminal states
    mu_pi   = sum_t gamma^t sum_{s, a} D_t(s) pi(a | s) phi(s'),   D_{t+1} = that flow

``mu_pi`` is eq. (15)'s feature expectation in expectation. :class:`MaxEntPolicy` is greedy
on the soft Q.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._internal.checks import check_discount, is_integer
from ..sim.env import UAVEnv
from ..sim.features import check_weights
from ..sim.mdp import FlatMDP

__all__ = ["HopLayers", "SoftValues", "soft_backward", "soft_forward", "soft_value_iteration",
           "expected_feature_expectation", "check_env", "MaxEntPolicy"]


@dataclass(frozen=True)
class HopLayers:
    """``env.tables`` as a :class:`~uavirl_edu.sim.mdp.FlatMDP` and its live
    (non-terminal) states by hop count: ``layers[h]`` holds the states with h hops."""

    mdp: FlatMDP
    layers: tuple[NDArray[np.int64], ...]  # layers[h]: non-terminal states with h hops
    shape: tuple[int, int, int]  # (n_cells, hop_limit + 1, n_powers)

    @classmethod
    def from_env(cls, env: UAVEnv) -> "HopLayers":
        """The layers of ``env.tables`` at call time."""
        mdp = FlatMDP.from_env(env, np.zeros(env.observation_space.shape[0]))
        shape = env.tables.features.values.shape[:3]
        _, hops, _ = np.unravel_index(np.arange(mdp.phi.shape[0]), shape)
        layers = tuple(np.flatnonzero((hops == h) & ~mdp.done)
                       for h in range(env.tables.hop_limit))
        return cls(mdp, layers, shape)

    def index(self, cell: Any, hops: Any, power: Any) -> Any:
        """The flat state of ``(cell, hops, power)`` (arrays of them too)."""
        return np.ravel_multi_index((cell, hops, power), self.shape)


@dataclass(frozen=True)
class SoftValues:
    """Soft value iteration's result on the flat states: ``q`` (n_states, n_actions), ``v``
    (n_states,), ``log_pi = q - v`` and ``pi = exp(log_pi)``. Terminal states have ``v = 0``,
    ``q = 0`` and the uniform policy (never used: no action is taken there)."""

    q: NDArray[np.float64]
    v: NDArray[np.float64]
    log_pi: NDArray[np.float64]
    pi: NDArray[np.float64]


def soft_backward(model: HopLayers, weights: NDArray[np.float64], gamma: float) -> SoftValues:
    """Soft value iteration, backward over the hop layers h = H-1 .. 0 (unchecked inputs)."""
    mdp = model.mdp
    reward = mdp.phi @ weights
    q = np.zeros(mdp.next_state.shape)
    v = np.zeros(mdp.phi.shape[0])  # stays 0 in terminal states
    log_pi = np.full(q.shape, -np.log(q.shape[1]))  # uniform in terminal states
    pi = np.full(q.shape, 1.0 / q.shape[1])
    for live in reversed(model.layers):  # h = H-1 .. 0: layer h reads only layer h+1
        nxt = mdp.next_state[live]
        q_h = reward[nxt] + gamma * np.where(mdp.done[nxt], 0.0, v[nxt])
        top = q_h.max(axis=1, keepdims=True)  # logsumexp, shifted by the max to stay finite
        z = np.exp(q_h - top)
        total = z.sum(axis=1, keepdims=True)
        q[live], v[live] = q_h, (top + np.log(total))[:, 0]
        log_pi[live], pi[live] = q_h - v[live, None], z / total
    return SoftValues(q, v, log_pi, pi)


def soft_forward(model: HopLayers, pi: NDArray[np.float64], start: NDArray[np.float64],
                 gamma: float) -> NDArray[np.float64]:
    """The forward pass: ``mu_pi = sum_t gamma^t sum_{s, a} D_t(s) pi(a | s) phi(s')`` from
    the start distribution ``start`` (unchecked inputs)."""
    mdp = model.mdp
    n_states = mdp.phi.shape[0]
    visits, mu = start, np.zeros(mdp.phi.shape[1])
    for t, live in enumerate(model.layers):  # D_t lives on layer t
        flow = visits[live, None] * pi[live]
        reached = np.bincount(mdp.next_state[live].ravel(), weights=flow.ravel(),
                              minlength=n_states)
        mu += gamma ** t * (reached @ mdp.phi)
        visits = np.where(mdp.done, 0.0, reached)  # terminal states absorb the flow
    return mu


def soft_value_iteration(env: UAVEnv, weights: ArrayLike, gamma: float = 0.99) -> SoftValues:
    """Soft (log-sum-exp) backward induction on ``env``'s flat MDP with reward
    ``weights . phi(s')`` (eq. (12)); for gamma = 1, ``v[s]`` is the log of the sum over every
    action sequence from ``s`` to the episode's end of ``exp(return)``."""
    return soft_backward(HopLayers.from_env(check_env(env)), check_weights(weights),
                        check_discount(gamma))


def expected_feature_expectation(env: UAVEnv, action_probabilities: ArrayLike,
                                 gamma: float = 0.99) -> NDArray[np.float64]:
    """Eq. (15) in expectation for the stochastic policy ``action_probabilities``
    (n_states, n_actions) flown from the source: ``E[sum_t gamma^t phi(s_{t+1})]``, exact."""
    model = HopLayers.from_env(check_env(env))
    pi = np.asarray(action_probabilities, dtype=float)
    if pi.shape != model.mdp.next_state.shape or not np.all(np.isfinite(pi)) or np.any(pi < 0):
        raise ValueError(f"action_probabilities of shape {pi.shape} is invalid: expected "
                         f"finite probabilities >= 0 of shape {model.mdp.next_state.shape}")
    start = np.zeros(pi.shape[0])
    start[model.mdp.start] = 1.0
    return soft_forward(model, pi, start, check_discount(gamma))


def check_env(env: object) -> UAVEnv:
    """``env``, checked to be a :class:`~uavirl_edu.sim.env.UAVEnv`."""
    if not isinstance(env, UAVEnv):
        raise ValueError(f"env = {env!r} is invalid: expected a UAVEnv")
    return env


@dataclass(frozen=True)
class MaxEntPolicy:
    """The most likely action of the MaxEnt policy, i.e. greedy on the soft Q.

    ``q[cell, hops, power, action]`` is the soft Q of :class:`SoftValues` on the state grid;
    ties go to the lowest action id. Follows the package's policy contract ``act(obs, info)``,
    reading the true state ``info["cell"]``, ``info["hops"]`` and ``info["power_index"]``.
    """

    q: NDArray[np.float64]
    done: NDArray[np.bool_]  # [cell, hops, power]

    def action(self, cell: int, hops: int, power_index: int) -> int:
        """The greedy action in state ``(cell, hops, power_index)``."""
        for key, value, size in (("cell", cell, self.q.shape[0]), ("hops", hops, self.q.shape[1]),
                                 ("power_index", power_index, self.q.shape[2])):
            if not (is_integer(value) and 0 <= value < size):
                raise ValueError(f"{key} = {value!r} is invalid: expected an integer in "
                                 f"0..{size - 1}")
        if self.done[cell, hops, power_index]:
            raise ValueError(f"state (cell, hops, power_index) = ({cell}, {hops}, "
                             f"{power_index}) is terminal: the episode is over there")
        return int(np.argmax(self.q[cell, hops, power_index]))

    def act(self, obs: NDArray[np.float32], info: dict[str, Any]) -> int:
        return self.action(int(info["cell"]), int(info["hops"]), int(info["power_index"]))
