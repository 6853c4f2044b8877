"""widgets.evaluation_controls: the scenario/channel/method pickers of notebook 08."""

import pytest
from matplotlib.figure import Figure

from uavirl_edu.evaluation.budgets import Budget
from uavirl_edu.evaluation import METHODS, ExperimentConfig, run_experiment
from uavirl_edu.widgets.evaluation_controls import EvaluationControls, EvaluationControlsApp


@pytest.fixture(scope="module")
def result():
    config = ExperimentConfig(n_runs=1, paper_methods=("irl_qlearning_paper",),
                              budget=Budget(qlearning_episodes=50, dqn_episodes=20, irl_max_iter=1,
                                            bc_demonstrations=10))
    return run_experiment(config, progress=False)


def test_controller_defaults_and_setters(result):
    controls = EvaluationControls(result)
    assert (controls.scenario, controls.channel, controls.methods) == (
        "nominal", "probabilistic", METHODS)
    controls.set_scenario("wind")
    controls.set_channel("los")
    controls.set_methods(["random", "expert"])
    assert (controls.scenario, controls.channel) == ("wind", "los")
    assert controls.methods == ("expert", "random")  # kept in METHODS order


def test_controller_rejects_bad_selections(result):
    controls = EvaluationControls(result)
    with pytest.raises(ValueError, match=r"scenario = 'storm'.*\['nominal', 'wind'\]"):
        controls.set_scenario("storm")
    with pytest.raises(ValueError, match="channel = 'fog' is invalid"):
        controls.set_channel("fog")
    with pytest.raises(ValueError, match=r"methods = \[\].*non-empty"):
        controls.set_methods([])
    with pytest.raises(ValueError, match=r"methods = \['ppo'\] is invalid"):
        controls.set_methods(["ppo"])
    with pytest.raises(ValueError, match=r"methods = \['irl_dqn_paper'\] is invalid"):
        controls.set_methods(["irl_dqn_paper"])  # a paper setting this experiment did not run


def test_the_paper_settings_that_ran_can_be_picked(result):
    controls = EvaluationControls(result)
    controls.set_methods(["irl_qlearning_paper", "expert"])
    assert controls.methods == ("expert", "irl_qlearning_paper")
    assert [row[0] for row in controls.rows()] == ["expert (exact optimum)",
                                                   "IRL + Q-learning (paper's Algorithm 2)"]


def test_controller_draws_one_line_per_method_and_summarises(result):
    controls = EvaluationControls(result, methods=("expert", "bc", "shortest_path"))
    axes = controls.draw(Figure())
    assert len(axes) == 3 and all(len(ax.containers) == 3 for ax in axes)
    rows = controls.rows()
    assert [r[0] for r in rows] == ["expert (exact optimum)", "behavioural cloning",
                                    "shortest path"]
    assert rows[0][2] == 0.0 and rows[2][1] == "step 6 in 1/1 runs"
    assert "<table>" in controls.table_html()


def test_app_widgets_drive_the_controller(result):
    app = EvaluationControlsApp(EvaluationControls(result))
    first = app.image.value
    app.scenario.value = "wind"
    app.channel.value = "los"
    app.methods.value = ("irl_dqn", "bc")
    controls = app.controls
    assert (controls.scenario, controls.channel, controls.methods) == ("wind", "los",
                                                                      ("irl_dqn", "bc"))
    assert app.image.value != first and "IRL + DQN" in app.table.value
    app.methods.value = ()  # deselecting everything keeps the last selection and says why
    assert controls.methods == ("irl_dqn", "bc") and "is invalid" in app.message.value
