"""The experiment the section-4 drawings are tested on: ``reproduce_config(fast=True,
n_runs=2)``, run once for the folder (the drawings only read it)."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="package")
def result():
    from uavirl_edu.evaluation import run_experiment
    from uavirl_edu.reproduce import reproduce_config
    return run_experiment(reproduce_config(fast=True, n_runs=2), progress=False)
