"""Chapter 3's exercises: the features phi(s) of eq. (11), the feature expectation mu_E of
eq. (15), and the exact expert."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...env import UAVEnv
from ...expert import OptimalExpert
from ...irl import feature_expectation
from ...trajectories import Trajectory
from ..checker import Exercise, close, equal, register


def _phi(cell: int, hops: int, power_index: int, *, env: UAVEnv) -> NDArray[np.float64]:
    """Eq. (11) for the state (cell, hops, power index) of ``env`` (its feature table)."""
    return np.array(env.features(cell, hops, power_index), dtype=float)


register(Exercise(
    key="03-features",
    title="eq. (11), the feature vector phi(s) of a state (cell, hops, power index)",
    reference=_phi,
    cases=[(0, 0, 0), (6, 1, 5), (11, 2, 3), (24, 6, 5), (12, 4, 1), (3, 8, 2), (19, 7, 0)],
    compare=close(rtol=1e-6, atol=1e-9),
    inputs=("env",),
    hint="phi = (hop distance / largest hop distance, hops / hop limit, 1 in the destination, "
         "throughput and interference each min-max scaled over all cells and powers of "
         "env.world.tables); return 5 numbers",
))


def _mu(*, trajectories: Sequence[Trajectory], gamma: float) -> NDArray[np.float64]:
    return feature_expectation(trajectories, gamma)


register(Exercise(
    key="03-feature-expectation",
    title="eq. (15), the expert's feature expectation mu_E of a set of demonstrations",
    reference=_mu,
    compare=close(rtol=1e-6, atol=1e-9),
    inputs=("trajectories", "gamma"),
    hint="for each trajectory sum gamma^t phi(s_t) over its states t = 0, 1, ..., T (eq. (15) "
         "as printed, the start included: traj.obs), then average over the trajectories; "
         "5 numbers",
))


def _expert_moves(*, env: UAVEnv, weights: ArrayLike) -> int:
    """Moves of the exact expert's plan from the source for ``weights``."""
    return len(OptimalExpert(weights).fit(env).plan())


register(Exercise(
    key="03-expert-moves",
    title="predict the number of moves of the exact expert when interference costs nothing",
    reference=_expert_moves,
    compare=equal(),
    inputs=("env", "weights"),
    hint="without an interference cost every step at 200 mW earns throughput; ask whether "
         "an extra step (a move off the grid counts) is worth more than the hop cost, "
         "then check with OptimalExpert(weights).fit(env).plan(); answer an int",
))
