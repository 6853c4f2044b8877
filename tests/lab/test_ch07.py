"""Chapter 7's exercises: the BC training set, the Gini impurity, BC from an unseen start."""

from __future__ import annotations

import numpy as np
import pytest

from uavirl_edu import lab, rollout
from uavirl_edu.bc import BehavioralCloning
from uavirl_edu.expert import demonstrate
from uavirl_edu.lab.chapters.ch07_behavioral_cloning import root_gini


@pytest.fixture(scope="module")
def setup(env, expert):
    demos = demonstrate(env, expert, 20, np.random.default_rng(0), wind=0.3)
    return env, demos, BehavioralCloning(random_state=0).fit(demos)


def test_bc_dataset(setup):
    _, demos, _ = setup
    traj = demos[0]
    assert lab.check("07-bc-dataset", (traj.obs[:-1], traj.acts), trajectory=traj).solved
    assert lab.check("07-bc-dataset", (traj.obs[1:], traj.acts), trajectory=traj
                     ).status == "not yet right"
    assert lab.check("07-bc-dataset", (traj.obs, traj.acts), trajectory=traj
                     ).status == "malformed"
    assert lab.check("07-bc-dataset", traj.obs, trajectory=traj).status == "malformed"
    assert lab.check("07-bc-dataset", None, trajectory=traj).status == "not solved yet"


def gini(labels):
    _, counts = np.unique(labels, return_counts=True)
    p = counts / counts.sum()
    return 1 - np.sum(p ** 2)


def test_gini(capsys):
    assert lab.check("07-gini", gini).solved
    assert lab.check("07-gini", lambda y: 1 - np.sum(np.unique(y, return_counts=True)[1]
                                                      / len(y))).status == "not yet right"
    assert lab.check("07-gini", lambda y: y.nonexistent).status == "malformed"
    assert "Traceback" not in capsys.readouterr().out


def test_root_gini_is_the_trees_root_impurity(setup):
    _, demos, bc = setup
    y = np.concatenate([d.acts for d in demos])
    assert root_gini(y[~bc.test_mask_]) == pytest.approx(bc.tree_.tree_.impurity[0])
    assert root_gini([1, 1, 2, 2]) == pytest.approx(0.5)
    assert root_gini([4]) == 0.0
    with pytest.raises(ValueError, match="labels"):
        root_gini([])


def test_bc_reaches(setup):
    env, _, bc = setup
    truth = bool(rollout(env, bc, start_cell=5).terminal)
    inputs = dict(env=env, policy=bc, start_cell=5)
    assert lab.check("07-bc-reaches", truth, **inputs).solved
    assert lab.check("07-bc-reaches", not truth, **inputs).status == "not yet right"
    assert lab.check("07-bc-reaches", "yes", **inputs).status == "malformed"
    assert lab.check("07-bc-reaches", None, **inputs).status == "not solved yet"
