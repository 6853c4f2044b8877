"""The policy interface shared by the expert, the learners and the baselines, and a policy
that replays a script."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

__all__ = ["Policy", "ScriptedPolicy"]


@runtime_checkable
class Policy(Protocol):
    """Anything that picks a joint action from what :class:`~uavirl_edu.UAVEnv` returns.

    Feature-based learners read ``obs`` (eq. (11)); planners and baselines read the true state
    in ``info`` (``info["cell"]``, ``info["hops"]``).
    """

    def act(self, obs: NDArray[np.float32], info: dict[str, Any]) -> int: ...


class ScriptedPolicy:
    """Replays a fixed list of joint actions: the action at ``info["hops"]``."""

    def __init__(self, actions: Sequence[int]) -> None:
        self.actions = [int(a) for a in actions]

    def act(self, obs: NDArray[np.float32], info: dict[str, Any]) -> int:
        hops = int(info["hops"])
        if not 0 <= hops < len(self.actions):
            raise ValueError(f"info['hops'] = {hops} is invalid: the script has "
                             f"{len(self.actions)} actions")
        return self.actions[hops]
