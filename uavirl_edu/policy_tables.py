"""Policy tables: any policy read into exact tables over the flat MDP, and evaluated exactly.

The environment is deterministic and finite, so a Markov policy is a table over the states of
:class:`~uavirl_edu.sim.mdp.FlatMDP`, ``s = (cell * (hop_limit + 1) + hops) * n_powers +
power`` (the MDP is ``env.tables`` at call time), and its return of eq. (14) under the reward
``r(s') = w . phi(s')`` of eq. (12) is exact, with no sampling. :func:`policy_kind` tells, by
these rules in this order, how :func:`~uavirl_edu.regret.regret` scores a policy:

1. ``"stochastic"``: it has ``action_probabilities(obs, info)``, its probability of each
   joint action (``n_actions`` numbers >= 0 summing to 1) given ``(obs, info)`` alone, e.g.
   :class:`~uavirl_edu.sim.policies.RandomPolicy`. Read by :func:`policy_probabilities`,
   scored by :func:`expected_policy_values`,
   ``V(s) = sum_a pi(a | s) [r(s'_a) + gamma * (1 - done(s'_a)) * V(s'_a)]``.
2. As a ``markov`` attribute declares: True, ``act`` depends on ``(obs, info)`` alone
   (``"markov"``); False, it has memory or draws random numbers (``"flown"``).
3. ``"mixture"``: ``act`` with ``members`` and ``probabilities`` (one member drawn per
   episode, :class:`~uavirl_edu.irl.mixture.MixturePolicy`), or a fitted learner whose
   ``policy_`` is one (:class:`~uavirl_edu.irl.apprenticeship.ApprenticeshipLearning` with
   ``return_policy="mixture"``); scored ``sum_k p_k V_k``, each member's ``V_k`` by these rules.
4. ``"markov"``: it has ``q_values(obs)`` (greedy on Q, eq. (24): :mod:`uavirl_edu.learners`)
   or is a fitted scikit-learn estimator (:class:`~uavirl_edu.expert.OptimalExpert`,
   :class:`~uavirl_edu.irl.maxent.MaxEntIRL`, :class:`~uavirl_edu.bc.BehavioralCloning`, ...).
   Read by :func:`policy_actions` (one action per state), scored by :func:`policy_values`:
   ``hop_limit`` sweeps of ``V(s) = r(s') + gamma * (1 - done(s')) * V(s')``,
   ``s' = next_state[s, pi(s)]``, ``V = 0`` in terminal states, are exact.
5. ``"flown"``: anything else with ``act(obs, info)``
   (:class:`~uavirl_edu.baselines.ShortestPathPolicy`,
   :class:`~uavirl_edu.sim.policies.ScriptedPolicy`,
   :class:`~uavirl_edu.sim.policies.HumanPolicy`): it may keep memory or draw random numbers, and
   :func:`~uavirl_edu.regret.flown_returns` flies it.

:func:`random_policy_values` is the uniformly random policy's
``V_rand(s) = mean_a [r(s'_a) + gamma * (1 - done(s'_a)) * V_rand(s'_a)]``.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator
from sklearn.exceptions import NotFittedError
from sklearn.utils.validation import check_is_fitted

from ._internal.checks import check_discount, is_integer
from .sim.env import UAVEnv
from .sim.models import N_FEATURES
from .sim.features import check_weights
from .sim.mdp import FlatMDP
from .sim.observations import observation_table


__all__ = ["PolicyKind", "expected_policy_values", "policy_actions", "policy_kind",
           "policy_probabilities", "policy_values", "random_policy_values"]

PolicyKind = Literal["stochastic", "markov", "mixture", "flown"]
"""How :func:`~uavirl_edu.regret.regret` computes a policy's ``V_pi`` (see the module
docstring)."""

_PROBABILITY_TOLERANCE = 1e-9
"""How far from 1 the sum of a state's declared action probabilities may be."""


def _flat_mdp(env: UAVEnv, weights: ArrayLike) -> FlatMDP:
    return FlatMDP.from_env(env, weights)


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


def _live_states(env: UAVEnv, mdp: FlatMDP
                 ) -> Iterator[tuple[int, tuple[int, int, int], NDArray[np.float32],
                                     dict[str, Any]]]:
    """Every non-terminal flat state in increasing order: its index, ``(cell, hops, power)``,
    ``obs = phi(s)`` as float32 and the ``info`` dict ``env.step`` returns there."""
    n_cells, n_hops, n_powers = env.tables.features.values.shape[:3]
    observations = mdp.phi.astype(np.float32)
    for s in np.flatnonzero(~mdp.done):
        cell, hops, power = (int(i) for i in np.unravel_index(s, (n_cells, n_hops, n_powers)))
        yield int(s), (cell, hops, power), observations[s], _state_info(env, cell, hops, power)


def _is_mixture(policy: Any) -> bool:
    """Whether ``policy`` is a per-episode mixture: ``act``, ``members`` and ``probabilities``."""
    return (not isinstance(policy, BaseEstimator) and hasattr(policy, "act")
            and hasattr(policy, "members") and hasattr(policy, "probabilities"))


def _mixture_of(policy: Any) -> Any | None:
    """The per-episode mixture (``members`` and ``probabilities``, as
    :class:`~uavirl_edu.irl.mixture.MixturePolicy` has) that ``policy`` is, or that it flies
    as its fitted ``policy_`` if it is a learner; else None."""
    if _is_mixture(policy):
        return policy
    inner = getattr(policy, "policy_", None) if isinstance(policy, BaseEstimator) else None
    return inner if _is_mixture(inner) else None


def _mixture_parts(policy: Any) -> tuple[list[Any], NDArray[np.float64]]:
    """The members and probabilities of the mixture ``policy`` flies, checked."""
    mixture = _mixture_of(policy)
    members = list(mixture.members)
    p = np.asarray(mixture.probabilities, dtype=float)
    if (not members or p.shape != (len(members),) or not np.all(np.isfinite(p))
            or np.any(p < 0) or abs(p.sum() - 1.0) > _PROBABILITY_TOLERANCE):
        raise ValueError(f"{type(mixture).__name__}.probabilities = {p.tolist()!r} is invalid: "
                         f"expected {len(members)} numbers >= 0 that sum to 1, one per member "
                         "(and at least one member)")
    return members, p


def policy_kind(policy: Any) -> PolicyKind:
    """How :func:`~uavirl_edu.regret.regret` computes ``V_pi`` of ``policy``, by the rules of
    the module docstring.

    Returns
    -------
    kind : ``"stochastic"`` (it declares ``action_probabilities(obs, info)``: exact
        expectation), ``"markov"`` (its ``markov`` attribute is True, it has ``q_values``, or it
        is a scikit-learn estimator: one action per state), ``"mixture"`` (a
        :class:`~uavirl_edu.irl.mixture.MixturePolicy`, or a learner flying one as
        ``policy_``: the expectation over its members) or ``"flown"`` (``markov`` is False,
        or nothing else applies: the return of flying it).

    Raises
    ------
    ValueError : ``markov`` is set to something other than True or False, or the policy has
        none of ``action_probabilities``, ``q_values`` and ``act``.
    """
    name = type(policy).__name__
    if callable(getattr(policy, "action_probabilities", None)):
        return "stochastic"
    declared = getattr(policy, "markov", None)
    if declared is not None:
        if not isinstance(declared, (bool, np.bool_)):
            raise ValueError(f"{name}.markov = {declared!r} is invalid: expected True (act "
                             "depends on (obs, info) alone) or False (it has memory or draws "
                             "random numbers)")
        return "markov" if declared else "flown"
    if _mixture_of(policy) is not None:
        return "mixture"
    if hasattr(policy, "q_values") or isinstance(policy, BaseEstimator):
        return "markov"
    if not hasattr(policy, "act"):
        raise ValueError(f"policy = {policy!r} is invalid: expected an object with "
                         "q_values(obs), act(obs, info) or action_probabilities(obs, info)")
    return "flown"


def policy_actions(policy: Any, env: UAVEnv) -> NDArray[np.int64]:
    """The action ``policy`` takes in every state of the flat MDP (-1 in terminal states).

    Parameters
    ----------
    policy : an object with ``q_values(obs)`` (such as
        :class:`~uavirl_edu.learners.QLearningLFA` and :class:`~uavirl_edu.learners.DQN`),
        or with ``act(obs, info)`` (:class:`~uavirl_edu.sim.policies.Policy`).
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
    in that state (``"cell"``, ``"hops"``, ``"power_index"``, ...). The table describes a
    deterministic Markov policy; :func:`~uavirl_edu.regret.regret` reads it only for the
    policies :func:`policy_kind` calls ``"markov"`` (for one with memory or randomness, such as
    :class:`~uavirl_edu.baselines.ShortestPathPolicy`, it is not the policy that flies).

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
        observation = getattr(policy, "observation", "features")  # what the learner reads
        q = np.asarray(_call(policy, "q_values",
                             observation_table(env, observation).astype(np.float32)))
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
    for s, (cell, hops, power), obs, info in _live_states(env, mdp):
        action = _call(policy, "act", obs, info)
        if not (is_integer(action) and 0 <= action < n_actions):
            raise ValueError(f"{name}.act returned {action!r} in state (cell={cell}, "
                             f"hops={hops}, power_index={power}): expected an integer in "
                             f"0..{n_actions - 1}")
        actions[s] = action
    return actions


def policy_probabilities(policy: Any, env: UAVEnv) -> NDArray[np.float64]:
    """The probability ``pi(a | s)`` of every joint action in every flat state, as ``policy``
    declares it (0 in terminal states).

    Parameters
    ----------
    policy : an object with ``action_probabilities(obs, info)``, called once per
        non-terminal state, in increasing state order, with the ``obs`` and ``info`` of
        :func:`policy_actions`.
    env : the environment whose ``env.tables`` define the states.

    Returns
    -------
    probabilities : float array of shape ``(n_states, n_actions)``; each non-terminal row is
        the policy's answer there, terminal rows are 0.

    Raises
    ------
    ValueError : the policy has no ``action_probabilities``, or returns in some state anything
        but ``n_actions`` finite numbers >= 0 summing to 1 (within 1e-9).
    """
    name = type(policy).__name__
    if not callable(getattr(policy, "action_probabilities", None)):
        raise ValueError(f"policy = {policy!r} is invalid: expected an object with "
                         "action_probabilities(obs, info)")
    _check_fitted(policy)
    mdp = _flat_mdp(env, np.zeros(N_FEATURES))
    n_states, n_actions = mdp.next_state.shape
    table = np.zeros((n_states, n_actions))
    for s, (cell, hops, power), obs, info in _live_states(env, mdp):
        answer = _call(policy, "action_probabilities", obs, info)
        p = np.asarray(answer, dtype=float)
        if (p.shape != (n_actions,) or not np.all(np.isfinite(p)) or np.any(p < 0)
                or abs(p.sum() - 1.0) > _PROBABILITY_TOLERANCE):
            raise ValueError(f"{name}.action_probabilities returned {answer!r} in state "
                             f"(cell={cell}, hops={hops}, power_index={power}): expected "
                             f"{n_actions} finite numbers >= 0 that sum to 1, one per joint "
                             "action")
        table[s] = p
    return table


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
    one_hot = np.zeros((n_states, n_actions))  # the deterministic policy as probabilities
    one_hot[live, chosen] = 1.0
    one_hot[mdp.done, 0] = 1.0  # terminal rows are ignored
    return _expected_values(env, w, one_hot, gamma)


def _expected_values(env: UAVEnv, weights: ArrayLike, probabilities: ArrayLike | None,
                     gamma: float) -> NDArray[np.float64]:
    """Policy evaluation of a stochastic Markov policy: ``hop_limit`` sweeps of
    ``V(s) = sum_a pi(a | s) [r(s'_a) + gamma * (1 - done(s'_a)) * V(s'_a)]``, with
    ``pi(a | s) = 1 / n_actions`` (a plain mean) when ``probabilities`` is None."""
    w = check_weights(weights)
    gamma = check_discount(gamma)
    mdp = _flat_mdp(env, w)
    n_states, n_actions = mdp.next_state.shape
    live = np.flatnonzero(~mdp.done)
    if probabilities is not None:
        table = np.asarray(probabilities, dtype=float)
        if table.shape != (n_states, n_actions):
            raise ValueError(f"probabilities has shape {table.shape}: expected ({n_states}, "
                             f"{n_actions}), one row per state and one column per joint "
                             "action (policy_probabilities)")
        rows = table[live]
        sums = rows.sum(axis=1)
        bad = ~np.all(np.isfinite(rows), axis=1) | np.any(rows < 0, axis=1) | (
            np.abs(sums - 1.0) > _PROBABILITY_TOLERANCE)
        if bad.any():
            s = int(live[bad][0])
            raise ValueError(f"probabilities[{s}] = {table[s].tolist()!r} is invalid: "
                             "expected finite numbers >= 0 that sum to 1 in every "
                             "non-terminal state")
    reached = mdp.next_state[live]  # (n_live, n_actions)
    reward = mdp.reward[reached]
    carry = gamma * ~mdp.done[reached]
    values = np.zeros(n_states)
    for _ in range(env.tables.hop_limit):  # each sweep makes one more hop-to-go exact
        backup = reward + carry * values[reached]
        values[live] = (np.mean(backup, axis=1) if probabilities is None
                        else np.sum(rows * backup, axis=1))
    return values


def expected_policy_values(env: UAVEnv, weights: ArrayLike, probabilities: ArrayLike,
                           gamma: float = 0.99) -> NDArray[np.float64]:
    """Exact expected return ``V_pi`` of a stochastic Markov policy in every flat state.

    Parameters
    ----------
    env : the environment (its ``env.tables`` at call time).
    weights : the five reward weights w of eq. (12).
    probabilities : ``pi(a | s)``, shape ``(n_states, n_actions)``, as
        :func:`policy_probabilities` returns; rows of terminal states are ignored.
    gamma : the discount of eq. (14), ``0 < gamma <= 1``.

    Returns
    -------
    values : float array of shape ``(n_states,)``; 0 in terminal states.
    """
    return _expected_values(env, weights, probabilities, gamma)


def random_policy_values(env: UAVEnv, weights: ArrayLike,
                         gamma: float = 0.99) -> NDArray[np.float64]:
    """Exact expected return of the uniformly random policy in every flat state.

    Each of the ``n_actions`` joint actions is taken with probability ``1 / n_actions``
    (moves off the grid included, as :class:`~uavirl_edu.sim.env.UAVEnv` allows them; unlike
    :class:`~uavirl_edu.baselines.RandomPolicy`, which only draws moves that stay on the
    grid). :func:`expected_policy_values` with every probability ``1 / n_actions``;
    parameters and return as :func:`policy_values`.
    """
    return _expected_values(env, weights, None, gamma)
