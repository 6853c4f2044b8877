"""widgets.qlearning_controls: the QLearningTrainer controller and its view, driven like a user
would (set a control's value, press train)."""

import numpy as np
import pytest
from matplotlib.figure import Figure

from uavirl_edu import DEFAULT_EXPERT_WEIGHTS
from uavirl_edu.learners import QLearningLFA
from uavirl_edu.regret import regret
from uavirl_edu.widgets.qlearning_controls import (BASIS_CHOICES, MAX_EPISODES, QLearningTrainer,
                                                   QLearningTrainerView)

SMALL = 60


def test_the_controls_set_the_settings_and_train_trains_with_them(env):
    view = QLearningTrainerView(QLearningTrainer(env, n_episodes=SMALL))
    c = view.controller
    assert c.model is None and "not trained yet" in view.status.value
    before = bytes(view.image.value)
    assert before[:4] == b"\x89PNG"
    view.basis.value = "raw"
    view.learning_rate.value = 0.01
    view.epsilon_min.value = 0.5
    view.n_episodes.value = 80
    view.seed.value = 3
    assert c.settings() == {"basis": "raw", "learning_rate": pytest.approx(0.01),
                            "epsilon_min": pytest.approx(0.5), "n_episodes": 80,
                            "random_state": 3}
    view.train_button.click()
    model = c.model
    assert isinstance(model, QLearningLFA) and c.error is None
    assert model.get_params()["basis"] == "raw" and model.random_state == 3
    assert model.learning_rate == pytest.approx(0.01) and model.epsilon_min == pytest.approx(0.5)
    assert model.theta_.shape == (36, 6) and model.episode_returns_.size == 80
    assert c.trained_settings["n_episodes"] == 80
    np.testing.assert_array_equal(c.returns, model.episode_returns_)
    # the score is the package's exact regret of that model, the path its greedy flight
    expected = regret(model, env, DEFAULT_EXPERT_WEIGHTS)
    assert c.score.normalised_source == pytest.approx(expected.normalised_source)
    assert c.path.cells[0] == env.tables.source_cell
    assert "raw [1, phi], alpha = 0.01, epsilon floor 0.5, 80 episodes, seed 3" in \
        view.status.value
    assert f"{expected.normalised_source:.3f} from the source" in view.status.value
    after = bytes(view.image.value)
    assert after[:4] == b"\x89PNG" and after != before
    assert view.train_button.disabled is False


def test_same_settings_give_the_same_model_and_the_seed_changes_it(env):
    view = QLearningTrainerView(QLearningTrainer(env, n_episodes=SMALL))
    view.train_button.click()
    first = view.controller.model.theta_.copy()
    picture = bytes(view.image.value)
    view.train_button.click()
    np.testing.assert_array_equal(view.controller.model.theta_, first)
    assert bytes(view.image.value) == picture
    view.seed.value = 1
    view.train_button.click()
    assert not np.array_equal(view.controller.model.theta_, first)
    assert view.controller.trained_settings["random_state"] == 1


def test_the_live_view_redraws_while_training(env):
    view = QLearningTrainerView(QLearningTrainer(env, n_episodes=SMALL, progress_updates=3))
    seen, frames = [], []
    view.controller.on_progress.append(lambda done, returns: seen.append((done, returns.size)))
    view.controller.on_progress.append(lambda done, returns: frames.append(
        bytes(view.image.value)))
    view.train_button.click()
    assert [done for done, _ in seen] == [20, 40, 60]
    assert all(done == size for done, size in seen)
    # the view's own listener drew each frame before ours ran; the last report is the end
    assert len(set(frames[:2])) == 2 and frames[0][:4] == b"\x89PNG"
    assert bytes(view.image.value) != frames[1]


def test_a_diverging_training_is_reported_not_raised(env):
    c = QLearningTrainer(env, basis="raw", learning_rate=1.0, n_episodes=2_000)
    view = QLearningTrainerView(c)
    before = bytes(view.image.value)
    view.train_button.click()
    assert c.model is None and c.score is None and c.path is None
    assert "diverged" in c.error and "learning_rate = 1.0" in c.error
    assert "diverged" in view.status.value
    assert bytes(view.image.value) != before
    view.learning_rate.value = 0.01
    view.n_episodes.value = SMALL
    view.train_button.click()
    assert c.error is None and c.model is not None


def test_listeners_are_called_after_each_training(env):
    c = QLearningTrainer(env, n_episodes=SMALL)
    seen = []
    c.on_change.append(lambda trainer: seen.append(trainer.trained_settings["random_state"]))
    c.train()
    c.set_seed(5)
    c.train()
    assert seen == [0, 5]


def test_bad_settings_name_the_parameter_the_value_and_what_is_allowed(env):
    c = QLearningTrainer(env, n_episodes=SMALL)
    with pytest.raises(ValueError, match=r"basis = 'Nystroem'.*\['onehot', 'raw'\]"):
        c.set_basis("Nystroem")
    with pytest.raises(ValueError, match="learning_rate = 0.*0 < learning_rate <= 1"):
        c.set_learning_rate(0)
    with pytest.raises(ValueError, match="learning_rate = 2.0 is invalid"):
        c.set_learning_rate(2.0)
    with pytest.raises(ValueError, match=r"epsilon_min = 1\.5.*\[0, 1\]"):
        c.set_epsilon_min(1.5)
    with pytest.raises(ValueError, match=rf"n_episodes = 0.*1\.\.{MAX_EPISODES}"):
        c.set_n_episodes(0)
    with pytest.raises(ValueError, match="n_episodes = 2.5 is invalid"):
        c.set_n_episodes(2.5)
    with pytest.raises(ValueError, match="seed = -1.*integer >= 0"):
        c.set_seed(-1)
    with pytest.raises(ValueError, match="seed = True is invalid"):
        c.set_seed(True)
    with pytest.raises(ValueError, match="progress_updates = 0 is invalid"):
        QLearningTrainer(env, progress_updates=0)
    with pytest.raises(ValueError, match="basis = 'tabular' is invalid"):
        QLearningTrainer(env, basis="tabular")
    assert c.settings()["basis"] == "onehot"  # a rejected value changes nothing


def test_every_basis_trains_and_the_view_offers_exactly_them(env):
    view = QLearningTrainerView(QLearningTrainer(env, n_episodes=SMALL, learning_rate=0.01))
    assert [value for _, value in view.basis.options] == list(BASIS_CHOICES)
    for basis in BASIS_CHOICES:
        view.basis.value = basis
        view.train_button.click()
        assert view.controller.model.basis == basis


def test_the_stored_output_carries_a_picture_and_draw_takes_any_figure(env):
    c = QLearningTrainer(env, n_episodes=SMALL)
    c.train()
    bundle = QLearningTrainerView(c)._repr_mimebundle_()
    assert "application/vnd.jupyter.widget-view+json" in bundle and "image/png" in bundle
    fig = Figure()
    c.draw(fig)
    assert len(fig.axes) == 3  # returns, epsilon (twin), map
    c.draw(fig, returns=c.returns[:10])
    assert "10 of 60 episodes" in fig.axes[1].texts[0].get_text()
