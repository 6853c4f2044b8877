"""Regret: how much discounted return a policy leaves on the table, computed exactly.

For reward weights w the return of eq. (14), ``sum_t gamma^t w . phi(s_{t+1})``, has an exact
optimum ``V*``: :class:`~uavirl_edu.expert.OptimalExpert` solves the MDP by backward
induction. The *regret* of a policy ``pi`` from a start cell is ``V*(start) - V_pi(start)``,
both scored with the same w and gamma; it is 0 for an optimal policy whatever w is, so it
tells how well a learner of section 3.3 or 3.4 optimises the reward it was given, apart from
whether that reward is the expert's (the question of eq. (16)).

Nothing here samples. The environment is deterministic and finite, so ``V_pi`` is exact for
every kind of policy; :func:`policy_kind` tells which of four ways computes it, by these rules
in this order:

1. ``"stochastic"``: the policy has a method ``action_probabilities(obs, info)`` returning
   its probability of each joint action (``n_actions`` numbers >= 0 summing to 1) in the
   state it is shown, e.g. :class:`~uavirl_edu.sim.policies.RandomPolicy`. It declares itself
   Markov: the distribution depends on ``(obs, info)`` alone, not on earlier steps.
2. As declared by a ``markov`` attribute, True or False: ``markov = True`` says that ``act``
   is a function of ``(obs, info)`` alone (``"markov"``), ``markov = False`` that it has
   memory or draws random numbers (``"flown"``).
3. ``"mixture"``: a per-episode mixture, a policy with ``act`` and the attributes ``members``
   (policies) and ``probabilities`` (one per member, summing to 1), whose ``act`` draws one
   member with those probabilities at the start of every episode and flies it for the whole
   episode (:class:`~uavirl_edu.irl.mixture.MixturePolicy`); or a fitted learner whose
   ``policy_`` is one (:class:`~uavirl_edu.irl.apprenticeship.ApprenticeshipLearning` with
   ``return_policy="mixture"``).
4. ``"markov"``: the policy has ``q_values(obs)`` (greedy on Q, eq. (24): the learners of
   :mod:`uavirl_edu.learners`), or it is a scikit-learn estimator, i.e. a fitted
   :class:`~uavirl_edu.sim.policies.Learner`, which acts on the state it is shown and nothing else
   (:class:`~uavirl_edu.expert.OptimalExpert`, :class:`~uavirl_edu.irl.maxent.MaxEntIRL`,
   :class:`~uavirl_edu.bc.BehavioralCloning`, ...).
5. ``"flown"``: anything else with ``act(obs, info)``, which may keep memory or draw random
   numbers (:class:`~uavirl_edu.baselines.ShortestPathPolicy` keeps its heading and may draw
   its power; :class:`~uavirl_edu.sim.policies.ScriptedPolicy` and
   :class:`~uavirl_edu.sim.policies.HumanPolicy`).

How each is scored:

- ``"markov"``: the action table of :func:`policy_actions` (one action per flat state),
  evaluated by :func:`policy_values`. Every step uses one hop, so ``hop_limit`` sweeps of the
  Bellman equation

      V(s) = r(s') + gamma * (1 - done(s')) * V(s'),   s' = next_state[s, pi(s)],

  with ``r(s') = w . phi(s')`` (eq. (12)) and ``V = 0`` in terminal states, are exact.
- ``"stochastic"``: the probability table of :func:`policy_probabilities`, evaluated exactly
  by :func:`expected_policy_values`,
  ``V(s) = sum_a pi(a | s) [r(s'_a) + gamma * (1 - done(s'_a)) * V(s'_a)]``.
- ``"mixture"``: ``sum_k p_k V_k``, each member's ``V_k`` by these same rules.
- ``"flown"``: the return of flying the policy once from each start cell with
  :func:`~uavirl_edu.sim.trajectories.rollout` (:func:`flown_returns`). The flight uses a copy of
  the policy, made afresh for each start, so its memory and random generator are left as they
  were: two calls give the same number, the return that flying the policy itself from that
  cell next would give. For a policy that draws random numbers that is the return of one
  draw, not an expectation (declare ``action_probabilities`` to get the expectation).

The uniformly random policy (each of the joint actions with equal probability) has
``V_rand(s) = mean_a [r(s'_a) + gamma * (1 - done(s'_a)) * V_rand(s'_a)]``
(:func:`random_policy_values`); it gives the scale of the *normalised* regret
``(V* - V_pi) / (V* - V_rand)``: 0 for an optimal policy, 1 for one no better than flying at
random.

States are those of :class:`~uavirl_edu.sim.mdp.FlatMDP`,
``s = (cell * (hop_limit + 1) + hops) * n_powers + power``; an episode starts in
``(cell, 0, 0)`` as :meth:`~uavirl_edu.sim.env.UAVEnv.reset` does. The MDP is ``env.tables`` at
call time (with ``ue_mobility`` the UEs move during an episode, and the regret is that of the
frozen current layout: flights run in a copy of ``env`` whose UEs stay where they are, and
``env`` itself is left as it was).
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass
from collections.abc import Iterator
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator
from sklearn.exceptions import NotFittedError
from sklearn.utils.validation import check_is_fitted

from ._internal.checks import check_discount, is_integer
from .sim.env import UAVEnv
from .expert import OptimalExpert
from .sim.models import N_FEATURES
from .sim.features import check_weights
from .sim.mdp import FlatMDP
from .sim.observations import observation_table
from .sim.trajectories import rollout


__all__ = ["Regret", "PolicyKind", "expected_policy_values", "flown_returns", "policy_actions",
           "policy_kind", "policy_probabilities", "policy_values", "random_policy_values",
           "regret"]

PolicyKind = Literal["stochastic", "markov", "mixture", "flown"]
"""How :func:`regret` computes a policy's ``V_pi`` (see the module docstring)."""

_DEGENERATE_TOLERANCE = 1e-12
"""Relative size under which ``V* - V_rand`` (and ``V* - V_pi``) count as zero."""

_PROBABILITY_TOLERANCE = 1e-9
"""How far from 1 the sum of a state's declared action probabilities may be."""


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
    """How :func:`regret` computes ``V_pi`` of ``policy``, by the rules of the module docstring.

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
    deterministic Markov policy; :func:`regret` reads it only for the policies
    :func:`policy_kind` calls ``"markov"`` (for one with memory or randomness, such as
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


def _start_cells(env: UAVEnv) -> NDArray[np.int64]:
    """The start cells of :class:`Regret`: the source, then every other cell but the
    destination in increasing order."""
    tables = env.tables
    n_cells = tables.features.values.shape[0]
    others = [c for c in range(n_cells) if c not in (tables.source_cell, tables.destination_cell)]
    return np.array([tables.source_cell, *others], dtype=np.int64)


def _start_states(env: UAVEnv, cells: NDArray[np.int64]) -> NDArray[np.int64]:
    """The flat states ``(cell, 0, 0)`` an episode from each of ``cells`` starts in."""
    n_hops, n_powers = env.tables.features.values.shape[1:3]
    return (cells * n_hops + 0) * n_powers + 0


def _flight_env(env: UAVEnv) -> UAVEnv:
    """A copy of ``env`` to fly in: the same ``env.tables``, with the UEs held where they are
    (``ue_mobility`` off), so that flights see the frozen layout ``V*`` is computed on."""
    flight = copy.deepcopy(env)
    if flight.config.ue_mobility:
        flight.config = dataclasses.replace(flight.config, ue_mobility=False)
    return flight


def flown_returns(policy: Any, env: UAVEnv, weights: ArrayLike,
                  gamma: float = 0.99) -> NDArray[np.float64]:
    """The return ``sum_t gamma^t w . phi(s_{t+1})`` of eq. (14) of flying ``policy`` once
    from each start cell.

    Parameters
    ----------
    policy : an object with ``act(obs, info)``.
    env : the environment (its ``env.tables`` at call time).
    weights : the five reward weights w of eq. (12).
    gamma : the discount of eq. (14), ``0 < gamma <= 1``.

    Returns
    -------
    returns : float array with one return per start cell of :class:`Regret` (source first).

    Notes
    -----
    Each flight is :func:`~uavirl_edu.sim.trajectories.rollout` of a fresh copy
    (``copy.deepcopy``) of ``policy`` in a copy of ``env`` whose UEs stay where they are, so
    neither ``policy`` (its memory, its random generator) nor ``env`` changes, and two calls
    give the same returns: those flying ``policy`` itself from each cell next would give. The
    reward of each state reached is ``w . phi`` of the flat MDP, as in :func:`policy_values`.

    Raises
    ------
    TypeError : ``policy`` cannot be copied.
    ValueError : bad weights or gamma, or ``act`` returns an invalid action in a flight.
    """
    w = check_weights(weights)
    gamma = check_discount(gamma)
    name = type(policy).__name__
    if not hasattr(policy, "act"):
        raise ValueError(f"policy = {policy!r} is invalid: expected an object with "
                         "act(obs, info) to fly")
    _check_fitted(policy)
    mdp = _flat_mdp(env, w)
    n_hops, n_powers = env.tables.features.values.shape[1:3]
    flight = _flight_env(env)
    cells = _start_cells(env)
    returns = np.zeros(cells.size)
    for i, cell in enumerate(cells):
        try:
            pilot = copy.deepcopy(policy)
        except Exception as exc:
            raise TypeError(f"policy = {policy!r} cannot be copied ({exc}): regret flies a "
                            f"copy of a {name} so that its memory and random generator stay "
                            "as they are; give it markov = True if act depends on (obs, info) "
                            "alone, or action_probabilities(obs, info)") from exc
        try:
            trajectory = rollout(flight, pilot, start_cell=int(cell))
        except NotFittedError as exc:
            raise _not_fitted(policy, exc) from exc
        except ValueError as exc:
            raise ValueError(f"{name} flown from start cell {int(cell)}: {exc}") from exc
        total, discount = 0.0, 1.0
        for info in trajectory.infos[1:]:
            s = (int(info["cell"]) * n_hops + int(info["hops"])) * n_powers + int(
                info["power_index"])
            total += discount * float(mdp.reward[s])
            discount *= gamma
        returns[i] = total
    return returns


def _values_from_starts(policy: Any, env: UAVEnv, w: NDArray[np.float64], gamma: float,
                        starts: NDArray[np.int64]) -> NDArray[np.float64]:
    """``V_pi`` from each start state, computed as :func:`policy_kind` says."""
    kind = policy_kind(policy)
    if kind == "stochastic":
        return expected_policy_values(env, w, policy_probabilities(policy, env), gamma)[starts]
    if kind == "mixture":
        members, p = _mixture_parts(policy)
        return p @ np.array([_values_from_starts(member, env, w, gamma, starts)
                             for member in members])  # (n_members,) @ (n_members, n_starts)
    if kind == "flown":
        return flown_returns(policy, env, w, gamma)
    return policy_values(env, w, policy_actions(policy, env), gamma)[starts]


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
    policy : a fitted learner or policy; :func:`policy_kind` tells how its ``V_pi`` is
        computed (the action table of :func:`policy_actions`, the declared probabilities of
        :func:`policy_probabilities`, the members of a mixture, or :func:`flown_returns`).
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
    ValueError : bad weights (not five finite numbers), bad gamma, no weights to be found, a
        policy with no ``act``, ``q_values`` or ``action_probabilities``, or invalid actions,
        Q-values or probabilities from it.
    TypeError : a policy that is flown cannot be copied.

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
    cells = _start_cells(env)
    starts = _start_states(env, cells)
    optimal = OptimalExpert(gamma=gamma).fit(env, w).value_[cells, 0]
    return Regret(optimal=optimal, policy=_values_from_starts(policy, env, w, gamma, starts),
                  random=random_policy_values(env, w, gamma)[starts], start_cells=cells)
