"""The registry of methods: its entries, its filters and errors, and a toy learner registered
once that then appears in the experiment, the report's tables, the figures, the app's policy
menu and the IRL controls without any other edit."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from sklearn.base import BaseEstimator

from uavirl_edu.evaluation import methods as registry
from uavirl_edu.baselines import ShortestPathPolicy
from uavirl_edu.evaluation.budgets import Budget
from uavirl_edu.evaluation import (IRL_LEARNERS, METHOD_LABELS, METHODS, ExperimentConfig,
                                   run_experiment)
from uavirl_edu.evaluation.methods import APPRENTICESHIP, Method


# -- the package's entries ----------------------------------------------------------------------
def test_the_experiment_flies_the_registered_methods_in_registry_order():
    assert METHODS == ("expert", "irl_qlearning", "irl_dqn", "irl_qlearning_markov",
                       "irl_dqn_markov", "irl_planner", "maxent_dqn", "maxent_planner", "bc",
                       "shortest_path", "random")
    assert registry.names(optional=True) == ("irl_qlearning_paper", "irl_dqn_paper")
    assert IRL_LEARNERS == ("irl_qlearning", "irl_dqn", "irl_qlearning_markov", "irl_dqn_markov",
                            "irl_planner", "irl_qlearning_paper", "irl_dqn_paper")
    assert "human" in registry.names(app=True) and "human" not in METHODS
    assert "maxent_dqn" not in registry.names(app=True)


def test_every_method_has_a_label_and_a_distinct_colour():
    shown = registry.names(experiment=True) + registry.names(optional=True)
    assert all(METHOD_LABELS[name] for name in shown)
    assert len({registry.COLOURS[name] for name in shown}) == len(shown)
    assert dict(METHOD_LABELS)["bc"] == "behavioural cloning"


@pytest.mark.parametrize("name, key", [("irl_qlearning", "qlearning"), ("irl_dqn", "dqn"),
                                       ("irl_qlearning_paper", "qlearning"),
                                       ("irl_dqn_paper", "dqn"), ("maxent_dqn", "dqn"),
                                       ("irl_qlearning_markov", "qlearning"),
                                       ("irl_dqn_markov", "dqn"),
                                       ("irl_planner", None), ("maxent_planner", None)])
def test_each_learner_trains_with_the_budget_of_its_key(name, key):
    budget = Budget(qlearning_episodes=7, dqn_episodes=11)
    method = registry.get(name)
    assert method.budget == key
    expected = {None: 0, "qlearning": 7, "dqn": 11}[key]
    assert method.episodes(budget) == expected
    learner = method.make_learner(budget, gamma=0.9, random_state=3)
    if key is not None:
        assert learner.n_episodes == expected and learner.random_state == 3
    assert learner.gamma == 0.9


@pytest.mark.parametrize("name, reads", [("irl_qlearning", "features"), ("irl_dqn", "features"),
                                         ("irl_qlearning_markov", "markov"),
                                         ("irl_dqn_markov", "markov")])
def test_the_learners_that_read_the_cell_are_built_reading_the_markov_observation(name, reads):
    learner = registry.get(name).make_learner(Budget.app(), random_state=0)
    assert learner.observation == reads
    assert ("reads the cell" in registry.get(name).label) == (reads == "markov")


def test_the_paper_settings_build_the_paper_s_learners():
    from uavirl_edu.learners import ALGORITHM_2, DQN, PAPER_DQN

    budget = Budget(qlearning_episodes=5, dqn_episodes=5)
    qlfa = registry.get("irl_qlearning_paper").make_learner(budget)
    assert all(qlfa.get_params()[k] == v for k, v in ALGORITHM_2.items())
    dqn = registry.get("irl_dqn_paper").make_learner(budget)
    assert isinstance(dqn, DQN) and all(dqn.get_params()[k] == v for k, v in PAPER_DQN.items()
                                        if k in dqn.get_params())



def test_baselines_are_built_with_the_seed(env):
    policy = registry.get("shortest_path").build(env, 4)
    assert isinstance(policy, ShortestPathPolicy)


# -- errors ---------------------------------------------------------------------------------------
def test_unknown_names_and_families_are_refused():
    with pytest.raises(ValueError, match=r"method = 'nope'.*'expert'"):
        registry.get("nope")
    with pytest.raises(ValueError, match=r"family = 'other'.*'apprenticeship'"):
        registry.names("other")
    with pytest.raises(ValueError, match=r"method = 'expert'.*already registered"):
        registry.register(registry.get("expert"))
    with pytest.raises(ValueError, match=r"method = 'bc'.*learner"):
        registry.get("bc").make_learner(Budget.app())


@pytest.mark.parametrize("fields, pattern", [
    ({"name": "not a name"}, r"Method\.name = 'not a name'.*identifier"),
    ({"family": "other"}, r"Method\.family = 'other'.*'apprenticeship'"),
    ({"budget": "ppo"}, r"Method\.budget = 'ppo'.*'qlearning', 'dqn'"),
    ({"build": None}, r"Method\.build = None.*callable"),
    ({"family": "baseline", "optional": True}, r"Method\.optional = True.*'baseline'"),
])
def test_bad_entries_are_refused(fields, pattern):
    entry = dict(name="irl_bad", label="bad", colour="k", family=APPRENTICESHIP,
                 build=lambda episodes, gamma, random_state: None)
    with pytest.raises(ValueError, match=pattern):
        Method(**{**entry, **fields})


def test_the_label_and_colour_views_follow_the_registry():
    entry = Method("shown_later", "shown later", "tab:olive", registry.BASELINE,
                   build=lambda env, random_state: ShortestPathPolicy(env))
    assert "shown_later" not in METHOD_LABELS
    registry.register(entry)
    try:
        assert METHOD_LABELS["shown_later"] == "shown later"
        assert registry.COLOURS["shown_later"] == "tab:olive"
        assert "shown_later" in registry.names(experiment=True)
    finally:
        registry.unregister("shown_later")
    assert "shown_later" not in METHOD_LABELS and "shown_later" not in registry.COLOURS
    with pytest.raises(KeyError):
        METHOD_LABELS["shown_later"]


# -- a toy learner, registered once ---------------------------------------------------------------
class FewestHopsLearner(BaseEstimator):
    """A toy policy learner: it ignores the reward and flies the fewest-turn shortest path at
    a power drawn from its seed; it trains no episodes."""

    def __init__(self, n_episodes: int = 1, gamma: float = 0.99,
                 random_state: int | None = None) -> None:
        self.n_episodes = n_episodes
        self.gamma = gamma
        self.random_state = random_state

    def fit(self, env: Any, weights: Any = None, callback: Any = None,
            callback_every: int = 100) -> "FewestHopsLearner":
        self.weights_ = np.asarray(env.weights if weights is None else weights, dtype=float)
        self.path_ = ShortestPathPolicy(env, random_state=self.random_state)
        hops = env.config.hop_limit + 1
        self.episode_returns_ = np.zeros(0)
        self.episode_cells_ = np.zeros((0, hops), dtype=np.int64)
        self.episode_powers_ = np.zeros((0, hops), dtype=np.int64)
        return self

    def act(self, obs: Any, info: dict[str, Any]) -> int:
        return self.path_.act(obs, info)


TOY = Method("irl_toy", "IRL + toy learner", "tab:olive", APPRENTICESHIP,
             build=lambda episodes, gamma, random_state: FewestHopsLearner(
                 episodes, gamma, random_state), budget="qlearning",
             reward="Abbeel-Ng (max-margin)", executor="toy, reads the state")


TOY_MAXENT = Method("maxent_toy", "MaxEnt IRL + toy learner", "tab:pink", registry.MAXENT,
                    build=TOY.build, in_app=False)


@pytest.fixture
def toy():
    registry.register(TOY)
    registry.register(TOY_MAXENT)
    yield TOY
    registry.unregister(TOY_MAXENT.name)
    registry.unregister(TOY.name)


def test_a_registered_learner_runs_in_the_experiment_and_its_report(toy):
    from matplotlib.figure import Figure

    from uavirl_edu.plots import plot_step_metric
    from uavirl_edu.reproduce import results_dict, results_markdown

    # two processes: the workers' registry holds only the package's methods, so the toy
    # reaches them as an object
    config = ExperimentConfig(n_runs=2, channels=("probabilistic",), n_jobs=2,
                              budget=Budget(qlearning_episodes=20, dqn_episodes=10, irl_max_iter=2,
                                            maxent_iterations=5, bc_demonstrations=5))
    assert "irl_toy" in config.learners and "irl_toy" in config.methods
    result = run_experiment(config, progress=False)
    episodes = result.episodes("probabilistic", "nominal", "irl_toy")
    assert [e.arrival_step for e in episodes] == [6, 6]  # the fewest-turn shortest path
    maxent = result.episodes("probabilistic", "nominal", "maxent_toy")
    assert [e.arrival_step for e in maxent] == [6, 6]
    assert all(r.n_iterations >= 1 for r in result.irl_records("probabilistic", "irl_toy"))
    data = results_dict(result)["channels"]["probabilistic"]
    assert data["irl"]["irl_toy"]["episodes_per_iteration"] == 20  # its budget key's
    assert data["irl"]["irl_toy"]["label"] == "IRL + toy learner"
    assert "irl_toy" in data["scenarios"]["nominal"]
    assert "irl_toy" in [row["method"] for row in data["beyond_the_paper"]["pairings"]]
    markdown = results_markdown(result)
    assert markdown.count("IRL + toy learner") >= 3  # the learners', methods' and pairings'
    ax = Figure().add_subplot()
    plot_step_metric(ax, result, "probabilistic", "nominal", "throughput_bps")
    assert "IRL + toy learner" in [t.get_text() for t in ax.legend().get_texts()]


def test_a_registered_learner_is_in_the_app_menu_and_the_irl_controls(toy):
    from uavirl_edu.irl.apprenticeship import ApprenticeshipLearning
    from uavirl_edu.widgets.app import SimulatorApp
    from uavirl_edu.widgets.simulator import policy_names
    from uavirl_edu.widgets.irl_controls import IRLRunner, IRLRunnerView, irl_learners

    assert "irl_toy" in policy_names() and "irl_toy" in irl_learners()
    app = SimulatorApp(budget=Budget(bc_demonstrations=2, qlearning_episodes=3,
                                             dqn_episodes=3, irl_max_iter=1),
                       progress=False)
    assert ("IRL + toy learner", "irl_toy") in app.policy.options
    app.policy.value = "irl_toy"
    controller = app.controller
    assert isinstance(controller.policy, ApprenticeshipLearning)
    assert isinstance(controller.policy.policy_, FewestHopsLearner)
    assert controller.training_status.startswith("IRL + toy learner: trained in")
    assert controller.play() == 6 and controller.terminated
    view = IRLRunnerView(IRLRunner(budget=Budget(qlearning_episodes=4, irl_max_iter=1)))
    view.learner.value = "irl_toy"
    view.run_button.click()
    assert view.controller.result.policy_.n_episodes == 4
    assert view.status.value.startswith("IRL + toy learner, max-margin")


def test_the_command_line_lists_the_registry(toy, capsys):
    from uavirl_edu.cli.main import main

    assert main(["methods"]) == 0
    rows = capsys.readouterr().out.splitlines()[1:]
    assert [row.split()[0] for row in rows] == list(registry.names())
    toy_row = rows[registry.names().index("irl_toy")]
    assert toy_row.split()[1:3] == ["apprenticeship", "qlearning"]
    assert toy_row.endswith("IRL + toy learner")
