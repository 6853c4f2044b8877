"""uavirl_edu.evaluation.fitting: one registered method fitted on one environment, per family."""

from __future__ import annotations

import numpy as np
import pytest

from uavirl_edu.evaluation import methods as registry
from uavirl_edu.baselines import ShortestPathPolicy
from uavirl_edu.bc import BehavioralCloning
from uavirl_edu.evaluation.budgets import Budget
from uavirl_edu.expert import OptimalExpert
from uavirl_edu.evaluation.fitting import fit_method
from uavirl_edu.irl.apprenticeship import ApprenticeshipLearning
from uavirl_edu.sim.policies import RandomPolicy
from uavirl_edu.sim.trajectories import rollout

TINY = Budget(bc_demonstrations=4, qlearning_episodes=40, dqn_episodes=20,
                      irl_max_iter=1, maxent_iterations=20)


def test_the_reference_is_the_exact_expert(env, expert):
    fitted = fit_method("expert", env, TINY)
    assert isinstance(fitted, OptimalExpert)
    assert rollout(env, fitted) == rollout(env, expert)


@pytest.mark.parametrize("name, kind", [("shortest_path", ShortestPathPolicy),
                                        ("random", RandomPolicy)])
def test_baselines_are_built_with_the_seed(env, name, kind):
    first, again = fit_method(name, env, TINY, random_state=3), fit_method(name, env, TINY,
                                                                           random_state=3)
    assert isinstance(first, kind)
    assert rollout(env, first, seed=0) == rollout(env, again, seed=0)


def test_cloning_fits_a_tree_on_the_budget_s_demonstrations(env):
    fitted = fit_method("bc", env, TINY, random_state=0)
    assert isinstance(fitted, BehavioralCloning) and 0.0 < fitted.accuracy_ <= 1.0


def test_maxent_plans_its_recovered_reward_with_the_method_s_learner(env):
    fitted = fit_method("maxent_planner", env, TINY, random_state=0)
    assert isinstance(fitted, OptimalExpert)
    assert np.isclose(np.linalg.norm(fitted.weights_), 1.0)  # MaxEnt's unit weights


@pytest.mark.parametrize("name, episodes", [("irl_planner", 0), ("irl_qlearning", 40)])
def test_apprenticeship_runs_algorithm_1_with_the_method_s_learner(env, name, episodes):
    reports = []
    fitted = fit_method(name, env, TINY, random_state=0,
                        callback=lambda *report: reports.append(report), callback_every=10)
    assert isinstance(fitted, ApprenticeshipLearning)
    assert fitted.n_iter_ <= TINY.irl_max_iter
    assert fitted.policy_.episode_returns_.size == episodes
    assert (len(reports) > 0) == (episodes > 0)  # the learner reports while it trains
    again = fit_method(name, env, TINY, random_state=0)
    assert rollout(env, again) == rollout(env, fitted)  # the seed fixes everything


def test_the_human_pilot_and_unknown_names_are_refused(env):
    with pytest.raises(ValueError, match=r"method = 'human'.*not fitted"):
        fit_method("human", env, TINY)
    with pytest.raises(ValueError, match=r"method = 'oracle'.*'expert'"):
        fit_method("oracle", env, TINY)
    assert "human" in registry.names(registry.HUMAN)
