"""widgets.dqn_controls: the DQNTrainer controller and its view, driven like a user would."""

import numpy as np
import pytest
from matplotlib.figure import Figure

from uavirl_edu.learners import DQN
from uavirl_edu.widgets.dqn_controls import MAX_EPISODES, DQNTrainer, DQNTrainerView
from uavirl_edu.evaluation.budgets import dqn_panel_episodes as default_episodes


def test_the_view_trains_with_the_chosen_settings(env):
    view = DQNTrainerView(DQNTrainer(env, n_episodes=60))
    c = view.controller
    assert c.model is None and "not trained yet" in view.status.value
    before = bytes(view.image.value)
    view.episodes.value = 100
    view.learning_rate.value = 10 ** -2.5
    view.target_update.value = 0
    view.double_q.value = False
    view.loss.value = "mse"
    view.epsilon_min.value = 0.2
    view.seed.value = 3
    assert c.settings() == {"n_episodes": 100, "learning_rate": pytest.approx(10 ** -2.5),
                            "target_update": 0, "double_q": False, "loss": "mse",
                            "epsilon_min": pytest.approx(0.2), "seed": 3}
    view.train_button.click()
    model = c.model
    assert isinstance(model, DQN) and model.episode_returns_.size == 100
    assert model.target_update is None and model.double_q is False and model.loss == "mse"
    assert model.epsilon_min == pytest.approx(0.2) and model.random_state == 3
    assert model.learning_rate == pytest.approx(10 ** -2.5)
    assert c.trained_settings["n_episodes"] == 100 and c.returns.size == 100
    assert 0.0 <= c.regret.normalised_source and c.flight.cells[0] == env.config.source_cell
    assert "normalised regret from the source" in view.status.value
    assert view.image.value[:4] == b"\x89PNG" and bytes(view.image.value) != before
    assert not view.train_button.disabled


def test_the_picture_follows_training_live(env):
    c = DQNTrainer(env, n_episodes=40)
    view = DQNTrainerView(c)
    seen = []
    c.on_change.append(lambda t: seen.append((t.returns.size, t.model is None,
                                              bytes(view.image.value))))
    c.train()
    sizes = [size for size, _, _ in seen]
    assert sizes == list(range(8, 41, 8)) + [40]       # every fifth of the episodes, then done
    assert all(live for _, live, _ in seen[:-1]) and not seen[-1][1]
    assert len({png for _, _, png in seen}) == len(seen)  # the picture changed every time


def test_same_seed_same_result_other_seed_other_result(env):
    c = DQNTrainer(env, n_episodes=40)
    first = c.train().episode_returns_.copy()
    assert np.array_equal(c.train().episode_returns_, first)
    c.set_seed(1)
    assert not np.array_equal(c.train().episode_returns_, first)


def test_the_settings_reach_the_learner(env):
    c = DQNTrainer(env, n_episodes=30)
    c.set_target_update(100)
    c.set_learning_rate(0.01)
    learner = c.make_learner()
    assert (learner.target_update, learner.learning_rate, learner.n_episodes) == (100, 0.01, 30)
    c.set_target_update(0)
    assert c.make_learner().target_update is None


@pytest.mark.parametrize("setter, value, allowed", [
    ("set_n_episodes", 0, f"an integer from 1 to {MAX_EPISODES}"),
    ("set_n_episodes", 2.5, "an integer"),
    ("set_learning_rate", 0.0, "a number in (0, 1]"),
    ("set_learning_rate", float("nan"), "a number in (0, 1]"),
    ("set_target_update", -1, "an integer >= 0"),
    ("set_double_q", "yes", "True or False"),
    ("set_loss", "l1", "['mse', 'huber']"),
    ("set_epsilon_min", 1.5, "a number in [0, 1]"),
    ("set_seed", -2, "an integer >= 0"),
])
def test_bad_settings_name_the_parameter_the_value_and_what_is_allowed(env, setter, value,
                                                                       allowed):
    c = DQNTrainer(env, n_episodes=30)
    before = c.settings()
    with pytest.raises(ValueError) as error:
        getattr(c, setter)(value)
    name = setter.removeprefix("set_")
    assert f"{name} = {value!r} is invalid" in str(error.value)
    assert allowed in str(error.value)
    assert c.settings() == before


def test_a_rejected_value_shows_in_the_status_and_the_control_goes_back(env):
    view = DQNTrainerView(DQNTrainer(env, n_episodes=30))
    view.seed.value = -1
    assert "seed = -1 is invalid" in view.status.value
    assert view.seed.value == 0 and view.controller.seed == 0


def test_the_view_carries_a_static_picture(env):
    bundle = DQNTrainerView(DQNTrainer(env, n_episodes=30))._repr_mimebundle_()
    assert "image/png" in bundle and "application/vnd.jupyter.widget-view+json" in bundle


def test_draw_before_and_after_training(env):
    c = DQNTrainer(env, n_episodes=30)
    fig = Figure()
    c.draw(fig)
    assert fig.axes[0].texts[0].get_text() == "press train"
    c.train()
    c.draw(fig)
    assert "normalised regret" in fig.axes[1].get_title()
    assert len(fig.axes[0].lines) == 2  # raw and moving average


def test_default_budget():
    assert default_episodes(fast=False) == 500 and default_episodes(fast=True) == 100
