"""The expert's demonstrations as states of the flat MDP, checked (maximum causal entropy IRL).

:func:`demonstration_states` checks that every demonstration is one complete episode of the
env (eq. (30)'s trajectories tau, recorded with their true states) and returns its flat
states and actions (:class:`DemoStates`); :func:`mean_log_likelihood` is their mean causal
log-likelihood under a soft policy.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..sim.env import UAVEnv
from .soft_values import HopLayers, SoftValues
from ..sim.trajectories import Trajectory

__all__ = ["DemoStates", "demonstration_states", "mean_log_likelihood"]

_OBS_RTOL, _OBS_ATOL = 1e-5, 1e-6
"""How closely a demonstration's obs must match the env's feature table (obs are float32)."""


@dataclass(frozen=True)
class DemoStates:
    """The demonstrations as flat states: every (s_t, a_t) pair and each start state."""

    states: NDArray[np.int64]
    actions: NDArray[np.int64]
    starts: NDArray[np.int64]


def demonstration_states(demonstrations: object, env: UAVEnv, model: HopLayers) -> DemoStates:
    """Every demonstration must be a complete episode of ``env``: infos with the true state,
    obs equal to the env's features there, zero hops at the start, one hop and the action's
    power per step, no action after the end and an end at the last state. The cell reached is
    the action's, or one of its neighbours (a wind gust of
    :func:`~uavirl_edu.expert.demonstrate`)."""
    if not isinstance(demonstrations, Sequence) or isinstance(demonstrations, (str, bytes)):
        raise ValueError(f"demonstrations = {demonstrations!r} is invalid: expected a list of "
                         "Trajectory objects")
    if len(demonstrations) == 0:
        raise ValueError("demonstrations = [] is invalid: expected at least one Trajectory")
    tables, mdp = env.tables, model.mdp
    n_cells, n_hops, n_powers = model.shape
    values = tables.features.values
    states, actions, starts = [], [], []
    for j, traj in enumerate(demonstrations):
        name = f"demonstrations[{j}]"
        if not isinstance(traj, Trajectory):
            raise ValueError(f"{name} = {type(traj).__name__} is invalid: expected a "
                             "Trajectory")
        if traj.obs.shape[1] != values.shape[-1]:
            raise ValueError(f"{name} has {traj.obs.shape[1]} features: expected "
                             f"{values.shape[-1]}, those of env")
        if len(traj.infos) != traj.obs.shape[0] or not all(
                {"cell", "hops", "power_index"} <= set(info) for info in traj.infos):
            raise ValueError(f"{name} has no infos with 'cell', 'hops' and 'power_index' for "
                             "every state: expected a trajectory recorded from a UAVEnv "
                             "(rollout or demonstrate)")
        cell, hops, power = (np.array([info[key] for info in traj.infos])
                             for key in ("cell", "hops", "power_index"))
        for key, column, size in (("cell", cell, n_cells), ("hops", hops, n_hops),
                                  ("power_index", power, n_powers)):
            if column.dtype.kind not in "iu" or column.min() < 0 or column.max() >= size:
                raise ValueError(f"{name} has infos[...][{key!r}] = {column.tolist()}: "
                                 f"expected integers in 0..{size - 1}, those of env")
        if traj.acts.size and traj.acts.max() >= mdp.n_actions:
            raise ValueError(f"{name}.acts = {traj.acts.tolist()} is invalid: expected actions "
                             f"in 0..{mdp.n_actions - 1}, those of env")
        if not np.allclose(traj.obs, values[cell, hops, power], rtol=_OBS_RTOL, atol=_OBS_ATOL):
            raise ValueError(f"{name}.obs is not env's features phi(s) of eq. (11) at the "
                             "states in its infos: expected a trajectory recorded from this "
                             "env (same config, same UE layout)")
        moved = tables.next_cell[cell[:-1], traj.acts]  # where each action leads
        gusts = env.world.grid.neighbour_table[moved]  # or one gust further (demonstrate)
        reachable = (cell[1:] == moved) | np.any(gusts == cell[1:, None], axis=1)
        if not np.all(reachable):
            step = int(np.flatnonzero(~reachable)[0])
            raise ValueError(f"{name} moves from cell {int(cell[step])} to cell "
                             f"{int(cell[step + 1])} with action {int(traj.acts[step])}: "
                             f"expected the action's cell {int(moved[step])} or, after a gust, "
                             "one of its neighbours (no policy of env can fly it)")
        flat = model.index(cell, hops, power)
        if (hops[0] != 0 or np.any(np.diff(hops) != 1)
                or np.any(power[1:] != tables.power_of_action[traj.acts])):
            raise ValueError(f"{name} has hops {hops.tolist()} and powers {power.tolist()}: "
                             "expected zero hops at the start, then one hop and the action's "
                             "power per step, as env.step gives")
        if np.any(mdp.done[flat[:-1]]) or not mdp.done[flat[-1]]:
            raise ValueError(f"{name} is not one complete episode: expected its last state, "
                             "and only that one, to be terminal (destination or hop limit)")
        states.append(flat[:-1])
        actions.append(traj.acts)
        starts.append(flat[0])
    return DemoStates(np.concatenate(states).astype(np.int64),
                  np.concatenate(actions).astype(np.int64), np.array(starts, dtype=np.int64))


def mean_log_likelihood(values: SoftValues, demos: DemoStates) -> float:
    """``(1/N) sum_j sum_t log pi_w(a_t^j | s_t^j)`` of the N demonstrations ``demos``."""
    return float(values.log_pi[demos.states, demos.actions].sum() / demos.starts.size)
