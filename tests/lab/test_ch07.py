"""Chapter 7's exercises: the BC training set, the Gini impurity, the starts BC gets home from."""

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


def test_bc_arrivals(setup, capsys):
    env, _, bc = setup
    inputs = dict(env=env, policy=bc)
    starts = [c for c in range(env.config.n_cells) if c != env.config.destination_cell]
    truth = [c for c in starts if rollout(env, bc, start_cell=c).terminal]
    assert 0 < len(truth) < len(starts)  # the answer is neither "all" nor "none"
    assert lab.check("07-bc-arrivals", truth, **inputs).solved
    # plausible wrong answers: the destination counted as a start, the hop-limited flights kept
    with_destination = sorted(truth + [env.config.destination_cell])
    assert lab.check("07-bc-arrivals", with_destination, **inputs).status == "not yet right"
    assert lab.check("07-bc-arrivals", starts, **inputs).status == "not yet right"
    # the verdict does not tell how many starts arrive (that would give the list away)
    assert f"expected {len(truth)} items" not in capsys.readouterr().out
    assert lab.check("07-bc-arrivals", True, **inputs).status == "malformed"
    assert lab.check("07-bc-arrivals", None, **inputs).status == "not solved yet"
