"""The expert of section 3.1: an exact planner over the true state, and its demonstrations.

The paper's expert "has a full understanding and knowledge of the problem" and optimises
problem (10). Here the environment is deterministic and small (25 cells x 9 hop counts, 36
joint actions), so the expert is *exact*: finite-horizon dynamic programming over the state
``(cell, hops used)`` of :class:`~uavirl_edu.sim.env.MDPTables`. The power is part of the action;
the power of the previous step does not influence what comes next, so ``(cell, hops)`` is a
sufficient state for planning.

Two objectives:

- ``"reward"``: maximise the discounted return ``sum_t gamma^t w . phi(s_{t+1})`` of eq. (12)
  and (14), the quantity whose feature expectations (eq. (15)) apprenticeship learning matches.
  With any weights this is the "perfect learner" every learner is compared to.
- ``"paper"``: problem (10): minimise ``alpha * sum_l I_l + beta * (moves) + delta *
  (BS connections)`` over paths that reach the destination within the hop limit, visit every
  cell at most once and meet the throughput threshold (10d) at every location.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator
from sklearn.utils.validation import check_is_fitted

from ._internal.checks import is_integer, is_number
from ._internal.constraints import ConstraintLike, Interval, Options, Relation, ValidatedParams
from .sim.config import SimConfig
from .sim.env import UAVEnv
from .sim.features import check_weights
from .sim.models import feature_model
from .sim.trajectories import Trajectory, rollout
from .sim.wind import RandomWind

__all__ = ["default_expert_weights", "OBJECTIVES", "Plan", "OptimalExpert", "paper_cost",
           "simple_paths", "demonstrate"]

def default_expert_weights(config: SimConfig) -> tuple[float, ...]:
    """The default expert's reward weights for ``config``'s feature model (its
    ``expert_weights``: :data:`DEFAULT_EXPERT_WEIGHTS` or
    :data:`REFERENCE_CODE_EXPERT_WEIGHTS`)."""
    return feature_model(config.feature_model).expert_weights


OBJECTIVES = ("reward", "paper")

_TIE_TOLERANCE = 1e-9
"""Relative tolerance under which two action values count as equal (lowest action id wins)."""


@dataclass(frozen=True)
class Plan:
    """The expert's open-loop plan from one start cell, following its policy table.

    ``cells`` has T+1 entries (start to end); ``moves``, ``power_indices``, ``powers_mw`` and
    ``actions`` have T, the power of step t being the one used in ``cells[t + 1]``. ``value``
    is the optimum of the objective from the start: the discounted return (``"reward"``) or
    the cost of problem (10) (``"paper"``; ``inf`` when the problem has no feasible path).
    """

    cells: tuple[int, ...]
    moves: tuple[int, ...]
    power_indices: tuple[int, ...]
    powers_mw: tuple[float, ...]
    actions: tuple[int, ...]
    value: float
    objective: str
    reaches_destination: bool

    def __len__(self) -> int:
        return len(self.actions)


def paper_cost(env: UAVEnv, cells: ArrayLike, power_indices: ArrayLike, *, alpha: float,
               beta: float, delta: float) -> float:
    """Objective (10) of a path: ``alpha * sum interference (mW) + beta * moves + delta *
    connections``.

    ``cells`` are the T+1 locations from the start, ``power_indices`` the T powers used in
    ``cells[1:]`` (no power is chosen in the start cell, so it causes no interference). By
    (10e) each location the UAV flies into gets one serving BS, so a path of T moves makes T
    BS connections (the start is not flown into).
    """
    cells = np.asarray(cells, dtype=np.int64)
    powers = np.asarray(power_indices, dtype=np.int64)
    if cells.ndim != 1 or powers.shape != (cells.size - 1,):
        raise ValueError(f"expected T+1 cells and T power indices, got {cells.size} cells and "
                         f"{powers.size} power indices")
    interference = env.world.tables.interference_mw[cells[1:], powers].sum()
    n_moves = cells.size - 1
    return float(alpha * interference + (beta + delta) * n_moves)


def simple_paths(env: UAVEnv, start: int | None = None,
                 max_moves: int | None = None) -> list[tuple[int, ...]]:
    """Every simple path (no cell twice, (10f)-(10i)) from ``start`` (default: the source) to
    the destination with at most ``max_moves`` moves (default: the hop limit), by depth-first
    search in move order. The paths of (10) before choosing powers; used to check the planner
    by enumeration and to count the problem's size."""
    cfg = env.config
    start = cfg.source_cell if start is None else start
    limit = cfg.hop_limit if max_moves is None else max_moves
    if not (is_integer(start) and 0 <= start < cfg.n_cells):
        raise ValueError(f"start = {start!r} is invalid: expected a cell id in "
                         f"0..{cfg.n_cells - 1}")
    if not (is_integer(limit) and limit >= 0):
        raise ValueError(f"max_moves = {max_moves!r} is invalid: expected an integer >= 0")
    table, goal = env.world.grid.neighbour_table, cfg.destination_cell
    found: list[tuple[int, ...]] = []
    stack: list[tuple[int, ...]] = [(int(start),)]
    while stack:
        path = stack.pop()
        if path[-1] == goal:
            found.append(path)
            continue
        if len(path) - 1 < limit:
            stack.extend(path + (int(nxt),) for nxt in table[path[-1]][::-1]
                         if nxt >= 0 and nxt not in path)
    return found


class OptimalExpert(ValidatedParams, BaseEstimator):
    """Exact finite-horizon dynamic programming over ``(cell, hops)`` (section 3.1's expert).

    Parameters
    ----------
    weights : five reward weights for ``objective="reward"``; None means the default expert's
        weights for the environment's feature model (:func:`default_expert_weights`:
        :data:`DEFAULT_EXPERT_WEIGHTS` for the paper's features). Weights given to
        :meth:`fit` override these.
    objective : ``"reward"`` (maximise the discounted return of w . phi, eq. (14)) or
        ``"paper"`` (minimise problem (10)).
    alpha : weight per mW of interference on neighbour UEs in (10). Default 1e3, i.e. one unit
        per microwatt: over the default world one step causes 0.16 to 4.7 uW, so interference
        and path length are of the same order and neither swamps the other.
    beta : weight per move (path length) in (10), default 1.
    delta : weight per BS connection in (10), default 0. By (10e) each location flown into
        gets one serving BS, so a path of T moves makes T connections and delta acts as extra
        beta; it is kept for fidelity to (10).
    gamma : discount of the return for ``objective="reward"``, default 0.99 (Table 2), the
        same as the feature expectations of eq. (15).

    Attributes
    ----------
    policy_ : int array ``[cell, hops]`` of shape (n_cells, hop_limit + 1): the optimal joint
        action in every non-terminal state; -1 in terminal states (the destination, or no
        hops left).
    value_ : float array of the same shape: the optimal value-to-go (discounted return, or the
        remaining cost of (10); 0 in terminal states; ``inf`` for (10) where the destination
        cannot be reached within the remaining hops, in which states ``policy_`` falls back to
        the admissible action that gets closest to the destination with the least
        interference).
    q_ : float array ``[cell, hops, action]``: the action values the policy maximises (for
        ``"reward"``) or minimises (``"paper"``).
    weights_ : the reward weights used (``"reward"`` only, else None).
    episode_returns_ : empty array (the planner runs no training episodes);
        ``episode_cells_`` and ``episode_powers_`` likewise, of shape (0, hop_limit + 1).

    Tie-breaking: among actions within a relative 1e-9 of the best value the lowest action id
    wins, so the plan is deterministic.

    Revisits: the DP over ``(cell, hops)`` could in principle return a walk. For ``"paper"``
    every step costs at least ``beta + delta > 0`` and whether a (cell, power) pair is
    admissible does not depend on the hop count, so cutting the loop out of a walk that
    revisits a cell gives a cheaper admissible walk that uses fewer hops: an optimal walk is a
    simple path, as (10f)-(10i) demand (``tests/test_expert.py`` checks this against brute
    force over all walks and all simple paths).
    """

    _parameter_constraints: ClassVar[Mapping[str, ConstraintLike]] = {
        "objective": Options(OBJECTIVES),
        "alpha": Interval(float, 0, None, closed="left", finite=True),
        "beta": Interval(float, 0, None, closed="left", finite=True),
        "delta": Interval(float, 0, None, closed="left", finite=True),
        "gamma": Interval(float, 0, 1, closed="right", description="0 < gamma <= 1"),
    }
    _parameter_relations: ClassVar[tuple[Relation, ...]] = (
        Relation(("beta", "delta"), lambda beta, delta: beta + delta > 0,
                 "beta = {beta!r} and delta = {delta!r} are invalid: expected beta + delta > 0 "
                 "(every move must cost something, or the optimal path need not be simple)"),
    )

    def __init__(self, weights: ArrayLike | None = None, *, objective: str = "reward",
                 alpha: float = 1e3, beta: float = 1.0, delta: float = 0.0,
                 gamma: float = 0.99) -> None:
        self.weights = weights
        self.objective = objective
        self.alpha = alpha
        self.beta = beta
        self.delta = delta
        self.gamma = gamma

    # -- fitting -----------------------------------------------------------------------------
    def _resolve_weights(self, weights: ArrayLike | None, config: SimConfig
                         ) -> NDArray[np.float64] | None:
        if self.objective == "paper":
            if weights is not None or self.weights is not None:
                raise ValueError(f"weights = {weights if weights is not None else self.weights!r}"
                                 " is invalid with objective='paper': expected None (problem "
                                 "(10) uses alpha, beta and delta)")
            return None
        chosen = weights if weights is not None else self.weights
        return check_weights(default_expert_weights(config) if chosen is None else chosen)

    def fit(self, env: UAVEnv, weights: ArrayLike | None = None) -> "OptimalExpert":
        """Solve the MDP of ``env`` (its tables at call time) exactly by backward induction."""
        self._validate_params()
        self.weights_ = self._resolve_weights(weights, env.config)
        tables = env.tables
        n_cells, horizon = tables.next_cell.shape[0], tables.hop_limit
        nxt, pw = tables.next_cell, tables.power_of_action  # [cell, action], [action]
        dest = tables.destination_cell
        maximise = self.objective == "reward"
        if maximise:
            reward = tables.features.values @ self.weights_  # [cell, hops, power]
            step_value = reward[nxt, :, pw[None, :]]  # [cell, action, hops]
            step_value = np.moveaxis(step_value, 2, 1)  # [cell, hops, action]
            discount = float(self.gamma)
        else:
            radio = env.world.tables
            cost = (self.alpha * radio.interference_mw + self.beta + self.delta)
            cost = np.where(radio.meets_threshold, cost, np.inf)[nxt, pw[None, :]]
            step_value = np.broadcast_to(cost[:, None, :], (n_cells, horizon + 1, cost.shape[1]))
            discount = 1.0
        # value-to-go; terminal states keep their value: 0 at the destination (the episode is
        # over), and at the hop limit 0 for the return or inf for (10) (destination missed)
        value = np.zeros((n_cells, horizon + 1))
        if not maximise:
            value[:, horizon] = np.inf
        value[dest, :] = 0.0
        policy = np.full((n_cells, horizon + 1), -1, dtype=np.int64)
        q_all = np.zeros((n_cells, horizon + 1, nxt.shape[1]))
        live = np.arange(n_cells) != dest
        for h in range(horizon - 1, -1, -1):  # backward induction
            q = step_value[:, h + 1, :] + discount * value[nxt, h + 1]
            signed = q if maximise else -q
            best = signed.max(axis=1, keepdims=True)
            finite = np.isfinite(best[:, 0])
            tol = _TIE_TOLERANCE * (1.0 + np.abs(np.where(finite[:, None], best, 0.0)))
            choice = np.argmax(signed >= best - tol, axis=1)  # lowest id among the best
            if not maximise and not finite[live].all():
                stuck = live & ~finite
                choice[stuck] = self._fallback(env, stuck)
            q_all[live, h] = q[live]
            policy[live, h] = choice[live]
            value[live, h] = best[live, 0] if maximise else -best[live, 0]
        self.policy_, self.value_, self.q_ = policy, value, q_all
        self.n_cells_, self.hop_limit_, self.destination_cell_ = n_cells, horizon, dest
        self.source_cell_ = tables.source_cell
        self.n_actions_ = nxt.shape[1]
        self.powers_mw_ = tuple(env.config.powers_mw)
        self.move_of_action_ = tables.move_of_action.copy()
        self.power_of_action_ = pw.copy()
        self.next_cell_ = nxt.copy()
        self.episode_returns_ = np.zeros(0)
        self.episode_cells_ = np.zeros((0, tables.hop_limit + 1), dtype=np.int64)
        self.episode_powers_ = np.zeros((0, tables.hop_limit + 1), dtype=np.int64)
        return self

    def _fallback(self, env: UAVEnv, stuck: NDArray[np.bool_]) -> NDArray[np.int64]:
        """For states where (10) is infeasible: the admissible action that brings the UAV
        closest to the destination, with the least interference (lowest id on ties)."""
        tables, radio = env.tables, env.world.tables
        nxt, pw = tables.next_cell[stuck], tables.power_of_action[None, :]
        distance = env.world.hop_distance_to_destination[nxt]
        inadmissible = ~radio.meets_threshold[nxt, pw]
        interference = radio.interference_mw[nxt, pw]
        ids = np.arange(nxt.shape[1])
        return np.array([np.lexsort((ids, interference[row], inadmissible[row], distance[row]))[0]
                         for row in range(nxt.shape[0])], dtype=np.int64)

    # -- using the policy --------------------------------------------------------------------
    def _check_fitted(self) -> None:
        check_is_fitted(self, "policy_")

    def action(self, cell: int, hops: int) -> int:
        """The optimal joint action in state ``(cell, hops)``."""
        self._check_fitted()
        if not (is_integer(cell) and 0 <= cell < self.n_cells_):
            raise ValueError(f"cell = {cell!r} is invalid: expected 0..{self.n_cells_ - 1}")
        if not (is_integer(hops) and 0 <= hops < self.hop_limit_):
            raise ValueError(f"hops = {hops!r} is invalid: expected 0..{self.hop_limit_ - 1} "
                             "(no action is left at the hop limit)")
        if cell == self.destination_cell_:
            raise ValueError(f"cell = {cell!r} is the destination: the episode is over there")
        return int(self.policy_[cell, hops])

    def act(self, obs: NDArray[np.float32], info: dict[str, Any]) -> int:
        """:class:`~uavirl_edu.sim.policies.Policy` interface: reads ``info["cell"]`` and
        ``info["hops"]``, so it recovers from any state (after a wind gust, say)."""
        return self.action(int(info["cell"]), int(info["hops"]))

    def plan(self, start_cell: int | None = None) -> Plan:
        """Follow the policy table from ``start_cell`` (default: the source) at zero hops."""
        self._check_fitted()
        start = self.source_cell_ if start_cell is None else start_cell
        if not (is_integer(start) and 0 <= start < self.n_cells_):
            raise ValueError(f"start_cell = {start_cell!r} is invalid: expected a cell id in "
                             f"0..{self.n_cells_ - 1}")
        cells, actions = [int(start)], []
        hops = 0
        while cells[-1] != self.destination_cell_ and hops < self.hop_limit_:
            action = int(self.policy_[cells[-1], hops])
            actions.append(action)
            cells.append(int(self.next_cell_[cells[-1], action]))
            hops += 1
        powers = [int(self.power_of_action_[a]) for a in actions]
        return Plan(cells=tuple(cells),
                    moves=tuple(int(self.move_of_action_[a]) for a in actions),
                    power_indices=tuple(powers),
                    powers_mw=tuple(self.powers_mw_[p] for p in powers),
                    actions=tuple(actions), value=float(self.value_[start, 0]),
                    objective=self.objective,
                    reaches_destination=cells[-1] == self.destination_cell_)


def demonstrate(env: UAVEnv, expert: OptimalExpert, n: int, rng: np.random.Generator,
                wind: float = 0.0) -> list[Trajectory]:
    """Closed-loop demonstrations of ``expert`` (fitted on ``env``) from the source cell.

    With ``wind = p > 0``, after each move that does not end the episode the UAV is pushed,
    with probability p, into a uniformly random neighbouring cell (see
    :meth:`~uavirl_edu.sim.env.UAVEnv.push`); all draws come from ``rng``. The expert re-plans
    from wherever it lands, giving ``n`` varied trajectories for behavioural cloning. Without
    wind the environment is deterministic and the expert's closed-loop rollout is the single
    optimal trajectory: ``n`` identical copies are returned (so feature expectations and
    datasets keep the weight of ``n`` demonstrations).
    """
    if not (is_integer(n) and n >= 1):
        raise ValueError(f"n = {n!r} is invalid: expected an integer >= 1")
    if not (is_number(wind) and 0.0 <= wind <= 1.0):
        raise ValueError(f"wind = {wind!r} is invalid: expected a probability in [0, 1]")
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng = {rng!r} is invalid: expected a numpy.random.Generator "
                         "(np.random.default_rng(seed))")
    if wind == 0.0:
        return [_windy_rollout(env, expert, rng, 0.0)] * int(n)
    return [_windy_rollout(env, expert, rng, float(wind)) for _ in range(int(n))]


def _windy_rollout(env: UAVEnv, expert: OptimalExpert, rng: np.random.Generator,
                   wind: float) -> Trajectory:
    return rollout(RandomWind(env, wind, rng), expert)
