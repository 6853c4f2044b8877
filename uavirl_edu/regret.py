"""Regret: how much discounted return a policy leaves on the table, computed exactly.

For reward weights w the return of eq. (14), ``sum_t gamma^t w . phi(s_{t+1})``, has an exact
optimum ``V*``: :class:`~uavirl_edu.expert.OptimalExpert` solves the MDP by backward
induction. The *regret* of a policy ``pi`` from a start cell is ``V*(start) - V_pi(start)``,
both scored with the same w and gamma; it is 0 for an optimal policy whatever w is, so it
tells how well a learner of section 3.3 or 3.4 optimises the reward it was given, apart from
whether that reward is the expert's (the question of eq. (16)).

Nothing here samples. The environment is deterministic and finite, so ``V_pi`` is computed by
policy evaluation on the flat MDP (:class:`~uavirl_edu.learners.flat_mdp.FlatMDP`): every step
uses one hop, so ``hop_limit`` sweeps of the Bellman equation

    V(s) = r(s') + gamma * (1 - done(s')) * V(s'),   s' = next_state[s, pi(s)],

with ``r(s') = w . phi(s')`` (eq. (12)) and ``V = 0`` in terminal states, are exact. The
uniformly random policy (each of the joint actions with equal probability) has
``V_rand(s) = mean_a [r(s'_a) + gamma * (1 - done(s'_a)) * V_rand(s'_a)]``; it gives the scale
of the *normalised* regret ``(V* - V_pi) / (V* - V_rand)``: 0 for an optimal policy, 1 for one
no better than flying at random.

States are those of :class:`~uavirl_edu.learners.flat_mdp.FlatMDP`,
``s = (cell * (hop_limit + 1) + hops) * n_powers + power``; an episode starts in
``(cell, 0, 0)`` as :meth:`~uavirl_edu.env.UAVEnv.reset` does. The MDP is ``env.tables`` at
call time (with ``ue_mobility`` the UEs move during an episode, and the regret is that of the
frozen current layout).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator
from sklearn.exceptions import NotFittedError
from sklearn.utils.validation import check_is_fitted

from .checks import check_discount, is_integer
from .env import UAVEnv
from .expert import OptimalExpert
from .features import N_FEATURES, check_weights
from .learners.flat_mdp import FlatMDP


__all__ = ["Regret", "policy_actions", "policy_values", "random_policy_values", "regret"]

_DEGENERATE_TOLERANCE = 1e-12
"""Relative size under which ``V* - V_rand`` (and ``V* - V_pi``) count as zero."""


def _flat_mdp(env: UAVEnv, weights: ArrayLike) -> FlatMDP:
    return FlatMDP.from_env(env, weights)


def _normalise(gap: float, scale: float, optimal: float) -> float:
    """``gap / scale``; when ``scale`` is zero, 0.0 if ``gap`` is zero too, else NaN."""
    tolerance = _DEGENERATE_TOLERANCE * max(1.0, abs(optimal))
    if abs(scale) <= tolerance:
        return 0.0 if abs(gap) <= tolerance else float("nan")
    return float(gap / scale)


@dataclass(frozen=True)
class Regret:
    """A policy's exact discounted return beside the optimum and the random policy's.

    Every array has one entry per start cell (zero hops, power index 0): the source cell first,
    then every other cell but the destination in increasing order.

    Parameters
    ----------
    optimal : ``V*``, the optimal return of eq. (14) from each start.
    policy : ``V_pi``, the policy's return from each start.
    random : ``V_rand``, the uniformly random policy's expected return from each start.
    start_cells : the start cells.

    Notes
    -----
    Normalised regret is ``(V* - V_pi) / (V* - V_rand)``: 0 for an optimal policy, 1 for one
    no better than the random policy, above 1 for a worse one. For the mean over start cells
    the means are divided, ``mean(V* - V_pi) / mean(V* - V_rand)``, so that starts where
    every policy does about as well weigh little. Where ``V* == V_rand`` (within a relative
    1e-12: degenerate weights such as all zeros, under which every action is optimal) the
    normalised regret is 0.0 if ``V_pi == V*`` too and NaN otherwise.
    """

    optimal: NDArray[np.float64]
    policy: NDArray[np.float64]
    random: NDArray[np.float64]
    start_cells: NDArray[np.int64]

    def __post_init__(self) -> None:
        arrays = {name: np.asarray(getattr(self, name), dtype=float)
                  for name in ("optimal", "policy", "random")}
        cells = np.asarray(self.start_cells)
        if cells.ndim != 1 or cells.size == 0:
            raise ValueError(f"start_cells has shape {cells.shape}: expected a non-empty 1-D "
                             "array of cell ids")
        for name, values in arrays.items():
            if values.shape != cells.shape:
                raise ValueError(f"{name} has shape {values.shape}: expected one value per "
                                 f"start cell, shape {cells.shape}")
            values.setflags(write=False)
            object.__setattr__(self, name, values)
        cells = cells.astype(np.int64)
        cells.setflags(write=False)
        object.__setattr__(self, "start_cells", cells)

    @property
    def source(self) -> float:
        """``V* - V_pi`` from the source cell."""
        return float(self.optimal[0] - self.policy[0])

    @property
    def mean(self) -> float:
        """``V* - V_pi`` averaged over the start cells."""
        return float(np.mean(self.optimal - self.policy))

    @property
    def normalised_source(self) -> float:
        """``(V* - V_pi) / (V* - V_rand)`` from the source cell (see Notes for V* == V_rand)."""
        return _normalise(self.source, float(self.optimal[0] - self.random[0]),
                          float(self.optimal[0]))

    @property
    def normalised_mean(self) -> float:
        """``mean(V* - V_pi) / mean(V* - V_rand)`` over the start cells."""
        return _normalise(self.mean, float(np.mean(self.optimal - self.random)),
                          float(np.mean(np.abs(self.optimal))))

    def to_dict(self) -> dict[str, Any]:
        """Plain floats, ints and lists for ``json.dumps`` (NaN stays NaN)."""
        return {
            "source": self.source,
            "mean": self.mean,
            "normalised_source": self.normalised_source,
            "normalised_mean": self.normalised_mean,
            "optimal": [float(v) for v in self.optimal],
            "policy": [float(v) for v in self.policy],
            "random": [float(v) for v in self.random],
            "start_cells": [int(c) for c in self.start_cells],
        }


def _not_fitted(policy: object, cause: BaseException | None = None) -> NotFittedError:
    name = type(policy).__name__
    error = NotFittedError(f"this {name} is not fitted, so it has no policy to score: call "
                           f"its fit(env, weights) (or load a fitted {name}) before asking "
                           "its regret")
    error.__cause__ = cause
    return error


def _check_fitted(policy: object) -> None:
    if isinstance(policy, BaseEstimator):
        try:
            check_is_fitted(policy)
        except NotFittedError as exc:
            raise _not_fitted(policy, exc) from exc


def _call(policy: object, method: str, *args: Any) -> Any:
    """Call ``policy.method(*args)``, turning a learner's "not fitted" error into
    NotFittedError."""
    try:
        return getattr(policy, method)(*args)
    except NotFittedError as exc:
        raise _not_fitted(policy, exc) from exc


def _state_info(env: UAVEnv, cell: int, hops: int, power: int) -> dict[str, Any]:
    """The ``info`` that ``env.step`` returns on reaching ``(cell, hops, power)``."""
    saved = env._cell, env._hops, env._power
    try:
        env._cell, env._hops, env._power = cell, hops, power
        return env._info()
    finally:
        env._cell, env._hops, env._power = saved


def policy_actions(policy: Any, env: UAVEnv) -> NDArray[np.int64]:
    """The action ``policy`` takes in every state of the flat MDP (-1 in terminal states).

    Parameters
    ----------
    policy : an object with ``q_values(obs)`` (such as
        :class:`~uavirl_edu.learners.QLearningLFA` and :class:`~uavirl_edu.learners.DQN`),
        or with ``act(obs, info)`` (:class:`~uavirl_edu.policies.Policy`).
    env : the environment whose ``env.tables`` define the states.

    Returns
    -------
    actions : int64 array of shape ``(n_states,)``, one joint action per state, -1 where the
        episode is over (the destination, or the hop limit reached).

    Notes
    -----
    With ``q_values`` the action is the greedy one of eq. (24), ``argmax_a Q(s, a)``, the
    lowest action id on ties, from one call on the ``(n_states, 5)`` float32 array of every
    state's features. Otherwise ``act`` is called once per non-terminal state, in increasing
    state order, with ``obs = phi(s)`` as float32 and the ``info`` dict ``env.step`` returns
    in that state (``"cell"``, ``"hops"``, ``"power_index"``, ...). A policy with memory or
    randomness (:class:`~uavirl_edu.baselines.ShortestPathPolicy` keeps its heading and may
    draw its power) is scored as the stationary deterministic policy those calls give.

    Raises
    ------
    NotFittedError : the policy is an unfitted learner.
    ValueError : the policy has neither method, or returns Q-values of the wrong shape, NaN
        Q-values, or an action outside ``0..n_actions - 1``.
    """
    _check_fitted(policy)
    mdp = _flat_mdp(env, np.zeros(N_FEATURES))
    n_states, n_actions = mdp.next_state.shape
    live = ~mdp.done
    actions = np.full(n_states, -1, dtype=np.int64)
    name = type(policy).__name__
    if hasattr(policy, "q_values"):
        q = np.asarray(_call(policy, "q_values", mdp.phi.astype(np.float32)))
        if q.shape != (n_states, n_actions):
            raise ValueError(f"{name}.q_values returned shape {q.shape}: expected "
                             f"({n_states}, {n_actions}), one row per state and one column "
                             "per joint action")
        if np.isnan(q[live]).any():
            raise ValueError(f"{name}.q_values returned NaN in "
                             f"{int(np.isnan(q[live]).any(axis=1).sum())} of "
                             f"{int(live.sum())} non-terminal states: the greedy action is "
                             "undefined there (did training diverge?)")
        actions[live] = np.argmax(q[live], axis=1)
        return actions
    if not hasattr(policy, "act"):
        raise ValueError(f"policy = {policy!r} is invalid: expected an object with "
                         "q_values(obs) or act(obs, info)")
    tables = env.tables
    n_cells, n_hops, n_powers = tables.features.values.shape[:3]
    observations = mdp.phi.astype(np.float32)
    for s in np.flatnonzero(live):
        cell, hops, power = (int(i) for i in np.unravel_index(s, (n_cells, n_hops, n_powers)))
        action = _call(policy, "act", observations[s], _state_info(env, cell, hops, power))
        if not (is_integer(action) and 0 <= action < n_actions):
            raise ValueError(f"{name}.act returned {action!r} in state (cell={cell}, "
                             f"hops={hops}, power_index={power}): expected an integer in "
                             f"0..{n_actions - 1}")
        actions[s] = action
    return actions


def policy_values(env: UAVEnv, weights: ArrayLike, actions: ArrayLike,
                  gamma: float = 0.99) -> NDArray[np.float64]:
    """Exact ``V_pi`` of a deterministic policy in every flat state, by policy evaluation.

    Parameters
    ----------
    env : the environment (its ``env.tables`` at call time).
    weights : the five reward weights w of eq. (12).
    actions : the policy's action in every state, as :func:`policy_actions` returns;
        entries of terminal states are ignored.
    gamma : the discount of eq. (14), ``0 < gamma <= 1``.

    Returns
    -------
    values : float array of shape ``(n_states,)``; 0 in terminal states.
    """
    w = check_weights(weights)
    gamma = check_discount(gamma)
    mdp = _flat_mdp(env, w)
    n_states, n_actions = mdp.next_state.shape
    acts = np.asarray(actions)
    if acts.shape != (n_states,) or not np.issubdtype(acts.dtype, np.integer):
        raise ValueError(f"actions has shape {acts.shape} and dtype {acts.dtype}: expected "
                         f"{n_states} integer actions, one per state (policy_actions)")
    live = np.flatnonzero(~mdp.done)
    chosen = acts[live]
    bad = (chosen < 0) | (chosen >= n_actions)
    if bad.any():
        raise ValueError(f"actions[{int(live[bad][0])}] = {int(chosen[bad][0])} is invalid: "
                         f"expected 0..{n_actions - 1} in every non-terminal state")
    reached = mdp.next_state[live, chosen]
    reward = mdp.reward[reached]
    carry = gamma * ~mdp.done[reached]
    values = np.zeros(n_states)
    for _ in range(env.tables.hop_limit):  # each sweep makes one more hop-to-go exact
        values[live] = reward + carry * values[reached]
    return values


def random_policy_values(env: UAVEnv, weights: ArrayLike,
                         gamma: float = 0.99) -> NDArray[np.float64]:
    """Exact expected return of the uniformly random policy in every flat state.

    Each of the ``n_actions`` joint actions is taken with probability ``1 / n_actions``
    (moves off the grid included, as :class:`~uavirl_edu.env.UAVEnv` allows them; unlike
    :class:`~uavirl_edu.baselines.RandomPolicy`, which only draws moves that stay on the
    grid). Parameters and return as :func:`policy_values`.
    """
    w = check_weights(weights)
    gamma = check_discount(gamma)
    mdp = _flat_mdp(env, w)
    live = np.flatnonzero(~mdp.done)
    reached = mdp.next_state[live]  # (n_live, n_actions)
    reward = mdp.reward[reached]
    carry = gamma * ~mdp.done[reached]
    values = np.zeros(mdp.next_state.shape[0])
    for _ in range(env.tables.hop_limit):
        values[live] = np.mean(reward + carry * values[reached], axis=1)
    return values


def _training_weights(policy: Any, env: UAVEnv) -> NDArray[np.float64]:
    chosen = getattr(policy, "weights_", None)
    if chosen is not None:
        return check_weights(chosen)
    if env.weights is None:
        raise ValueError(f"weights = None is invalid here: {type(policy).__name__} has no "
                         "training weights (weights_) and env.weights is "
                         f"None; expected {N_FEATURES} reward weights (regret(policy, env, "
                         "weights=w) or env.set_weights(w))")
    return check_weights(env.weights)


def regret(policy: Any, env: UAVEnv, weights: ArrayLike | None = None,
           gamma: float = 0.99) -> Regret:
    """The exact regret of ``policy`` in ``env`` under the reward ``weights . phi``.

    Parameters
    ----------
    policy : a fitted learner or policy (see :func:`policy_actions` for how its action in
        each state is read).
    env : the environment (its ``env.tables`` at call time).
    weights : the reward weights w of eq. (12) that score every policy. None: the policy's own
        training weights (its ``weights_`` attribute), else
        ``env.weights``.
    gamma : the discount of eq. (14), ``0 < gamma <= 1``; default 0.99 (Table 2).

    Returns
    -------
    Regret
        ``V*``, ``V_pi`` and ``V_rand`` from every start cell (source first), with the
        regret ``V* - V_pi`` and its normalised form as properties.

    Raises
    ------
    NotFittedError : ``policy`` is an unfitted learner.
    ValueError : bad weights (not five finite numbers), bad gamma, or no weights to be found.

    Examples
    --------
    >>> from uavirl_edu import DEFAULT_EXPERT_WEIGHTS, OptimalExpert, UAVEnv
    >>> from uavirl_edu.regret import regret
    >>> env = UAVEnv()
    >>> expert = OptimalExpert().fit(env, DEFAULT_EXPERT_WEIGHTS)
    >>> regret(expert, env).source
    0.0
    """
    gamma = check_discount(gamma)
    _check_fitted(policy)
    w = _training_weights(policy, env) if weights is None else check_weights(weights)
    tables = env.tables
    n_cells, n_hops, n_powers = tables.features.values.shape[:3]
    others = [c for c in range(n_cells) if c not in (tables.source_cell, tables.destination_cell)]
    cells = np.array([tables.source_cell, *others], dtype=np.int64)
    starts = (cells * n_hops + 0) * n_powers + 0
    optimal = OptimalExpert(gamma=gamma).fit(env, w).value_[cells, 0]
    actions = policy_actions(policy, env)
    return Regret(optimal=optimal, policy=policy_values(env, w, actions, gamma)[starts],
                  random=random_policy_values(env, w, gamma)[starts], start_cells=cells)
