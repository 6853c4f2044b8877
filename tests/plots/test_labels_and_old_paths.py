"""plots.labels holds the metrics' and channels' labels once, and every drawing the chapters
import from its old module is the same object as the one in uavirl_edu.plots."""

import importlib

import pytest

import uavirl_edu.plots as plots
from uavirl_edu.sim.config import CHANNELS
from uavirl_edu.evaluation import STEP_METRICS
from uavirl_edu.plots import (CHANNEL_LABELS, METRIC_LABELS, METRIC_SCALE, METRIC_SHORT,
                              PANEL_METRICS)


def test_every_metric_and_channel_has_its_label_and_scale():
    assert set(CHANNEL_LABELS) == set(CHANNELS)
    assert set(METRIC_LABELS) == set(METRIC_SHORT) == set(STEP_METRICS)
    assert set(METRIC_SCALE) >= set(PANEL_METRICS) >= set(STEP_METRICS)
    assert all(scale == METRIC_SCALE[key] for key, (_, scale) in PANEL_METRICS.items())


def test_the_simulator_and_reproduce_use_the_same_labels():
    from uavirl_edu.reproduce import CHANNEL_LABELS as reproduce_channels
    from uavirl_edu.reproduce import METRIC_LABELS as reproduce_metrics
    from uavirl_edu.widgets.simulator import METRICS

    assert METRICS is PANEL_METRICS
    assert reproduce_metrics is METRIC_LABELS and reproduce_channels is CHANNEL_LABELS


OLD_PATHS = {
    "uavirl_edu.reproduce": {
        "plot_step_metric": "plot_step_metric", "plot_regret": "plot_regret",
        "plot_hyper_distance": "plot_hyper_distance_runs",
        "plot_reward_convergence": "plot_reward_convergence",
        "plot_training_metric": "plot_training_metric", "plot_paths": "plot_paths",
        "plot_optimality_gaps": "plot_optimality_gaps"},
    "uavirl_edu.reproduce.figures": {"plot_hyper_distance": "plot_hyper_distance_runs",
                                     "plot_step_metric": "plot_step_metric"},
    "uavirl_edu.widgets.irl_controls": {"plot_hyper_distance": "plot_hyper_distance",
                                        "plot_episode_returns": "plot_episode_returns"},
    "uavirl_edu.widgets.app": {"draw_training_curve": "draw_training_curve"},
    "uavirl_edu.widgets.bc_controls": {"plot_accuracy_by_depth": "plot_accuracy_by_depth",
                                       "draw_tree": "draw_tree", "action_label": "action_label"},
    "uavirl_edu.widgets.expert_explorer": {"draw_plan": "draw_plan"},
    "uavirl_edu.widgets.playback": {"draw_trajectory_frame": "draw_trajectory_frame"},
    "uavirl_edu.widgets": {"draw_trajectory_frame": "draw_trajectory_frame"},
    "uavirl_edu.widgets.wind_controls": {"plot_gust_paths": "plot_gust_paths"},
}


@pytest.mark.parametrize("module, old, new", [(m, old, new) for m, names in OLD_PATHS.items()
                                              for old, new in names.items()])
def test_an_old_import_path_gives_the_plots_function(module, old, new):
    assert getattr(importlib.import_module(module), old) is getattr(plots, new)


def test_the_two_hyper_distances_are_different_functions():
    assert plots.plot_hyper_distance is not plots.plot_hyper_distance_runs


def test_every_public_name_of_plots_is_exported_from_its_module():
    for name in plots.__all__:
        module = importlib.import_module(f"uavirl_edu.plots.{plots._EXPORTS[name]}")
        assert name in module.__all__ and getattr(plots, name) is getattr(module, name)
    modules = {"world", "flight", "channel", "features", "training", "section4", "trees",
               "labels"}
    for module in modules:
        names = importlib.import_module(f"uavirl_edu.plots.{module}").__all__
        assert set(names) <= set(plots.__all__)
