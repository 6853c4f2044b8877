"""The textbook Algorithm 1 against the engine: ``ApprenticeshipLearning`` with the exact
planner as its learner gives the textbook's w, D and stopping iteration on the same seed."""

from __future__ import annotations


import numpy as np
import pytest

from uavirl_edu import SimConfig, UAVEnv
from uavirl_edu.expert import OptimalExpert, demonstrate
from uavirl_edu.irl.apprenticeship import ApprenticeshipLearning, feature_expectation
from uavirl_edu.irl.weights import max_margin_weights
from uavirl_edu.sim.policies import RandomPolicy
from uavirl_edu.textbook.algorithm_1 import (apprenticeship_learning, expert_feature_expectation,
                                             run_simulation, solve_qp)
from uavirl_edu.sim.trajectories import rollout

SEEDS = (0, 1, 2, 6)


def planner(env: UAVEnv, w: np.ndarray) -> OptimalExpert:
    """The exact planner as inner RL: the engine's "perfect RL" learner."""
    return OptimalExpert().fit(env, weights=w)


def small_world() -> UAVEnv:
    """The 2x3 world of tests/learners/conftest.py."""
    return UAVEnv(SimConfig(n_rows=2, n_cols=3, hop_limit=3, ue_layout="random", n_ues=12,
                            ue_seed=9, source_cell=0, destination_cell=5),
                  weights=np.array([-0.5, -0.5, 1.0, 0.0, -1.0]))


@pytest.fixture(scope="module", params=["default", "small"])
def world(request):
    env = UAVEnv() if request.param == "default" else small_world()
    return env, demonstrate(env, OptimalExpert().fit(env), 1, np.random.default_rng(0))


@pytest.mark.parametrize("seed", SEEDS)
def test_engine_with_the_exact_planner_equals_the_textbook(world, seed):
    env, demos = world
    engine = ApprenticeshipLearning(OptimalExpert(), random_state=seed, progress=False
                                    ).fit(demos, env)
    book = apprenticeship_learning(demos, env, planner, random_state=seed)
    assert len(book.weights) == engine.n_iter_
    np.testing.assert_allclose(book.weights, [r.weights for r in engine.history_],
                               rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(book.hyper_distances, engine.hyper_distances_,
                               rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(book.mus, engine.mu_learners_, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(book.mu_expert, engine.mu_expert_, rtol=1e-12)
    assert book.stopping_iteration == engine.stopping_iteration_ + 1
    assert book.converged == engine.converged_
    np.testing.assert_allclose(book.weights_, engine.weights_, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(book.mu_, engine.mu_, rtol=1e-12, atol=1e-12)
    assert rollout(env, book.policy_) == rollout(env, engine)  # the same returned policy


@pytest.mark.parametrize("demo_seed", [1, 2, 3])
def test_engine_equals_the_textbook_on_windy_demonstrations(world, demo_seed):
    """Five demonstrations pushed by wind (each a different flight): mu_E averages them."""
    env, _ = world
    demos = demonstrate(env, OptimalExpert().fit(env), 5, np.random.default_rng(demo_seed),
                        wind=0.3)
    engine = ApprenticeshipLearning(OptimalExpert(), random_state=demo_seed, progress=False
                                    ).fit(demos, env)
    book = apprenticeship_learning(demos, env, planner, random_state=demo_seed)
    np.testing.assert_allclose(book.mu_expert, engine.mu_expert_, rtol=1e-12)
    np.testing.assert_allclose(book.weights, [r.weights for r in engine.history_],
                               rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(book.hyper_distances, engine.hyper_distances_,
                               rtol=1e-9, atol=1e-12)
    assert book.stopping_iteration == engine.stopping_iteration_ + 1


def test_the_loop_stops_on_D_and_returns_the_stopping_iteration(env, expert_demos):
    book = apprenticeship_learning(expert_demos, env, planner, random_state=0, max_iter=10)
    n = book.stopping_iteration
    assert book.converged and n == len(book.weights) == len(book.policies) == len(book.mus) - 1
    assert book.hyper_distances[-1] < 0.1 and min(book.hyper_distances[:-1]) >= 0.1
    assert book.policy_ is book.policies[-1] and book.mu_ is book.mus[-1]
    short = apprenticeship_learning(expert_demos, env, planner, random_state=0, max_iter=2)
    assert not short.converged and short.stopping_iteration == 2  # the last iteration
    np.testing.assert_array_equal(short.weights, book.weights[:2])


def test_feature_expectations_are_eq_15_as_printed(env, expert_demos):
    np.testing.assert_array_equal(expert_feature_expectation(expert_demos, 0.99),
                                  feature_expectation(expert_demos, 0.99, form="paper"))
    policy = RandomPolicy(env, random_state=5)
    flown = run_simulation(env, policy, 0.9, seed=5)
    again = rollout(env, RandomPolicy(env, random_state=5), seed=5)
    np.testing.assert_allclose(flown, feature_expectation([again], 0.9), rtol=1e-12)


def test_the_qp_equals_the_engines_and_drops_rows_when_infeasible():
    mu_e = np.array([3.1, 3.4, 0.9, 5.5, 1.3])
    learners = [np.array([6.0, 4.3, 0.0, 4.6, 2.2]), np.array([2.0, 2.0, 1.0, 2.0, 3.0])]
    np.testing.assert_allclose(solve_qp(mu_e, learners), max_margin_weights(mu_e, learners),
                               rtol=1e-9, atol=1e-12)
    infeasible = [2 * mu_e, learners[0]]  # no w has w . mu_E >= 1 and w . 2 mu_E <= -1
    w = solve_qp(mu_e, infeasible)
    np.testing.assert_allclose(w, max_margin_weights(mu_e, learners[:1]), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(solve_qp(mu_e, [2 * mu_e]), mu_e / np.linalg.norm(mu_e))
    assert abs(np.linalg.norm(solve_qp(mu_e, [])) - 1) < 1e-12


@pytest.mark.parametrize("name, value, message", [
    ("epsilon", 0.0, "epsilon = 0.0 is invalid: expected a number > 0"),
    ("epsilon", -1, "epsilon = -1 is invalid"),
    ("epsilon", True, "epsilon = True is invalid"),
    ("max_iter", 0, "max_iter = 0 is invalid: expected an integer >= 1"),
    ("max_iter", 2.5, "max_iter = 2.5 is invalid"),
    ("gamma", 1.5, r"gamma = 1.5 is invalid: expected a discount in \(0, 1\]"),
    ("gamma", 0, "gamma = 0 is invalid"),
])
def test_bad_parameters_are_named(env, expert_demos, name, value, message):
    with pytest.raises(ValueError, match=message):
        apprenticeship_learning(expert_demos, env, planner, **{name: value})


def test_bad_demonstrations_and_inner_rl_are_named(env, expert_demos):
    with pytest.raises(ValueError, match=r"demonstrations = \[\] is invalid"):
        apprenticeship_learning([], env, planner)
    with pytest.raises(ValueError, match="inner_rl = 3 is invalid: expected a function"):
        apprenticeship_learning(expert_demos, env, 3)
