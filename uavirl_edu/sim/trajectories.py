"""Trajectories (eq. (30)): the features visited and the actions taken, their rollout, and
safe ``.npz`` files of them."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import DTypeLike, NDArray

from .config import MAX_TABLE_BYTES
from .env import N_MOVES, UAVEnv
from .._internal.atomic_files import atomic_write
from .._internal.checks import is_integer
from .._internal.loading import FileCheck
from .policies import Policy, ScriptedPolicy
from .models.reference_code import demonstration_actions

__all__ = ["Trajectory", "rollout", "fly_authors_demonstration", "save_trajectories",
           "load_trajectories", "TRAJECTORY_FORMAT_VERSION", "MAX_ACTIONS"]

TRAJECTORY_FORMAT_VERSION = 1
"""Version of the file layout written by :func:`save_trajectories`."""
_FORMAT_KIND = "uavirl_edu.trajectories"
MAX_ACTIONS = math.isqrt(N_MOVES * MAX_TABLE_BYTES // 8)
"""A bound on the number of actions of any world: its tables hold, for each of at least
``n_powers = n_actions / 6`` states, one 8-byte successor per action, within
:data:`~uavirl_edu.sim.config.MAX_TABLE_BYTES`. A stored action is below it."""


@dataclass(frozen=True, eq=False)
class Trajectory:
    """One episode: ``obs`` has T+1 rows (phi(s_0) .. phi(s_T)), ``acts`` has T entries.

    ``infos`` holds the environment's info dict of each of the T+1 states; ``terminal`` is
    True when the episode ended at the destination. Two trajectories are equal when their
    obs, acts and terminal flags are (infos are not compared).
    """

    obs: NDArray[np.float64]
    acts: NDArray[np.int64]
    infos: tuple[dict[str, Any], ...] = field(default=(), compare=False)
    terminal: bool = False

    def __post_init__(self) -> None:
        obs = np.asarray(self.obs, dtype=np.float64)
        acts = np.asarray(self.acts, dtype=np.int64)
        if obs.ndim != 2:
            raise ValueError(f"expected obs to be a 2-D array (T+1, n_features), got shape "
                             f"{obs.shape}")
        if acts.ndim != 1:
            raise ValueError(f"expected acts to be a 1-D array, got shape {acts.shape}")
        if obs.shape[0] != acts.shape[0] + 1:
            raise ValueError(f"expected obs to have one more row than acts, got {obs.shape[0]} "
                             f"and {acts.shape[0]}")
        if not np.all(np.isfinite(obs)):
            raise ValueError("expected obs to hold finite numbers only")
        if acts.size and acts.min() < 0:
            raise ValueError(f"expected acts >= 0, got {int(acts.min())}")
        if self.infos and len(self.infos) != obs.shape[0]:
            raise ValueError(f"expected infos to have one entry per state ({obs.shape[0]}), "
                             f"got {len(self.infos)}")
        object.__setattr__(self, "obs", obs)
        object.__setattr__(self, "acts", acts)
        object.__setattr__(self, "infos", tuple(self.infos))
        object.__setattr__(self, "terminal", bool(self.terminal))

    def __len__(self) -> int:
        return int(self.acts.size)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Trajectory):
            return NotImplemented
        return (np.array_equal(self.obs, other.obs) and np.array_equal(self.acts, other.acts)
                and self.terminal == other.terminal)

    __hash__ = None  # type: ignore[assignment]  # holds arrays: unhashable, like a list

    @property
    def cells(self) -> list[int]:
        """The cells visited, from the infos."""
        return [int(info["cell"]) for info in self.infos]

    @property
    def power_indices(self) -> list[int]:
        """The power index of each state, from the infos."""
        return [int(info["power_index"]) for info in self.infos]

    def metric(self, key: str) -> NDArray[np.float64]:
        """One info entry along the trajectory (e.g. ``"throughput_bps"``), T+1 values."""
        return np.array([float(info[key]) for info in self.infos])


def rollout(env: UAVEnv | gym.Wrapper, policy: Policy, *, start_cell: int | None = None,
            seed: int | None = None) -> Trajectory:
    """Run ``policy`` in ``env`` for one episode from ``start_cell`` (default: the source).

    ``env`` is a :class:`~uavirl_edu.sim.env.UAVEnv` or a wrapper of one, e.g. the wind of
    :mod:`uavirl_edu.sim.wind`: every flight of the package goes through this loop."""
    options = None if start_cell is None else {"start_cell": start_cell}
    obs, info = env.reset(seed=seed, options=options)
    observations, actions, infos = [obs], [], [info]
    terminated = truncated = info["cell"] == env.unwrapped.config.destination_cell
    while not (terminated or truncated):
        action = int(policy.act(obs, info))
        obs, _, terminated, truncated, info = env.step(action)
        observations.append(obs)
        actions.append(action)
        infos.append(info)
    return Trajectory(np.array(observations), np.array(actions, dtype=np.int64), tuple(infos),
                      terminal=bool(terminated))


def fly_authors_demonstration(env: UAVEnv) -> Trajectory:
    """The authors' stored human demonstration (``reference_code.DEMO_CELLS`` at
    ``reference_code.DEMO_POWERS_MW``) flown in ``env``, whose power set must hold its powers
    (the code's ``reference_code.POWERS_MW`` does)."""
    actions = demonstration_actions(env.world.grid.neighbour_table, env.config.powers_mw)
    return rollout(env, ScriptedPolicy(actions))


def _info_arrays(trajs: Sequence[Trajectory]) -> tuple[list[str], dict[str, NDArray]]:
    """The infos of every state as one numeric array per key (zeros for trajectories
    without infos; ``has_infos`` tells them apart)."""
    keys: list[str] | None = None
    for i, traj in enumerate(trajs):
        for info in traj.infos:
            these = sorted(info)
            if keys is None:
                keys = these
            elif these != keys:
                raise ValueError(f"trajectory {i} has info keys {these}, expected the same keys "
                                 f"{keys} in every state")
    keys = keys or []
    columns: dict[str, NDArray] = {}
    for key in keys:
        values = []
        for traj in trajs:
            if traj.infos:
                values.extend(info[key] for info in traj.infos)
            else:
                values.extend([0] * (len(traj) + 1))
        column = np.asarray(values)
        if column.dtype.kind not in "biuf":
            raise ValueError(f"info key {key!r} holds {column.dtype} values: expected numbers "
                             "(int, float or bool) to store without pickle")
        if column.dtype.kind == "f" and not np.isfinite(column).all():
            bad = column[~np.isfinite(column)][0]
            raise ValueError(f"info key {key!r} holds {bad.item()!r}: expected finite numbers")
        columns[key] = column
    return keys, columns


def save_trajectories(path: str | os.PathLike, trajs: Sequence[Trajectory]) -> Path:
    """Write ``trajs`` to ``path`` as an ``.npz`` file, atomically (temp file, then rename).

    Layout (format version 1): ``obs`` (all states stacked), ``acts``, ``n_states`` per
    trajectory, ``terminal``, ``has_infos``, ``info_keys`` and one ``info:<key>`` array per
    info key (finite numbers); no pickled objects. Returns the path written.
    """
    trajs = list(trajs)
    for i, traj in enumerate(trajs):
        if not isinstance(traj, Trajectory):
            raise ValueError(f"trajs[{i}] = {type(traj).__name__} is invalid: expected a "
                             "Trajectory")
    widths = {traj.obs.shape[1] for traj in trajs}
    if len(widths) > 1:
        raise ValueError(f"trajectories have {sorted(widths)} features: expected one width")
    keys, columns = _info_arrays(trajs)
    arrays: dict[str, NDArray] = {
        "kind": np.array(_FORMAT_KIND),
        "format_version": np.array(TRAJECTORY_FORMAT_VERSION, dtype=np.int64),
        "obs": np.concatenate([t.obs for t in trajs]) if trajs else np.zeros((0, 0)),
        "acts": np.concatenate([t.acts for t in trajs]) if trajs else np.zeros(0, np.int64),
        "n_states": np.array([len(t) + 1 for t in trajs], dtype=np.int64),
        "terminal": np.array([t.terminal for t in trajs], dtype=bool),
        "has_infos": np.array([bool(t.infos) for t in trajs], dtype=bool),
        "info_keys": np.array(keys, dtype=np.str_),
    }
    arrays.update({f"info:{key}": column for key, column in columns.items()})
    return atomic_write(path, lambda handle: np.savez_compressed(handle, **arrays))


def load_trajectories(path: str | os.PathLike, *, n_actions: int | None = None
                      ) -> list[Trajectory]:
    """Read a file written by :func:`save_trajectories` (no pickle).

    ``n_actions`` (e.g. ``env.action_space.n``) bounds the stored actions to
    ``0..n_actions - 1``; by default they are bounded by :data:`MAX_ACTIONS`, more than any
    world has.

    A missing file raises ``FileNotFoundError`` and a directory ``IsADirectoryError``. Any
    other defect raises ``ValueError`` naming the file and the field: a truncated or
    corrupted file, another format version, a missing or unexpected array, an array header
    declaring more data than the file holds (checked before anything is allocated), and every
    field's dtype, shape and range: ``obs`` finite floats (sum(n_states), n_features),
    ``acts`` integers in 0..n_actions - 1 (sum(n_states) - len(n_states),), ``n_states``
    integers >= 1, ``terminal`` and ``has_infos`` booleans (len(n_states),), ``info_keys``
    distinct sorted texts, each ``info:<key>`` finite numbers (sum(n_states),). A ``path``
    that is not a ``str`` or an ``os.PathLike`` is a ``ValueError`` naming it.
    """
    check = FileCheck(path, "trajectories")
    if n_actions is not None and not (is_integer(n_actions) and 1 <= n_actions <= MAX_ACTIONS):
        raise ValueError(f"n_actions = {n_actions!r} is invalid: expected None or an integer "
                         f"in 1..{MAX_ACTIONS}")
    action_limit = MAX_ACTIONS if n_actions is None else int(n_actions)
    arrays = check.npz()
    check.members(arrays, ("kind", "format_version"), arrays)  # the layout's version first
    kind = arrays["kind"]
    if not (kind.shape == () and kind.dtype.kind == "U" and str(kind) == _FORMAT_KIND):
        shown = kind.tolist() if kind.shape == () else f"an array of shape {kind.shape}"
        raise check.error(f"= {shown!r} is invalid: expected {_FORMAT_KIND!r}", "kind")
    version = arrays["format_version"]
    if not (version.shape == () and version.dtype.kind in "iu"
            and int(version) == TRAJECTORY_FORMAT_VERSION):
        shown = version.tolist() if version.shape == () else f"of shape {version.shape}"
        raise check.error(f"says format version {shown}, this version of "
                          f"uavirl_edu reads version {TRAJECTORY_FORMAT_VERSION}",
                          "format_version")
    check.members(arrays, _REQUIRED, [name for name in arrays if name.startswith("info:")])
    keys = [str(key) for key in check.array("info_keys", arrays["info_keys"], np.str_, (None,))]
    if keys != sorted(set(keys)):
        raise check.error(f"= {keys!r} is invalid: expected distinct keys in sorted order",
                          "info_keys")
    check.members(arrays, [*_REQUIRED, *(f"info:{key}" for key in keys)])
    n_states = check.array("n_states", arrays["n_states"], np.int64, (None,), low=1)
    n = n_states.size
    obs_rows = arrays["obs"].shape[0] if arrays["obs"].ndim else 0
    if n and n_states.max() > obs_rows:  # also keeps the sum below from overflowing
        raise check.error(f"holds {int(n_states.max())} states for one trajectory, but obs has "
                          f"{obs_rows} rows: the array sizes disagree", "n_states")
    total = int(n_states.sum())

    def sized(name: str, dtype: DTypeLike, shape: tuple[int | None, ...],
              **checks: Any) -> NDArray:
        """Field ``name`` checked, its sizes against n_states'."""
        value = arrays[name]
        if isinstance(value, np.ndarray) and (value.ndim != len(shape) or any(
                want is not None and have != want for have, want in zip(value.shape, shape))):
            raise check.error(f"has shape {value.shape}: the array sizes disagree (expected obs "
                              "and every info:<key> with sum(n_states) rows, acts with "
                              "sum(n_states) - len(n_states) entries, terminal and has_infos "
                              f"with len(n_states); here sum(n_states) = {total} and "
                              f"len(n_states) = {n})", name)
        return check.array(name, value, dtype, shape, **checks)

    obs = sized("obs", np.float64, (total, None))
    acts = sized("acts", np.int64, (total - n,), high=action_limit - 1)
    terminal = sized("terminal", np.bool_, (n,))
    has_infos = sized("has_infos", np.bool_, (n,))
    columns: dict[str, list[Any]] = {}
    for key in keys:
        name = f"info:{key}"
        column = arrays[name]
        if column.dtype.kind not in "biuf":
            raise check.error(f"has dtype {column.dtype}, expected numbers (bool, int or "
                              "float)", name)
        columns[key] = sized(name, column.dtype, (total,)).tolist()
    trajs = []
    starts = np.concatenate([[0], np.cumsum(n_states)])
    for i in range(n):
        lo, hi = int(starts[i]), int(starts[i + 1])
        infos: tuple[dict[str, Any], ...] = ()
        if has_infos[i]:
            infos = tuple({key: columns[key][row] for key in keys} for row in range(lo, hi))
        try:
            trajs.append(Trajectory(obs[lo:hi], acts[lo - i:hi - i - 1], infos,
                                    terminal=bool(terminal[i])))
        except ValueError as error:  # obs and the sizes are checked: acts < 0
            raise check.error(f"of trajectory {i}: {error}", "acts") from error
    return trajs


_REQUIRED = ("kind", "format_version", "obs", "acts", "n_states", "terminal", "has_infos",
             "info_keys")
"""The arrays of every trajectories file (besides one ``info:<key>`` per info key)."""
