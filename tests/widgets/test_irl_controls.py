"""widgets.irl_controls: the IRLRunner controller and its view, driven like a user would."""

import numpy as np
import pytest
from matplotlib.figure import Figure

from uavirl_edu.expert import OptimalExpert
from uavirl_edu.learners import QLearningLFA
from uavirl_edu.widgets.irl_controls import irl_learners, IRLRunner, IRLRunnerView
from uavirl_edu.evaluation.budgets import Budget
from uavirl_edu.plots.training import plot_episode_returns, plot_hyper_distance

SMALL = Budget(qlearning_episodes=60, dqn_episodes=5, irl_max_iter=2)


def test_button_runs_with_the_chosen_knobs(env):
    view = IRLRunnerView(IRLRunner(env, budget=SMALL))
    c = view.controller
    assert c.result is None and "not run yet" in c.summary()
    view.epsilon.value = 0.5
    view.method.value = "projection"
    view.learner.value = "irl_qlearning"
    view.run_button.click()
    assert c.result_knobs == (pytest.approx(0.5), "projection", "irl_qlearning")
    assert c.result.method == "projection" and c.result.epsilon == pytest.approx(0.5)
    assert isinstance(c.result.policy_, QLearningLFA)
    assert c.result.policy_.episode_returns_.size == 60
    assert 1 <= c.result.n_iter_ <= 2
    assert view.image.value[:4] == b"\x89PNG"


def test_perfect_rl_converges(env):
    c = IRLRunner(env, budget=Budget(irl_max_iter=10))
    c.set_learner("irl_planner")
    irl = c.run()
    assert isinstance(irl.policy_, OptimalExpert) and irl.converged_
    assert "converged after" in c.summary() and "reaches the destination" in c.summary()


def test_every_learner_can_run(env):
    c = IRLRunner(env, budget=SMALL)
    for learner in irl_learners():
        c.set_learner(learner)
        assert c.run().n_iter_ >= 1
        assert type(c.result.policy_) is type(c.make_learner())


def test_listeners_are_called_after_each_run(env):
    c = IRLRunner(env, budget=SMALL)
    seen = []
    c.on_change.append(lambda runner: seen.append(runner.result.n_iter_))
    c.run()
    c.run()
    assert len(seen) == 2


def test_bad_knobs_raise(env):
    c = IRLRunner(env, budget=SMALL)
    with pytest.raises(ValueError, match="epsilon = 0 is invalid"):
        c.set_epsilon(0)
    with pytest.raises(ValueError, match="method = 'svm' is invalid"):
        c.set_method("svm")
    with pytest.raises(ValueError, match="learner = 'PPO' is invalid"):
        c.set_learner("PPO")



def test_plot_functions_return_artists(env):
    irl = IRLRunner(env, budget=SMALL)
    irl.set_learner("irl_qlearning")
    result = irl.run()
    ax = Figure().add_subplot()
    artists = plot_hyper_distance(ax, result, label="D")
    assert len(artists) == 2  # the curve and the epsilon line
    np.testing.assert_array_equal(artists[0].get_ydata(), result.hyper_distances_)
    assert artists[1].get_ydata()[0] == pytest.approx(result.epsilon)
    assert len(plot_episode_returns(ax, result.history_[0].episode_returns)) == 2
