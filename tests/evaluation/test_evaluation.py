"""evaluation: scenarios, per-step metrics, statistics over runs, optimality gaps, runs."""

import math
import re

import numpy as np
import pytest

from uavirl_edu import SimConfig, UAVEnv, rollout
from uavirl_edu.sim.policies import RandomPolicy
from uavirl_edu.baselines import ShortestPathPolicy
from uavirl_edu.evaluation.budgets import Budget
from uavirl_edu.evaluation import (METHODS, SCENARIOS, STEP_METRICS, ExperimentConfig, Scoring,
                                   discounted_return, episode_from_trajectory, evaluate_policy,
                                   make_scenarios, paper_cost_or_none, run_experiment,
                                   step_statistics, training_metrics)
from uavirl_edu.expert import OptimalExpert
from uavirl_edu.learners import QLearningLFA


@pytest.fixture(scope="module")
def experts(env, expert):
    return expert, OptimalExpert(objective="paper").fit(env)


@pytest.fixture(scope="module")
def scoring(experts):
    return Scoring.of(*experts)


# -- statistics over runs ------------------------------------------------------------------------
def test_step_statistics_against_hand_computed_values():
    stats = step_statistics([[1.0, 2.0, np.nan], [3.0, np.nan, np.nan], [5.0, 6.0, np.nan]])
    np.testing.assert_allclose(stats.mean[:2], [3.0, 4.0])
    np.testing.assert_allclose(stats.std[:2], [math.sqrt(8 / 3), 2.0])  # ddof = 0
    np.testing.assert_array_equal(stats.count, [3, 2, 0])
    assert np.isnan(stats.mean[2]) and np.isnan(stats.std[2])
    one = step_statistics([2.0, 4.0])  # a 1-D array is one column
    assert one.mean.tolist() == [3.0] and one.std.tolist() == [1.0]


def test_step_statistics_matches_numpy_without_gaps():
    values = np.random.default_rng(0).normal(size=(25, 8))
    stats = step_statistics(values)
    np.testing.assert_allclose(stats.mean, values.mean(axis=0))
    np.testing.assert_allclose(stats.std, values.std(axis=0))


def test_step_statistics_rejects_empty_input():
    with pytest.raises(ValueError, match=r"values of shape \(0, 3\) are invalid"):
        step_statistics(np.zeros((0, 3)))


# -- scenarios -----------------------------------------------------------------------------------
def test_scenarios_start_in_the_source_and_in_the_wind_cell():
    scenarios = make_scenarios(SimConfig())
    assert tuple(scenarios) == SCENARIOS
    assert scenarios["nominal"].start_cell == 0 and scenarios["wind"].start_cell == 5
    assert make_scenarios(SimConfig(), wind_cell=1)["wind"].start_cell == 1


@pytest.mark.parametrize("cell", [7, 24, 0])
def test_wind_cell_must_neighbour_the_source(cell):
    with pytest.raises(ValueError, match=rf"wind_cell = {cell}.*\[1, 5, 6\]"):
        make_scenarios(SimConfig(), wind_cell=cell)


def test_the_expert_never_visits_the_wind_start_state(env, experts):
    plan = experts[0].plan()
    assert 5 not in plan.cells  # so the wind scenario starts where no demonstration went


# -- one episode ---------------------------------------------------------------------------------
def test_episode_metrics_of_the_shortest_path(env, scoring):
    traj = rollout(env, ShortestPathPolicy(env, random_state=0))
    episode = episode_from_trajectory(env, traj, scoring)
    assert episode.arrival_step == 6 and episode.reached
    assert episode.cells == tuple(traj.cells) and len(episode.cells) == 7
    distance = episode.steps["distance_to_destination"]
    np.testing.assert_array_equal(distance, [5, 4, 3, 2, 1, 0, 0, 0])  # held after arrival
    for metric in ("throughput_bps", "interference_mw"):
        np.testing.assert_array_equal(episode.steps[metric][:6], traj.metric(metric)[1:])
        assert np.isnan(episode.steps[metric][6:]).all()  # nothing transmitted after arrival
    rewards = [env.features.values[c, t, p] @ scoring.weights
               for t, (c, p) in enumerate(zip(traj.cells, traj.power_indices)) if t > 0]
    expected = sum(scoring.gamma ** t * r for t, r in enumerate(rewards))
    assert episode.expert_return == pytest.approx(expected, rel=1e-12)


def test_an_episode_that_never_arrives(env, scoring):
    traj = rollout(env, RandomPolicy(env, random_state=0), seed=0)
    assert not traj.terminal  # this seed's random walk runs out of hops
    episode = episode_from_trajectory(env, traj, scoring)
    assert episode.arrival_step is None and episode.paper_cost is None
    assert not np.isnan(episode.steps["throughput_bps"]).any()


def test_episode_rejects_a_trajectory_longer_than_the_hop_limit(scoring):
    short = UAVEnv(SimConfig(hop_limit=3))
    traj = rollout(UAVEnv(), RandomPolicy(UAVEnv(), random_state=0), seed=0)
    with pytest.raises(ValueError, match=r"at most hop_limit = 3 steps, got 8"):
        episode_from_trajectory(short, traj, scoring)


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_the_expert_has_zero_optimality_gap_and_beats_every_policy(env, experts, scoring,
                                                                   scenario):
    start = make_scenarios(env.config)[scenario]
    expert = evaluate_policy(env, experts[0], start, scoring)
    assert expert.expert_return == pytest.approx(experts[0].plan(start.start_cell).value,
                                                 abs=1e-12)
    others = [evaluate_policy(env, RandomPolicy(env, random_state=s), start, scoring, seed=s)
              for s in range(40)]
    others += [evaluate_policy(env, ShortestPathPolicy(env, random_state=s), start, scoring)
               for s in range(10)]
    assert all(o.expert_return <= expert.expert_return + 1e-12 for o in others)


def test_paper_cost_of_feasible_and_infeasible_paths(env, experts, scoring):
    plan = experts[1].plan()
    cells, powers = list(plan.cells), [0, *plan.power_indices]
    assert paper_cost_or_none(env, cells, powers, scoring) == pytest.approx(plan.value)
    assert paper_cost_or_none(env, cells[:-1], powers[:-1], scoring) is None  # no arrival
    loop = [0, 1, 0, 1, 2, 8, 13, 19, 24]
    assert paper_cost_or_none(env, loop, [0] * len(loop), scoring) is None  # revisits cell 0
    strict = UAVEnv(SimConfig(throughput_threshold_bps=12.5e6))  # only the top powers pass
    assert paper_cost_or_none(strict, cells, [0] * len(cells), scoring) is None


def test_discounted_return_needs_infos(env, scoring):
    from uavirl_edu import Trajectory

    bare = Trajectory(np.zeros((2, 5)), np.zeros(1, dtype=np.int64))
    with pytest.raises(ValueError, match="expected a trajectory with infos"):
        discounted_return(env, bare, scoring.weights, 0.99)


# -- training-phase metrics ----------------------------------------------------------------------
def test_training_metrics_from_the_learner_s_episodes(env, scoring):
    learner = QLearningLFA(n_episodes=200, random_state=0).fit(env, weights=scoring.weights)
    metrics = training_metrics(env, learner)
    tables = env.world.tables
    for e in (0, 57, 199):
        cells = learner.episode_cells_[e][learner.episode_cells_[e] >= 0]
        powers = learner.episode_powers_[e][:cells.size]
        assert metrics["throughput_bps"][e] == pytest.approx(
            tables.throughput_bps[cells[1:], powers[1:]].mean())
        assert metrics["interference_mw"][e] == pytest.approx(
            tables.interference_mw[cells[1:], powers[1:]].mean())
        assert metrics["distance_to_destination"][e] == \
            env.world.hop_distance_to_destination[cells[-1]]
    returns = [sum(env.features.values[c, t, p] @ scoring.weights
                   for t, (c, p) in enumerate(zip(cs, ps)) if 0 < t and c >= 0)
               for cs, ps in zip(learner.episode_cells_, learner.episode_powers_)]
    np.testing.assert_allclose(returns, learner.episode_returns_)  # the episodes it trained on


# -- the experiment ------------------------------------------------------------------------------
@pytest.mark.parametrize("field, value, allowed", [
    ("n_runs", 0, "positive integer"), ("budget", {"dqn_episodes": 2}, "a Budget"),
    ("first_seed", -1, "integer >= 0"), ("first_seed", True, "integer >= 0"),
    ("n_runs", True, "positive integer"), ("channels", ("fog",), "distinct names from"),
    ("gamma", 0.0, r"\(0, 1\]"), ("irl_epsilon", 0, "> 0"),
    ("train_per_channel", 1, "True or False"),
])
def test_experiment_config_rejects_bad_values(field, value, allowed):
    named = rf"ExperimentConfig\.{field} = {re.escape(repr(value))}"
    with pytest.raises(ValueError, match=rf"{named}.*{allowed}"):
        ExperimentConfig(**{field: value})


def test_experiment_config_rejects_a_bad_wind_cell():
    with pytest.raises(ValueError, match="wind_cell = 12 is invalid"):
        ExperimentConfig(wind_cell=12)


@pytest.fixture(scope="module")
def small_result():
    config = ExperimentConfig(n_runs=2, channels=("probabilistic",),
                              budget=Budget(qlearning_episodes=200, dqn_episodes=40,
                                            irl_max_iter=2, bc_demonstrations=20))
    return run_experiment(config, progress=False)


def test_a_small_experiment_measures_every_method_in_every_scenario(small_result):
    result = small_result
    assert [run.seed for run in result.runs["probabilistic"]] == [0, 1]
    for scenario in SCENARIOS:
        start = make_scenarios(result.config.base_config)[scenario].start_cell
        for method in METHODS:
            episodes = result.episodes("probabilistic", scenario, method)
            assert len(episodes) == 2 and all(e.cells[0] == start for e in episodes)
            gaps = result.optimality_gaps("probabilistic", scenario, method)
            assert (gaps >= -1e-12).all()
            for metric in STEP_METRICS:
                stats = result.step_stats("probabilistic", scenario, method, metric)
                manual = step_statistics([e.steps[metric] for e in episodes])
                np.testing.assert_array_equal(stats.mean, manual.mean)
        np.testing.assert_array_equal(result.optimality_gaps("probabilistic", scenario,
                                                             "expert"), [0.0, 0.0])
        assert all(g >= -1e-9 for g in result.paper_cost_gaps("probabilistic", scenario,
                                                               "expert"))
    for learner in ("irl_qlearning", "irl_dqn"):
        for record in result.irl_records("probabilistic", learner):
            assert 1 <= record.n_iterations <= 2
            assert record.training["throughput_bps"].size == (200 if learner == "irl_qlearning"
                                                              else 40)
    assert all(0.0 <= r.accuracy <= 1.0 and r.depth >= 1 for r in result.bc_records(
        "probabilistic"))


def test_runs_are_deterministic_per_seed(small_result):
    config = small_result.config.replace(n_runs=1, first_seed=1)
    again = run_experiment(config, progress=False).runs["probabilistic"][0]
    first = small_result.runs["probabilistic"][1]
    assert again.seed == first.seed == 1
    for scenario in SCENARIOS:
        for method in METHODS:
            a, b = again.episodes[scenario][method], first.episodes[scenario][method]
            assert (a.cells, a.powers, a.expert_return) == (b.cells, b.powers, b.expert_return)
    np.testing.assert_array_equal(again.irl["irl_dqn"].hyper_distances,
                                  first.irl["irl_dqn"].hyper_distances)


def test_result_accessors_reject_unknown_names(small_result):
    with pytest.raises(ValueError, match=r"channel = 'los'.*\['probabilistic'\]"):
        small_result.episodes("los", "nominal", "bc")
    with pytest.raises(ValueError, match="scenario = 'storm' is invalid"):
        small_result.episodes("probabilistic", "storm", "bc")
    with pytest.raises(ValueError, match="method = 'ppo' is invalid"):
        small_result.episodes("probabilistic", "nominal", "ppo")
    with pytest.raises(ValueError, match="metric = 'snr' is invalid"):
        small_result.step_stats("probabilistic", "nominal", "bc", "snr")
    with pytest.raises(ValueError, match="learner = 'bc' is invalid"):
        small_result.irl_records("probabilistic", "bc")


def test_training_once_per_run_flies_the_same_policies_as_training_per_channel():
    config = ExperimentConfig(n_runs=1,
                              budget=Budget(qlearning_episodes=100, dqn_episodes=30,
                                            irl_max_iter=2, bc_demonstrations=10))
    shared = run_experiment(config.replace(train_per_channel=False), progress=False)
    separate = run_experiment(config, progress=False)
    for scenario in SCENARIOS:
        for method in METHODS:
            a = shared.episodes("los", scenario, method)[0]
            b = separate.episodes("los", scenario, method)[0]
            assert (a.cells, a.powers) == (b.cells, b.powers)
    np.testing.assert_array_equal(shared.irl_records("los", "irl_dqn")[0].hyper_distances,
                                  separate.irl_records("los", "irl_dqn")[0].hyper_distances)
