"""plots.training: the hyper distance of one fit (Fig. 6), the reward per training episode and
its moving average (Figs. 7-8), the training metrics of an experiment (Fig. 9)."""

import numpy as np
import pytest
from matplotlib.figure import Figure

from uavirl_edu.evaluation import methods as registry
from uavirl_edu.evaluation.curves import trained_learners
from uavirl_edu.plots import (METRIC_LABELS, draw_training_curve, moving_average,
                              plot_episode_returns, plot_hyper_distance, plot_moving_average,
                              plot_reward_convergence, plot_training_metric)


@pytest.fixture
def ax():
    return Figure().add_subplot()


def test_moving_average_is_the_mean_of_each_window(ax):
    values = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    np.testing.assert_allclose(moving_average(values, 2), [1.5, 2.5, 3.5, 4.5])
    (line,) = plot_moving_average(ax, np.arange(10, 15), values, 3, color="r")
    np.testing.assert_array_equal(line.get_xdata(), [12, 13, 14])  # at each window's last x
    np.testing.assert_allclose(line.get_ydata(), [2.0, 3.0, 4.0])


def test_plot_episode_returns_raw_and_a_1_percent_moving_average(ax):
    returns = np.arange(500, dtype=float)
    raw, smooth = plot_episode_returns(ax, returns, colour="tab:red")
    assert raw.get_alpha() == 0.25 and smooth.get_label() == "moving average (5 episodes)"
    np.testing.assert_allclose(smooth.get_ydata(), moving_average(returns, 5))
    assert smooth.get_xdata()[0] == 4 and ax.get_ylabel() == "accumulated reward"


def test_the_training_curve_restarts_its_mean_at_each_irl_iteration(ax):
    returns = np.arange(1, 31, dtype=float)
    artists = draw_training_curve(ax, returns, 5, "title", segments=(0, 10))
    raw, first, second, boundary = artists
    np.testing.assert_array_equal(raw.get_xdata(), np.arange(1, 31))
    np.testing.assert_array_equal(first.get_xdata(), np.arange(5, 11))
    np.testing.assert_array_equal(second.get_xdata(), np.arange(15, 31))
    assert first.get_label() == "mean of 5" and second.get_label().startswith("_")
    assert boundary.get_xdata()[0] == 10.5 and ax.get_title() == "title"
    assert draw_training_curve(Figure().add_subplot(), np.array([]), 5) == []


def test_plot_hyper_distance_of_one_fit(ax, env, expert_demos):
    from uavirl_edu import ApprenticeshipLearning, OptimalExpert

    irl = ApprenticeshipLearning(OptimalExpert(), max_iter=3, random_state=0,
                                 progress=False).fit(expert_demos, env)
    line, epsilon = plot_hyper_distance(ax, irl, label="D")
    np.testing.assert_array_equal(line.get_ydata(), irl.hyper_distances_)
    assert epsilon.get_label() == f"epsilon_IRL = {irl.epsilon:g}"
    assert len(plot_hyper_distance(ax, irl, epsilon=False)) == 1


def test_plot_reward_convergence_of_an_experiment(ax, result):
    record = result.irl_records("probabilistic", "irl_qlearning")[0]
    raw, smooth = plot_reward_convergence(ax, result, "probabilistic", "irl_qlearning", 1)
    np.testing.assert_array_equal(raw.get_ydata(), record.episode_returns[0])
    assert smooth.get_color() == registry.COLOURS["irl_qlearning"]
    assert registry.LABELS["irl_qlearning"] in ax.get_title()
    (text,) = plot_reward_convergence(ax, result, "probabilistic", "irl_qlearning", 99)
    assert "IRL stopped" in text.get_text()


def test_plot_training_metric_one_band_per_trained_learner(ax, result):
    artists = plot_training_metric(ax, result, "probabilistic", "throughput_bps")
    lines = ax.get_lines()
    assert [line.get_label() for line in lines] == [
        registry.LABELS[m] for m in trained_learners(result.config)]
    assert len(artists) == 2 * len(lines)  # a line and its std band each
    assert ax.get_ylabel() == METRIC_LABELS["throughput_bps"].replace("(", "per step (")
