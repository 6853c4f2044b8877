"""evaluation.transfer: the paper world's rewards flown in unseen worlds, each flight scored
exactly against the world's own expert, the same on this machine's cores and on a Dask
cluster."""

import dataclasses

import numpy as np
import pytest

from uavirl_edu.evaluation.budgets import Budget
from uavirl_edu.evaluation.transfer import (PaperWorldRewards, TransferConfig, fly_world,
                                            run_transfer, train_in_paper_world)
from uavirl_edu.evaluation.transfer_records import (LEARNER_METHODS, TRANSFER_COLOURS,
                                                    TRANSFER_METHODS)
from uavirl_edu.expert import OptimalExpert, default_expert_weights
from uavirl_edu.regret import regret
from uavirl_edu.sim.env import UAVEnv
from uavirl_edu.sim.world_families import FAMILIES, unseen_worlds

SMALL = TransferConfig.fast(families=("ue_layouts", "grid_7x7"), n_worlds=3, n_learner_worlds=1,
                            seeds=(0, 1), budget=Budget(dqn_episodes=30, qlearning_episodes=30,
                                                        maxent_iterations=40,
                                                        bc_demonstrations=20))


@pytest.fixture(scope="module")
def rewards() -> PaperWorldRewards:
    return train_in_paper_world(SMALL)


@pytest.fixture(scope="module")
def result(rewards):
    return run_transfer(SMALL, rewards=rewards)


def test_the_paper_world_gives_one_reward_and_one_tree_per_seed(rewards):
    assert rewards.seeds == (0, 1)
    assert rewards.irl.shape == rewards.maxent.shape == (2, 5)
    assert np.allclose(np.linalg.norm(rewards.maxent, axis=1), 1.0)
    assert len(rewards.trees) == 2 and all(hasattr(tree, "act") for tree in rewards.trees)
    again = train_in_paper_world(SMALL)
    assert np.array_equal(again.irl, rewards.irl) and np.array_equal(again.maxent,
                                                                      rewards.maxent)


def test_every_world_holds_every_method_once_per_seed(result):
    assert [(w.family, w.index) for w in result.worlds] == [
        (f, i) for f in SMALL.families for i in range(3)]
    for world in result.worlds:
        assert world.config == unseen_worlds(world.family, 3, SMALL.world_seed)[world.index]
        flown = {f.method for f in world.flights}
        learners = set(LEARNER_METHODS) if world.index < SMALL.n_learner_worlds else set()
        assert flown == set(TRANSFER_METHODS) - set(LEARNER_METHODS) | learners
        assert len(world.of("expert")) == 1 and world.of("expert")[0].gap == 0.0
        for method in flown - {"expert"}:
            assert [f.seed for f in world.of(method)] == [0, 1]
        for flight in world.flights:
            assert flight.cells[0] == world.config.source_cell
            assert flight.arrived == (flight.cells[-1] == world.config.destination_cell)


def test_each_planned_gap_is_the_exact_regret_from_the_source(result):
    """The gap of a flight is V*(source) - V_pi(source) under the world's expert weights,
    as the regret module computes it by policy evaluation (no flight)."""
    for world in result.worlds[:2] + result.worlds[3:4]:
        env = UAVEnv(world.config)
        weights = default_expert_weights(world.config)
        for reward in ("irl", "maxent"):
            for seed, w, flight in zip(result.rewards.seeds, result.rewards.weights(reward),
                                       world.of(f"{reward}_planner")):
                planner = OptimalExpert().fit(env, w)
                exact = regret(planner, env, weights).source
                assert flight.gap == pytest.approx(exact, abs=1e-9)
                assert flight.gap >= -1e-9  # nothing beats the world's expert


def test_a_world_flown_alone_is_the_world_of_the_run(result, rewards):
    world = result.worlds[0]
    alone = fly_world(world.family, world.index, world.config, rewards, SMALL, True)
    assert alone == world


def test_a_dask_cluster_gives_the_results_of_this_machine(result, rewards):
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        on_cluster = run_transfer(SMALL.replace(scheduler=cluster.scheduler_address),
                                  rewards=rewards)
    assert on_cluster.worlds == result.worlds


@pytest.mark.parametrize("changes, message", [
    ({"families": ("moon",)}, r"families = \('moon',\) is invalid: expected a non-empty tuple "
                              r"of distinct families from \['ue_layouts'"),
    ({"families": ()}, r"families = \(\) is invalid"),
    ({"n_worlds": 0}, r"n_worlds = 0 is invalid: expected an integer >= 1"),
    ({"n_learner_worlds": -1}, r"n_learner_worlds = -1 is invalid: expected an integer >= 0"),
    ({"n_worlds": 2, "n_learner_worlds": 3},
     r"n_learner_worlds = 3 is invalid: expected at most n_worlds = 2"),
    ({"seeds": (0, 0)}, r"seeds = \(0, 0\) is invalid: expected a non-empty tuple of distinct "
                        r"integers >= 0"),
    ({"seeds": [0]}, r"seeds = \[0\] is invalid"),
    ({"world_seed": -1}, r"world_seed = -1 is invalid: expected an integer >= 0"),
    ({"budget": {"dqn_episodes": 3}}, r"budget = .* is invalid: expected a Budget"),
    ({"gamma": 0.0}, r"gamma = 0.0 is invalid: expected a discount in \(0, 1\]"),
    ({"irl_epsilon": 0}, r"irl_epsilon = 0 is invalid: expected a finite number > 0"),
    ({"mu_form": "both"}, r"mu_form = 'both' is invalid: expected one of \['paper', "),
    ({"n_jobs": 0}, r"n_jobs = 0 is invalid: expected an integer >= 1"),
    ({"scheduler": "localhost:8786"}, r"scheduler = 'localhost:8786' is invalid"),
])
def test_a_bad_setting_is_named(changes, message):
    with pytest.raises(ValueError, match=message):
        TransferConfig(**changes)


def test_bad_rewards_and_config_are_refused_before_any_flight(rewards):
    with pytest.raises(ValueError, match=r"config = 3 is invalid: expected a TransferConfig"):
        run_transfer(3)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"rewards.seeds = \(0, 1\) is invalid: expected the "
                       r"config's seeds \(4,\)"):
        run_transfer(SMALL.replace(seeds=(4,)), rewards=rewards)


def test_the_defaults_are_the_documented_experiment():
    config = TransferConfig()
    assert config.families == FAMILIES and config.n_worlds >= 100
    assert config.n_learner_worlds >= 25 and config.seeds == (0, 1, 2, 3, 4)
    assert set(TRANSFER_COLOURS) == set(TRANSFER_METHODS)
    fast = TransferConfig.fast()
    assert fast.n_worlds < config.n_worlds and dataclasses.replace(fast) == fast


def test_an_unknown_reward_is_named(rewards):
    assert rewards.weights("maxent") is rewards.maxent
    with pytest.raises(ValueError, match=r"reward = 'bc' is invalid: expected 'irl' or 'maxent'"):
        rewards.weights("bc")
