"""Fixtures of the tests of the learners' shared pieces."""

import numpy as np
import pytest

from uavirl_edu import SimConfig, UAVEnv

W_SMALL = np.array([-0.5, -0.5, 1.0, 0.0, -1.0])
"""Reward weights of the small world: success pays, interference costs."""


@pytest.fixture(scope="module")
def small_env() -> UAVEnv:
    """A 2x3 world with a hop limit of 3, whose features tell every cell apart."""
    return UAVEnv(SimConfig(n_rows=2, n_cols=3, hop_limit=3, ue_layout="random", n_ues=12,
                            ue_seed=9, source_cell=0, destination_cell=5), weights=W_SMALL)
