"""Chapter 3's exercises: the features phi(s) of eq. (11), the feature expectation mu_E of
eq. (15), and the exact expert."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...sim.env import UAVEnv
from ...expert import OptimalExpert
from ...irl.apprenticeship import feature_expectation
from ...sim.trajectories import Trajectory
from ..checker import Exercise, close, register, same_list

def _phi(cell: int, hops: int, power_index: int, *, env: UAVEnv) -> NDArray[np.float64]:
    """Eq. (11) for the state (cell, hops, power index) of ``env`` (its feature table)."""
    return np.array(env.features(cell, hops, power_index), dtype=float)


register(Exercise(
    key="03-features",
    title="eq. (11), the feature vector phi(s) of a state (cell, hops, power index)",
    reference=_phi,
    cases=[(0, 0, 0), (7, 1, 5), (11, 2, 3), (24, 6, 5), (12, 4, 1), (3, 8, 2), (19, 7, 0)],
    hidden_cases=[(6, 3, 4), (18, 5, 1)],
    compare=close(rtol=1e-6, atol=1e-9),
    inputs=("env",),
    hint="each feature lies in [0, 1]: the table of part 1 says what each one divides by "
         "(a largest value, or a min-max range over every cell and power of the radio tables); "
         "return 5 numbers",
))


def _mu(*, trajectories: Sequence[Trajectory], gamma: float) -> NDArray[np.float64]:
    return feature_expectation(trajectories, gamma)


register(Exercise(
    key="03-feature-expectation",
    title="eq. (15), the expert's feature expectation mu_E of a set of demonstrations",
    reference=_mu,
    compare=close(rtol=1e-6, atol=1e-9),
    inputs=("trajectories", "gamma"),
    hint="eq. (15) as printed discounts every state of a trajectory from the start (weight 1 "
         "for the first), then averages over the trajectories; count the states of one "
         "demonstration and its discount weights before you sum; 5 numbers",
))


def _expert_path(*, env: UAVEnv, weights: ArrayLike) -> list[int]:
    """The cells of the exact expert's plan from the source for ``weights``, start included."""
    return [int(cell) for cell in OptimalExpert(weights).fit(env).plan().cells]


register(Exercise(
    key="03-expert-path",
    title="predict the cells the exact expert flies when interference costs nothing",
    reference=_expert_path,
    compare=same_list("the exact expert's path"),
    inputs=("env", "weights"),
    hint="without an interference cost every step at full power earns throughput: is one more "
         "step (a move off the grid counts) worth more than what a hop costs, and until when? "
         "Then confirm it with the exact expert of part 3 fitted on these weights; answer the "
         "list of cells, the source first, as ints",
))
