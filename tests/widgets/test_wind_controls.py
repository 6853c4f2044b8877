"""widgets.wind_controls: the gust of chapter 09 (section 4.6, Figs. 12-13)."""

import pytest
from matplotlib.figure import Figure

from uavirl_edu.evaluation.budgets import Budget
from uavirl_edu.evaluation import ExperimentConfig, run_experiment
from uavirl_edu.lab.experiment_file import experiment_from_results, load_results
from uavirl_edu.widgets.wind_controls import WindGust, WindGustView, gust_rollout


@pytest.fixture(scope="module")
def result():
    config = ExperimentConfig(n_runs=2, train_per_channel=False,
                              budget=Budget(qlearning_episodes=50, dqn_episodes=20, irl_max_iter=1,
                                            maxent_iterations=10, bc_demonstrations=10))
    return run_experiment(config, progress=False)


def test_the_paper_gust_is_the_wind_scenario(result):
    gust = WindGust(result)
    assert (gust.start_cell, gust.gust_step, gust.direction) == (0, 0, "SE")
    for channel in result.runs:
        gust.set_channel(channel)
        for method in gust.methods:
            if method in ("random", "shortest_path"):
                continue  # their powers come from a generator already drawn from
            flights = gust.flights(method)
            assert [f.episode.cells for f in flights] == [
                e.cells for e in result.episodes(channel, "wind", method)]
            assert [f.episode.arrival_step for f in flights] == result.arrival_steps(
                channel, "wind", method)
            assert all((f.hit, f.landed) == (0, 5) for f in flights)


def test_a_gust_after_some_steps_pushes_the_uav_from_where_it_is(result):
    gust = WindGust(result, method="expert")
    gust.set_gust_step(2)
    gust.set_direction("N")
    setup = result.setups[gust.channel]
    plan = setup.expert.plan(0)
    for flight in gust.flights():
        assert flight.hit == plan.cells[2]
        assert flight.landed == setup.env.world.grid.move(plan.cells[2], 0)
        assert flight.episode.cells[:2] == plan.cells[:2]
        assert flight.episode.cells[2] == flight.landed
        assert flight.episode.reached  # the exact expert re-plans from wherever it lands
    # a push off the map leaves the UAV where it is: from cell 0 towards S
    trajectory, hit, landed = gust_rollout(setup.env, setup.expert, start_cell=0, gust_step=0,
                                           direction="S")
    assert hit == landed == 0 and trajectory.cells == list(plan.cells)


def test_bad_settings_name_the_parameter_and_what_is_allowed(result):
    gust = WindGust(result)
    with pytest.raises(ValueError, match=r"method = 'ppo'.*\['expert', "):
        gust.set_method("ppo")
    with pytest.raises(ValueError, match=r"channel = 'fog'.*\['probabilistic', 'los'\]"):
        gust.set_channel("fog")
    with pytest.raises(ValueError, match=r"start_cell = 24.*0\.\.24.*destination 24"):
        gust.set_start_cell(24)
    with pytest.raises(ValueError, match=r"gust_step = 8.*0\.\.7"):
        gust.set_gust_step(8)
    with pytest.raises(ValueError, match=r"direction = 'W'.*"
                                         r"\['N', 'NE', 'SE', 'S', 'SW', 'NW'\]"):
        gust.set_direction("W")
    assert (gust.method, gust.start_cell, gust.gust_step, gust.direction) == (
        "irl_dqn", 0, 0, "SE")  # unchanged


def test_a_result_without_policies_is_refused():
    stored = experiment_from_results(load_results())
    with pytest.raises(ValueError, match="result.*no trained policies"):
        WindGust(stored)


def test_draw_shows_the_method_and_the_expert(result):
    gust = WindGust(result, method="bc")
    axes = gust.draw(Figure())
    assert len(axes) == 3
    reached = sum(f.episode.reached for f in gust.flights())
    assert axes[0].get_title().startswith(f"behavioural cloning: reached {reached}/2 runs")
    assert axes[1].get_title().startswith("expert (exact optimum): reached 2/2 runs")
    assert "cell 0 into cell 5" in axes[0].figure._suptitle.get_text()


def test_view_drives_the_controller_and_redraws(result):
    view = WindGustView(WindGust(result))
    c = view.controls
    first = bytes(view.image.value)
    assert "IRL + DQN reaches the destination in" in view.table.value
    view.method.value = "expert"
    assert c.method == "expert" and "expert (exact optimum) reaches the destination in 2/2" \
        in view.table.value
    view.start_cell.value = 12
    view.gust_step.value = 3
    view.direction.value = "NW"
    assert (c.start_cell, c.gust_step, c.direction) == (12, 3, "NW")
    assert bytes(view.image.value) != first
    assert "after step 3" in c.describe()
    view.channel.value = "los"
    assert c.channel == "los"
    view.paper.click()
    assert (c.start_cell, c.gust_step, c.direction) == (0, 0, "SE")
    assert (view.start_cell.value, view.gust_step.value, view.direction.value) == (0, 0, "SE")
    assert "cell 0 -> cell 5" in view.table.value
    bundle = view._repr_mimebundle_()
    assert "image/png" in bundle  # a static picture for viewers without a kernel
