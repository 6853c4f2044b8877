"""The policy interface shared by the expert, the learners and the baselines."""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

__all__ = ["Policy"]


@runtime_checkable
class Policy(Protocol):
    """Anything that picks a joint action from what :class:`~uavirl_edu.UAVEnv` returns.

    Feature-based learners read ``obs`` (eq. (11)); planners and baselines read the true state
    in ``info`` (``info["cell"]``, ``info["hops"]``).
    """

    def act(self, obs: NDArray[np.float32], info: dict[str, Any]) -> int: ...
