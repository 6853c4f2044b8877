"""Shared fixtures of the widget tests."""

from __future__ import annotations

import pytest

from .support import TINY_BUDGET

@pytest.fixture
def tiny():
    """The tiny :class:`~uavirl_edu.evaluation.budgets.Budget`."""
    from uavirl_edu.evaluation.budgets import Budget

    return Budget(**TINY_BUDGET)


@pytest.fixture
def controller(tiny):
    """A fresh simulator controller on the tiny budget, seeded 0."""
    from uavirl_edu.widgets.simulator import SimulatorController

    return SimulatorController(budget=tiny, random_state=0)
