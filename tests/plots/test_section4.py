"""plots.section4: the results of section 4 drawn from an experiment, one method a line (or a
panel) in the registry's labels and colours."""

import numpy as np
import pytest
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.patches import FancyArrowPatch

from uavirl_edu.evaluation import methods as registry
from uavirl_edu.plots import (CHANNEL_LABELS, METRIC_LABELS, plot_gust_paths,
                              plot_hyper_distance_runs, plot_optimality_gaps, plot_paths,
                              plot_regret, plot_step_metric)

CHANNEL = "probabilistic"


@pytest.fixture
def ax():
    return Figure().add_subplot()


def test_plot_step_metric_one_errorbar_per_method(ax, result):
    methods = ("expert", "bc")
    artists = plot_step_metric(ax, result, CHANNEL, "nominal", "interference_mw", methods)
    assert [a.get_label() for a in artists] == [registry.LABELS[m] for m in methods]
    stats = result.step_stats(CHANNEL, "nominal", "bc", "interference_mw")
    np.testing.assert_allclose(artists[1].lines[0].get_ydata(), stats.mean * 1e3)
    assert ax.get_ylabel() == METRIC_LABELS["interference_mw"]
    assert ax.get_title() == f"interference, nominal, {CHANNEL_LABELS[CHANNEL]}"
    default = plot_step_metric(Figure().add_subplot(), result, CHANNEL, "nominal",
                               "throughput_bps")
    assert len(default) == sum(not registry.get(m).optional for m in result.config.methods)


def test_plot_regret_draws_every_learner(ax, result):
    plot_regret(ax, result, CHANNEL)
    labels = [line.get_label() for line in ax.get_lines()]
    for learner in result.config.learners:
        assert f"{registry.LABELS[learner]}, from the source" in labels


def test_plot_hyper_distance_runs_thin_runs_and_a_bold_mean(ax, result):
    artists = plot_hyper_distance_runs(ax, result, CHANNEL)
    learners = result.config.learners
    thin = [a for a in artists if getattr(a, "get_alpha", lambda: None)() == 0.2]
    assert len(thin) == result.config.n_runs * len(learners)
    means = [a.get_label() for a in artists if a.get_label().endswith("(mean of runs)")]
    assert means == [f"{registry.LABELS[m]} (mean of runs)" for m in learners]
    assert artists[-1].get_label() == f"epsilon_IRL = {result.config.irl_epsilon:g}"


def test_plot_paths_bold_path_and_the_gust(ax, result):
    artists = plot_paths(ax, result, CHANNEL, "wind", "expert")
    gusts = [a for a in artists if isinstance(a, FancyArrowPatch) and a.get_linestyle() == "--"]
    assert len(gusts) == 1 and gusts[0].get_edgecolor() == to_rgba("tab:purple")
    n = len(result.episodes(CHANNEL, "wind", "expert"))
    assert f"reached {n}/{n} runs" in ax.get_title()


def test_plot_optimality_gaps_two_scenarios_of_bars(ax, result):
    nominal, wind = plot_optimality_gaps(ax, result, CHANNEL)
    assert len(nominal) == len(wind) == len(result.config.methods)
    gaps = result.optimality_gaps(CHANNEL, "nominal", "bc")
    index = list(result.config.methods).index("bc")
    assert nominal[index].get_height() == pytest.approx(gaps.mean())
    assert [t.get_text() for t in ax.get_xticklabels()] == [
        registry.LABELS[m] for m in result.config.methods]


def test_plot_gust_paths_draws_each_gust(ax, result):
    from uavirl_edu.widgets.wind_controls import WindGust

    gust = WindGust(result, method="expert")
    flights = gust.flights()
    artists = plot_gust_paths(ax, gust.env.world, flights, "expert")
    dashed = [a for a in artists if isinstance(a, FancyArrowPatch) and a.get_linestyle() == "--"]
    assert len(dashed) == len({(f.episode.cells, f.hit) for f in flights})
    assert dashed[-1].get_zorder() == 5 and dashed[-1].get_alpha() is None  # the bold one
    assert ax.get_title().startswith(registry.LABELS["expert"])
