"""Trajectories (eq. 27): the features visited and the actions taken, and their rollout."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .env import UAVEnv
from .policies import Policy

__all__ = ["Trajectory", "rollout"]


@dataclass(frozen=True)
class Trajectory:
    """One episode: ``obs`` has T+1 rows (phi(s_0) .. phi(s_T)), ``acts`` has T entries.

    ``infos`` holds the environment's info dict of each of the T+1 states; ``terminal`` is
    True when the episode ended at the destination.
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
