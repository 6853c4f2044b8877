"""uavirl_edu.evaluation.budgets: every training budget, its fast version, its checks, and the episodes
it gives each budget key of the registry."""

from __future__ import annotations

import pytest

from uavirl_edu.evaluation.budgets import (EpisodeBudget, IRLBudget, TrainingBudget,
                                           dqn_panel_episodes, reproduce_config)
from uavirl_edu.evaluation import ExperimentConfig
from uavirl_edu.evaluation.methods import BUDGET_KEYS


def test_reproduce_config_budgets():
    full = reproduce_config()
    assert full.n_runs == 25 and full.seeds == list(range(25))
    assert full.qlfa_episodes == 10_000 and full.channels == ("probabilistic", "los")
    assert full.dqn_episodes == 10_000 and full.irl_max_iter == 10  # the paper's budget
    assert full.paper_methods == ("irl_qlearning_paper",)
    assert reproduce_config(paper_dqn=True).paper_methods == ("irl_qlearning_paper",
                                                              "irl_dqn_paper")
    assert "irl_dqn_paper" in reproduce_config(fast=True, paper_dqn=True).learners
    fast = reproduce_config(fast=True)
    assert fast.dqn_episodes < full.dqn_episodes and fast.qlfa_episodes < full.qlfa_episodes
    assert reproduce_config(n_runs=4, dqn_episodes=10_000).n_runs == 4
    assert reproduce_config(dqn_episodes=10_000).dqn_episodes == 10_000


@pytest.mark.parametrize("budget_class, iterations", [(TrainingBudget, "irl_iterations"),
                                                      (IRLBudget, "max_iter")])
def test_the_fast_budgets_are_smaller(budget_class, iterations):
    fast, full = budget_class.default(fast=True), budget_class.default(fast=False)
    assert fast.qlearning_episodes < full.qlearning_episodes == 10_000
    assert fast.dqn_episodes < full.dqn_episodes
    assert getattr(fast, iterations) < getattr(full, iterations)


def test_the_fast_mode_switch_picks_the_fast_budget(monkeypatch):
    monkeypatch.setenv("UAVIRL_FAST", "1")
    assert TrainingBudget.default() == TrainingBudget.default(fast=True)
    assert IRLBudget.default() == IRLBudget.default(fast=True)
    monkeypatch.setenv("UAVIRL_FAST", "0")
    assert IRLBudget.default() == IRLBudget()


@pytest.mark.parametrize("budget, field, value", [
    (TrainingBudget, "dqn_episodes", 0), (TrainingBudget, "demonstrations", 1.5),
    (TrainingBudget, "irl_iterations", True), (TrainingBudget, "maxent_iterations", -1),
    (IRLBudget, "max_iter", 0), (IRLBudget, "qlearning_episodes", "many"),
    (EpisodeBudget, "dqn_episodes", 0)])
def test_counts_must_be_positive_integers(budget, field, value):
    with pytest.raises(ValueError, match=rf"{budget.__name__}\.{field} = {value!r}.*positive "
                                         "integer"):
        budget(**{field: value})


def test_the_demonstrations_wind_is_a_probability():
    with pytest.raises(ValueError, match=r"TrainingBudget\.demo_wind = 2.*\[0, 1\]"):
        TrainingBudget(demo_wind=2)


def test_every_budget_answers_every_key():
    for budget in (ExperimentConfig(qlfa_episodes=3, dqn_episodes=4),
                   TrainingBudget(qlearning_episodes=3, dqn_episodes=4),
                   IRLBudget(qlearning_episodes=3, dqn_episodes=4)):
        assert [budget.episodes(key) for key in BUDGET_KEYS] == [3, 4]
        with pytest.raises(ValueError, match=r"budget = 'ppo'.*\['qlearning', 'dqn'\]"):
            budget.episodes("ppo")


def test_the_dqn_panel_trains_for_seconds_or_less_in_fast_mode():
    from uavirl_edu.evaluation.budgets import dqn_panel_episodes as default_episodes

    assert default_episodes is dqn_panel_episodes
    assert dqn_panel_episodes(fast=True) < dqn_panel_episodes(fast=False) == 500
