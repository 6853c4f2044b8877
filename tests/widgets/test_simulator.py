"""widgets.simulator: the app's controller, driven directly (no widgets)."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from uavirl_edu import SimConfig, UAVEnv, rollout
from uavirl_edu.bc import BehavioralCloning
from uavirl_edu.expert import OptimalExpert
from uavirl_edu.irl.apprenticeship import ApprenticeshipLearning
from uavirl_edu.learners import DQN, QLearningLFA
from uavirl_edu.evaluation.budgets import Budget
from uavirl_edu.sim.policies import HumanPolicy
from uavirl_edu.plots.labels import PANEL_METRICS
from uavirl_edu.widgets.simulator import (MAX_TRAINING_UPDATES, SimulatorController,
                                          policy_names)

from .support import TINY_BUDGET

TINY = Budget(**TINY_BUDGET)


# -- controller -----------------------------------------------------------------------------
def test_reset_starts_at_the_source_with_an_empty_history(controller):
    assert controller.policy_name == "shortest_path"
    assert controller.info["cell"] == controller.config.source_cell == 0
    assert not controller.done and len(controller.trajectory) == 0
    assert controller.metrics()["hops"].tolist() == [0.0]


def test_play_flies_the_shortest_path_to_the_destination(controller):
    assert controller.play() == 6  # the fewest-turn shortest path of the default grid
    assert controller.done and controller.terminated
    assert controller.trajectory.cells[-1] == 24
    assert controller.step() is False and len(controller.trajectory) == 6


def test_play_n_steps_then_reset_to_another_start_cell(controller):
    assert controller.play(2) == 2 and len(controller.trajectory) == 2
    controller.reset(start_cell=5)
    assert controller.start_cell == 5 and controller.env.state == (5, 0, 0)
    assert controller.trajectory.cells == [5]
    controller.reset()  # keeps the start cell
    assert controller.info["cell"] == 5


def test_metrics_are_the_per_step_infos(controller):
    controller.play()
    history = controller.metrics()
    assert set(history) == set(PANEL_METRICS)
    infos = controller.trajectory.infos
    tables = controller.world.tables
    for t, info in enumerate(infos):
        assert history["throughput_bps"][t] == tables.throughput_bps[info["cell"],
                                                                     info["power_index"]]
        assert history["hops"][t] == t
    assert history["distance_to_destination"][-1] == 0


def test_human_flies_the_chosen_move_and_power(controller):
    controller.set_policy("human")
    controller.set_human("NE", 3)
    controller.step()
    controller.set_human(0, 5)  # N by index
    controller.step()
    assert controller.trajectory.cells == [0, 6, 7]
    assert controller.trajectory.power_indices == [0, 3, 5]
    assert isinstance(controller.policy, HumanPolicy)


@pytest.mark.parametrize("name", policy_names())
def test_every_policy_flies_a_valid_episode(controller, name):
    controller.set_policy(name)
    assert controller.policy_name == name
    controller.play()
    traj = controller.trajectory
    assert controller.done and 1 <= len(traj) <= controller.config.hop_limit
    grid = controller.world.grid
    for a, b in zip(traj.cells[:-1], traj.cells[1:]):
        assert a == b or grid.adjacency()[a, b]


def test_the_expert_flies_its_optimal_plan(controller, expert):
    controller.set_policy("expert")
    controller.play()
    plan = expert.plan(0)
    assert tuple(controller.trajectory.cells) == plan.cells
    assert tuple(controller.trajectory.acts) == plan.actions


def test_irl_with_the_exact_planner_flies_the_recovered_reward_over_the_true_state():
    c = SimulatorController(budget=TINY, random_state=0, wind=1.0)  # the gust, every time
    c.set_policy("irl_planner")
    irl = c.policy
    assert isinstance(irl, ApprenticeshipLearning) and isinstance(irl.learner, OptimalExpert)
    assert all(len(record.episode_returns) == 0 for record in irl.history_)  # no training
    assert c.training_returns.size == 0
    c.play()
    assert c.trajectory.terminal  # it plans from wherever the gust put it


def test_maxent_with_the_exact_planner_flies_the_expert_s_path(controller, expert):
    controller.set_policy("maxent_planner")
    assert isinstance(controller.policy, OptimalExpert)
    controller.play()
    assert controller.trajectory.cells == rollout(UAVEnv(), expert).cells


def test_learned_policies_come_from_the_paper_s_methods_with_the_budget(controller):
    controller.set_policy("bc")
    assert isinstance(controller.policy, BehavioralCloning) and 0 < controller.policy.accuracy_
    for name, learner, episodes in (("irl_qlearning", QLearningLFA, TINY.qlearning_episodes),
                                    ("irl_dqn", DQN, TINY.dqn_episodes)):
        controller.set_policy(name)
        irl = controller.policy
        assert isinstance(irl, ApprenticeshipLearning) and isinstance(irl.policy_, learner)
        assert irl.n_iter_ <= TINY.irl_max_iter
        assert irl.policy_.episode_returns_.size == episodes


def test_learned_policies_are_cached_per_channel_and_preset(controller):
    controller.set_policy("expert")
    first = controller.policy
    assert controller.is_cached("expert")
    controller.set_policy("random")
    controller.set_policy("expert")
    assert controller.policy is first  # not trained again
    controller.set_channel("los")
    assert controller.policy is not first and controller.is_cached("expert")
    controller.set_channel("probabilistic")
    assert controller.policy is first


def test_channel_preset_and_mobility_rebuild_the_world(controller):
    controller.play(3)
    controller.set_channel("los")
    assert controller.config.channel == "los" == controller.env.config.channel
    assert len(controller.trajectory) == 0  # a fresh episode
    controller.set_preset("suburban")
    assert controller.env.config.preset == "suburban"
    assert controller.env.config.channel == "los"
    controller.set_mobility(True)
    controller.play()
    positions, counts = controller.ue_history()
    assert positions.shape == (len(controller.trajectory) + 1, 75, 2)
    assert counts.shape == (len(controller.trajectory) + 1, 25)
    assert not np.array_equal(positions[0], positions[-1])  # the UEs moved


def test_wind_pushes_the_uav_into_neighbouring_cells_reproducibly():
    runs = []
    for _ in range(2):
        c = SimulatorController(wind=1.0, random_state=3)
        c.set_policy("expert")
        c.play()
        runs.append((c.trajectory.cells, c.gusts))
        adjacency = c.world.grid.adjacency()
        for step, blown_from, blown_into in c.gusts:
            assert adjacency[blown_from, blown_into]
            assert c.trajectory.cells[step] == blown_into
        assert len(c.gusts) == len(c.trajectory) - (1 if c.terminated else 0)
    assert runs[0] == runs[1]
    calm = SimulatorController(random_state=3)
    calm.reset(wind=0.0)
    calm.play()
    assert calm.gusts == []


def test_speed_and_paced_play(controller):
    controller.set_speed(50)
    assert controller.speed == 50.0
    assert controller.play(paced=True) == 6


def test_live_training_view_updates_every_n_episodes_and_can_be_switched_off(controller):
    calls = []
    controller.on_training.append(lambda c: calls.append(c.training_returns.size))
    controller.set_live_training(True, every=20)
    controller.set_policy("irl_qlearning")  # 60 episodes, one IRL iteration
    assert calls == [0, 20, 40, 60, 60]  # started, the learner's 3 reports, trained
    assert controller.training_policy == "irl_qlearning"
    assert controller.training_status.startswith("IRL + Q-learning: trained in")
    assert controller.training_segments == [0]
    assert np.array_equal(controller.training_returns,
                          controller.policy.history_[0].episode_returns)
    calls.clear()
    controller.set_live_training(False)
    controller.set_channel("los")  # trains Q-learning again, for the LoS channel, unwatched
    assert calls == [0, 60]  # started, trained (the learner got no callback)
    assert np.array_equal(controller.training_returns,
                          controller.policy.history_[0].episode_returns)
    calls.clear()
    controller.set_live_training(True, every=1)
    controller.set_preset("urban")
    every = -(-60 // MAX_TRAINING_UPDATES)  # the reports are capped: every 3 episodes
    assert calls == [0, *range(every, 61, every), 60]


def test_the_learner_reports_while_it_trains(controller, monkeypatch):
    fitting = []  # non-empty while QLearningLFA trains (fit_runs, inside the IRL loop)
    fit_runs = QLearningLFA.fit_runs

    @functools.wraps(fit_runs)  # keeps the signature, so it still gets the callback
    def watched_fit_runs(self, *args, **kwargs):
        fitting.append(True)
        try:
            return fit_runs(self, *args, **kwargs)
        finally:
            fitting.clear()

    monkeypatch.setattr(QLearningLFA, "fit_runs", watched_fit_runs)
    seen = []
    controller.on_training.append(lambda c: seen.append((bool(fitting),
                                                         c.training_returns.copy())))
    controller.set_live_training(True, every=25)
    controller.set_policy("irl_qlearning")
    assert [(live, r.size) for live, r in seen] == [(False, 0), (True, 25), (True, 50),
                                                    (True, 60), (False, 60)]
    final = controller.policy.history_[0].episode_returns
    for _, returns in seen[1:]:
        np.testing.assert_array_equal(returns, final[:returns.size])


def test_apprenticeship_iterations_are_separate_segments():
    budget = Budget(qlearning_episodes=30, irl_max_iter=3)
    c = SimulatorController(budget=budget, train_every=20)
    updates = []
    c.on_training.append(lambda c: updates.append((list(c.training_segments),
                                                   c.training_returns.size)))
    c.set_policy("irl_qlearning")
    n_iter = c.policy.n_iter_
    assert c.training_segments == [30 * i for i in range(n_iter)]
    assert c.training_returns.size == 30 * n_iter
    # ceil(30 / 20) = 2 reports per iteration, each iteration a new segment
    reports = [([30 * j for j in range(i + 1)], 30 * i + n)
               for i in range(n_iter) for n in (20, 30)]
    assert updates[1:-1] == reports


def test_model_preset_switches_between_the_paper_and_the_reference_code(controller):
    assert controller.model == "paper"
    controller.set_channel("los")
    controller.set_model("reference-code")
    assert controller.model == "reference-code" == controller.env.config.radio_model
    assert controller.config.channel == "los"
    controller.set_model("paper")
    assert controller.config == SimConfig(channel="los")


def test_each_model_s_expert_reaches_the_destination(controller):
    # each model's default expert weights belong to its own features
    controller.set_policy("expert")
    for model in ("reference-code", "paper"):
        controller.set_model(model)
        controller.play()
        assert controller.trajectory.terminal, model
        assert controller.trajectory.cells[-1] == controller.config.destination_cell


@pytest.mark.parametrize("method, value, match", [
    ("reset", 25, r"start_cell = 25.*0\.\.24"),
    ("set_channel", "rayleigh", r"channel = 'rayleigh' is invalid"),
    ("set_preset", "mars", r"preset = 'mars' is invalid"),
    ("set_model", "matlab", r"model = 'matlab'.*\['paper', 'reference-code'\]"),
    ("set_mobility", "yes", r"mobility = 'yes' is invalid"),
    ("set_policy", "oracle", r"policy = 'oracle'.*\['expert', .*'irl_dqn'"),
    ("set_wind", 1.5, r"wind = 1\.5.*probability"),
    ("set_speed", 0, r"speed = 0 is invalid"),
    ("set_live_training", 1, r"live_training = 1 is invalid"),
    ("play", -1, r"n = -1 is invalid"),
])
def test_bad_settings_raise_value_errors(controller, method, value, match):
    with pytest.raises(ValueError, match=match):
        getattr(controller, method)(value)


def test_bad_human_action_raises():
    c = SimulatorController()
    with pytest.raises(ValueError, match=r"move = 'E' is invalid"):
        c.set_human("E", 0)
    with pytest.raises(ValueError, match=r"power_index = 6 is invalid"):
        c.set_human("N", 6)
    with pytest.raises(ValueError, match=r"train_every = 0 is invalid"):
        c.set_live_training(True, every=0)


