"""Shared fixtures of the test suite.

The fixtures build what many test modules built again and again. An object no test mutates (a
fitted expert, its demonstration, the paper's world) is built once per session; an environment,
which tests step, reset and re-weight, is built once per module, as each module's own copy was.
The package is imported inside each fixture, so a renamed module only breaks the tests that use
its fixture, not the collection of the whole suite.
"""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture(scope="module")
def env():
    """The paper's world, ``UAVEnv()``: one per test module (tests step, reset and re-weight
    it, so modules do not share it)."""
    from uavirl_edu import UAVEnv
    return UAVEnv()


@pytest.fixture(scope="module")
def code_env():
    """The world of the authors' code, ``UAVEnv(SimConfig.from_model_preset("reference-code"))``:
    one per test module, as ``env``."""
    from uavirl_edu import SimConfig, UAVEnv
    return UAVEnv(SimConfig.from_model_preset("reference-code"))


@pytest.fixture(scope="session")
def expert():
    """``OptimalExpert().fit(UAVEnv())``, the exact expert of the paper's world. Session-scoped:
    a fitted expert is only read (act, action, plan), never refitted by the tests using it."""
    from uavirl_edu import OptimalExpert, UAVEnv
    return OptimalExpert().fit(UAVEnv())


@pytest.fixture(scope="session")
def expert_demos(expert):
    """``demonstrate(UAVEnv(), expert, 1, np.random.default_rng(0))``: the expert's one
    windless demonstration, as a list. Session-scoped: read only (copy the list to add to it)."""
    from uavirl_edu import UAVEnv
    from uavirl_edu.expert import demonstrate
    return demonstrate(UAVEnv(), expert, 1, np.random.default_rng(0))


@pytest.fixture(scope="session")
def world():
    """The paper's world, ``World()``. Session-scoped: its grid and tables are only read."""
    from uavirl_edu.sim.world import World
    return World()
