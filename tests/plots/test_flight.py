"""plots.flight: an exact plan, one step of a trajectory, several flights and the simulator's
picture, each over the hex map."""

import numpy as np
import pytest
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch

from uavirl_edu import rollout
from uavirl_edu.plots import (PANEL_METRICS, check_frame, draw_flight_figure, draw_plan,
                              draw_trajectories, draw_trajectory_frame)


@pytest.fixture
def ax():
    return Figure().add_subplot()


@pytest.fixture(scope="module")
def flight(env, expert):
    return rollout(env, expert)


def _arrows(artists):
    return [a for a in artists if isinstance(a, FancyArrowPatch)]


def test_draw_plan_draws_each_move_and_names_the_cells(ax, env, expert):
    plan = expert.plan()
    artists = draw_plan(ax, env.world, plan)
    assert len(_arrows(artists)) == len(plan)
    assert "-".join(map(str, plan.cells)) in ax.get_title()


def test_a_frame_draws_the_path_so_far_and_the_current_power(ax, env, flight):
    artists = draw_trajectory_frame(ax, env.world, flight, 2)
    assert len(_arrows(artists)) == 2
    current = [a for a in artists if isinstance(a, Circle) and a.get_alpha() == 0.25]
    assert len(current) == 1
    assert ax.get_title().startswith(f"step 2/{len(flight)}: cell {flight.cells[2]}")


def test_a_gust_in_a_frame_is_a_dashed_cyan_arrow(ax, env, flight):
    artists = draw_trajectory_frame(ax, env.world, flight, 2, gusts=[(1, 6, 7)])
    dashed = [a for a in _arrows(artists) if a.get_linestyle() == "--"]
    assert len(dashed) == 1 and dashed[0].get_linewidth() == 2.2


def test_check_frame_names_the_problem(flight):
    with pytest.raises(ValueError, match=r"t = 99 is invalid"):
        check_frame(flight, 99)


def test_draw_trajectories_draws_every_flight(ax, env, flight):
    artists = draw_trajectories(ax, env.world, [flight, flight])
    assert len(_arrows(artists)) == 2 * len(flight)


def test_the_flight_figure_has_the_map_and_one_plot_per_metric(env, flight):
    fig = Figure()
    history = {key: np.array([info[key] for info in flight.infos], dtype=float)
               for key in PANEL_METRICS}
    axes = draw_flight_figure(fig, env.world, flight, history, hop_limit=8, title="t")
    assert len(axes) == 1 + len(PANEL_METRICS) and all(isinstance(a, Axes) for a in axes)
    assert axes[0].get_title() == "t"
    for ax, (key, (label, scale)) in zip(axes[1:], PANEL_METRICS.items()):
        assert ax.get_ylabel() == label
        np.testing.assert_allclose(ax.get_lines()[0].get_ydata(), history[key] * scale)
    assert axes[-1].get_xlabel() == "step" and axes[1].get_xlim() == (-0.3, 8.3)
