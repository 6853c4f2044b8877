"""plots.labels holds the metrics' and channels' labels once; every drawing has one home."""

import importlib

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
