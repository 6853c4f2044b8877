"""Behavioural cloning (section 3.5) and its depth explorer (notebook 07)."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.exceptions import NotFittedError
from sklearn.tree import DecisionTreeClassifier

from uavirl_edu import Trajectory, rollout
from uavirl_edu.bc import BehavioralCloning, accuracy_by_depth, demonstration_dataset
from uavirl_edu.expert import demonstrate
from uavirl_edu.widgets.bc_controls import BCDepthExplorer, BCDepthView
from uavirl_edu.plots.trees import action_label, plot_accuracy_by_depth


@pytest.fixture(scope="module")
def demos(env, expert) -> list[Trajectory]:
    return demonstrate(env, expert, 60, np.random.default_rng(0), wind=0.3)


def rule_trajectories(n: int, seed: int) -> list[Trajectory]:
    """Feature vectors labelled by a depth-2 rule: 0 if x0 < 0.5, else 1 if x1 < 0.5, else 2,
    with x0, x1 in {0.2, 0.8} (so any threshold between them is exact) and x2..x4 noise.
    Depth 1 cannot express the rule; depth 2 can, exactly."""
    rng = np.random.default_rng(seed)
    trajs = []
    for _ in range(n):
        obs = rng.random((5, 5))
        obs[:, :2] = rng.choice([0.2, 0.8], size=(5, 2))
        acts = np.where(obs[:-1, 0] < 0.5, 0, np.where(obs[:-1, 1] < 0.5, 1, 2))
        trajs.append(Trajectory(obs, acts))
    return trajs


def test_dataset_is_every_state_action_pair(demos):
    x, y = demonstration_dataset(demos)
    assert x.shape == (sum(len(t) for t in demos), 5)
    np.testing.assert_array_equal(x[: len(demos[0])], demos[0].obs[:-1])
    np.testing.assert_array_equal(y[: len(demos[0])], demos[0].acts)


def test_reproduces_the_expert_on_the_states_it_saw(demos, env, expert):
    bc = BehavioralCloning(random_state=0).fit(demos)
    x, y = demonstration_dataset(demos)
    train_x, train_y = x[~bc.test_mask_], y[~bc.test_mask_]
    assert bc.test_mask_.sum() == int(np.ceil(0.2 * len(y)))
    actions_of = {}
    for row, action in zip(map(tuple, train_x), train_y):
        actions_of.setdefault(row, set()).add(int(action))
    # states whose features no other state shares (almost all) get the expert's action
    unique = [row for row, acts in actions_of.items() if len(acts) == 1]
    assert len(unique) >= 0.95 * len(actions_of)
    expected = [next(iter(actions_of[row])) for row in unique]
    assert bc.predict(np.array(unique)).tolist() == expected
    # and without wind it flies the expert's own path
    traj = rollout(env, bc)
    assert traj.cells == list(expert.plan().cells)
    assert traj.acts.tolist() == list(expert.plan().actions)


def test_fits_the_training_split_exactly_when_unconstrained():
    trajs = rule_trajectories(40, seed=1)
    bc = BehavioralCloning(random_state=3).fit(trajs)
    assert bc.accuracy_ == 1.0  # the rule generalises to the held-out rows
    x, y = demonstration_dataset(trajs)
    assert bc.tree_.score(x[~bc.test_mask_], y[~bc.test_mask_]) == 1.0


def test_accuracy_depth_and_leaves_come_from_the_fitted_tree():
    trajs = rule_trajectories(50, seed=2)
    shallow = BehavioralCloning(max_depth=1, random_state=0).fit(trajs)
    exact = BehavioralCloning(max_depth=2, random_state=0).fit(trajs)
    assert isinstance(exact.tree_, DecisionTreeClassifier)
    assert exact.tree_.criterion == "gini"
    assert (shallow.depth_, shallow.n_leaves_) == (1, 2)
    assert (exact.depth_, exact.n_leaves_) == (2, 3)
    assert exact.depth_ == exact.tree_.get_depth()
    assert exact.n_leaves_ == exact.tree_.get_n_leaves()
    assert exact.accuracy_ == 1.0  # the rule itself
    assert 0.6 < shallow.accuracy_ < 0.9  # one split cannot separate three classes
    n_test = int(np.ceil(0.2 * exact.n_samples_))
    assert (shallow.accuracy_ * n_test) == pytest.approx(round(shallow.accuracy_ * n_test))


def test_held_out_split_is_seeded(demos):
    a = BehavioralCloning(max_depth=4, random_state=5).fit(demos)
    b = BehavioralCloning(max_depth=4, random_state=5).fit(demos)
    assert a.accuracy_ == b.accuracy_
    np.testing.assert_array_equal(a.tree_.tree_.value, b.tree_.tree_.value)
    g1 = BehavioralCloning(random_state=np.random.default_rng(1)).fit(demos)
    g2 = BehavioralCloning(random_state=np.random.default_rng(1)).fit(demos)
    assert g1.accuracy_ == g2.accuracy_


def test_unseen_states_get_the_trees_answer(demos):
    """No patching: an off-distribution feature vector gets exactly the tree's prediction."""
    bc = BehavioralCloning(random_state=0).fit(demos)
    odd = np.array([[0.99, 0.01, 1.0, 0.0, 0.99]])
    assert bc.act(odd[0], {}) == int(bc.tree_.predict(odd)[0])


def test_accuracy_by_depth_uses_one_split():
    trajs = rule_trajectories(50, seed=2)
    acc = accuracy_by_depth(trajs, [1, 2, None], random_state=0)
    assert acc.tolist() == [BehavioralCloning(max_depth=d, random_state=0).fit(trajs).accuracy_
                            for d in (1, 2, None)]
    assert acc[1] == 1.0 and acc[0] < 1.0
    again = accuracy_by_depth(trajs, [1, 2], random_state=np.random.default_rng(4))
    assert again.tolist() == accuracy_by_depth(trajs, [1, 2],
                                               random_state=np.random.default_rng(4)).tolist()


@pytest.mark.parametrize("params, message", [
    ({"max_depth": 0}, "max_depth = 0 is invalid"),
    ({"max_depth": 2.5}, "max_depth = 2.5 is invalid"),
    ({"test_size": 1.0}, "test_size = 1.0 is invalid"),
    ({"test_size": 0}, "test_size = 0 is invalid"),
])
def test_bad_params_raise(demos, params, message):
    with pytest.raises(ValueError, match=message):
        BehavioralCloning(**params).fit(demos)


def test_bad_trajectories_raise():
    with pytest.raises(ValueError, match="trajectories = \\[\\] is invalid"):
        BehavioralCloning().fit([])
    with pytest.raises(ValueError, match="fewer than 2 steps"):
        BehavioralCloning().fit([Trajectory(np.zeros((2, 5)), np.array([3]))])


def test_unfitted_act_raises():
    with pytest.raises(NotFittedError, match="not fitted"):
        BehavioralCloning().act(np.zeros(5), {})


# -- the depth explorer of notebook 07 ---------------------------------------------------------
def test_explorer_and_slider(demos, env):
    explorer = BCDepthExplorer(demos, env.config.powers_mw, depths=(1, 3, None), depth=3,
                               random_state=0)
    assert explorer.accuracies.tolist() == accuracy_by_depth(demos, [1, 3, None],
                                                             random_state=0).tolist()
    assert explorer.model.accuracy_ == explorer.accuracies[1]
    view = BCDepthView(explorer)
    first_png = view.image.value
    view.slider.value = 0  # depth 1
    assert explorer.depth == 1 and explorer.model.depth_ == 1
    assert explorer.summary()["n_leaves"] == explorer.model.n_leaves_ <= 2
    assert view.image.value != first_png
    view.slider.value = 2  # no limit
    assert explorer.depth is None
    assert explorer.model.accuracy_ == explorer.accuracies[2]
    with pytest.raises(ValueError, match="depth = 7 is invalid"):
        explorer.set_depth(7)


def test_plot_helpers(env):
    from matplotlib.figure import Figure

    assert action_label(5 * 6 + 2, env.config.powers_mw) == "SE 200"
    ax = Figure().add_subplot()
    artists = plot_accuracy_by_depth(ax, [1, 2, None], [0.5, 0.8, 0.9], current=None)
    assert [t.get_text() for t in ax.get_xticklabels()] == ["1", "2", "none"]
    assert len(artists) == 2  # the curve and the circle on the current depth
