"""Regret: how much discounted return a policy leaves on the table, computed exactly.

For reward weights w the return of eq. (14), ``sum_t gamma^t w . phi(s_{t+1})``, has an exact
optimum ``V*``: :class:`~uavirl_edu.expert.OptimalExpert` solves the MDP by backward
induction. The *regret* of a policy ``pi`` from a start cell is ``V*(start) - V_pi(start)``,
both scored with the same w and gamma; it is 0 for an optimal policy whatever w is, so it
tells how well a learner of section 3.3 or 3.4 optimises the reward it was given, apart from
whether that reward is the expert's (the question of eq. (16)).

Nothing here samples. The environment is deterministic and finite, so ``V_pi`` is exact for
every kind of policy; :func:`~uavirl_edu.policy_tables.policy_kind` tells which of four ways
computes it (the rules are in :mod:`uavirl_edu.policy_tables`):

- ``"markov"``: the action table of :func:`~uavirl_edu.policy_tables.policy_actions` (one
  action per flat state), evaluated exactly by
  :func:`~uavirl_edu.policy_tables.policy_values`.
- ``"stochastic"``: the probability table of
  :func:`~uavirl_edu.policy_tables.policy_probabilities`, evaluated exactly by
  :func:`~uavirl_edu.policy_tables.expected_policy_values`.
- ``"mixture"``: ``sum_k p_k V_k``, each member's ``V_k`` by these same rules.
- ``"flown"``: the return of flying the policy once from each start cell with
  :func:`~uavirl_edu.sim.trajectories.rollout` (:func:`flown_returns`). The flight uses a copy of
  the policy, made afresh for each start, so its memory and random generator are left as they
  were: two calls give the same number, the return that flying the policy itself from that
  cell next would give. For a policy that draws random numbers that is the return of one
  draw, not an expectation (declare ``action_probabilities`` to get the expectation).

The uniformly random policy (each of the joint actions with equal probability) has the exact
value ``V_rand`` of :func:`~uavirl_edu.policy_tables.random_policy_values`; it gives the scale
of the *normalised* regret ``(V* - V_pi) / (V* - V_rand)``: 0 for an optimal policy, 1 for one
no better than flying at random.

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
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.exceptions import NotFittedError

from ._internal.checks import check_discount
from .sim.env import UAVEnv
from .expert import OptimalExpert
from .sim.models import N_FEATURES
from .sim.features import check_weights
from .policy_tables import (_check_fitted, _flat_mdp, _mixture_parts, _not_fitted,
                            expected_policy_values, policy_actions, policy_kind,
                            policy_probabilities, policy_values, random_policy_values)
from .sim.trajectories import rollout


__all__ = ["Regret", "flown_returns", "regret"]

_DEGENERATE_TOLERANCE = 1e-12
"""Relative size under which ``V* - V_rand`` (and ``V* - V_pi``) count as zero."""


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
    reward of each state reached is ``w . phi`` of the flat MDP, as in
    :func:`~uavirl_edu.policy_tables.policy_values`.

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
    """``V_pi`` from each start state, computed as
    :func:`~uavirl_edu.policy_tables.policy_kind` says."""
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
    policy : a fitted learner or policy; :func:`~uavirl_edu.policy_tables.policy_kind` tells
        how its ``V_pi`` is computed (the action table of
        :func:`~uavirl_edu.policy_tables.policy_actions`, the declared probabilities of
        :func:`~uavirl_edu.policy_tables.policy_probabilities`, the members of a mixture, or
        :func:`flown_returns`).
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
