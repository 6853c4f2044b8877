"""Trajectories (eq. 30): the features visited and the actions taken, their rollout, and
safe ``.npz`` files of them."""

from __future__ import annotations

import os
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .env import UAVEnv
from .io import atomic_write
from .policies import Policy

__all__ = ["Trajectory", "rollout", "save_trajectories", "load_trajectories",
           "TRAJECTORY_FORMAT_VERSION"]

TRAJECTORY_FORMAT_VERSION = 1
"""Version of the file layout written by :func:`save_trajectories`."""
_FORMAT_KIND = "uavirl_edu.trajectories"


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


def rollout(env: UAVEnv, policy: Policy, *, start_cell: int | None = None,
            seed: int | None = None) -> Trajectory:
    """Run ``policy`` in ``env`` for one episode from ``start_cell`` (default: the source)."""
    options = None if start_cell is None else {"start_cell": start_cell}
    obs, info = env.reset(seed=seed, options=options)
    observations, actions, infos = [obs], [], [info]
    terminated = truncated = info["cell"] == env.config.destination_cell
    while not (terminated or truncated):
        action = int(policy.act(obs, info))
        obs, _, terminated, truncated, info = env.step(action)
        observations.append(obs)
        actions.append(action)
        infos.append(info)
    return Trajectory(np.array(observations), np.array(actions, dtype=np.int64), tuple(infos),
                      terminal=bool(terminated))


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
        columns[key] = column
    return keys, columns


def save_trajectories(path: str | os.PathLike, trajs: Sequence[Trajectory]) -> Path:
    """Write ``trajs`` to ``path`` as an ``.npz`` file, atomically (temp file, then rename).

    Layout (format version 1): ``obs`` (all states stacked), ``acts``, ``n_states`` per
    trajectory, ``terminal``, ``has_infos``, ``info_keys`` and one ``info:<key>`` array per
    info key; no pickled objects. Returns the path written.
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


def load_trajectories(path: str | os.PathLike) -> list[Trajectory]:
    """Read a file written by :func:`save_trajectories` (no pickle).

    A missing file raises ``FileNotFoundError``; a truncated or corrupted file, another
    format version or a missing array raises ``ValueError`` naming the file.
    """
    target = Path(path)
    if not target.is_file():
        raise FileNotFoundError(f"trajectories file {str(target)!r} does not exist")

    def bad(reason: str) -> ValueError:
        return ValueError(f"{str(target)!r} is not a valid trajectories file: {reason}")

    try:
        with zipfile.ZipFile(target) as archive:  # numpy reads members without their CRC
            damaged = archive.testzip()
        if damaged is not None:
            raise zipfile.BadZipFile(f"bad CRC-32 for {damaged}")
        with np.load(target, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as error:
        raise bad(f"it is truncated or corrupted ({type(error).__name__}: {error})") from error
    required = ("kind", "format_version", "obs", "acts", "n_states", "terminal", "has_infos",
                "info_keys")
    missing = [name for name in required if name not in arrays]
    if missing:
        raise bad(f"missing arrays {missing}")
    if arrays["kind"].shape != () or str(arrays["kind"]) != _FORMAT_KIND:
        raise bad(f"kind = {arrays['kind']!r}, expected {_FORMAT_KIND!r}")
    version = arrays["format_version"]
    if version.shape != () or int(version) != TRAJECTORY_FORMAT_VERSION:
        raise bad(f"format version {version.tolist()!r}, this version of uavirl_edu reads version "
                  f"{TRAJECTORY_FORMAT_VERSION}")
    keys = [str(key) for key in arrays["info_keys"]]
    missing = [f"info:{key}" for key in keys if f"info:{key}" not in arrays]
    if missing:
        raise bad(f"missing arrays {missing}")
    n_states, obs, acts = arrays["n_states"], arrays["obs"], arrays["acts"]
    n = n_states.size
    total = int(n_states.sum()) if n else 0
    if (n_states.ndim != 1 or (n and n_states.min() < 1) or obs.ndim != 2
            or obs.shape[0] != total or acts.shape != (total - n,)
            or arrays["terminal"].shape != (n,) or arrays["has_infos"].shape != (n,)
            or any(arrays[f"info:{key}"].shape != (total,) for key in keys)):
        raise bad("the array sizes disagree (expected obs and every info with sum(n_states) "
                  "rows, acts with sum(n_states) - len(n_states))")
    trajs = []
    starts = np.concatenate([[0], np.cumsum(n_states)])
    for i in range(n):
        lo, hi = int(starts[i]), int(starts[i + 1])
        infos: tuple[dict[str, Any], ...] = ()
        if arrays["has_infos"][i]:
            infos = tuple({key: arrays[f"info:{key}"][row].item() for key in keys}
                          for row in range(lo, hi))
        try:
            trajs.append(Trajectory(obs[lo:hi], acts[lo - i:hi - i - 1], infos,
                                    terminal=bool(arrays["terminal"][i])))
        except ValueError as error:
            raise bad(f"trajectory {i}: {error}") from error
    return trajs
