"""uavirl_edu.evaluation.budgets: the one Budget type, its named budgets and their fast
versions, its checks, and the episodes a registered learner reads from it."""

from __future__ import annotations

import pytest

from uavirl_edu.evaluation import ExperimentConfig
from uavirl_edu.evaluation import methods as registry
from uavirl_edu.evaluation.budgets import Budget, dqn_panel_episodes, reproduce_config


def test_reproduce_config_budgets():
    full = reproduce_config()
    assert full.n_runs == 25 and full.seeds == list(range(25))
    assert full.budget == Budget() and full.channels == ("probabilistic", "los")
    assert full.budget.qlearning_episodes == full.budget.dqn_episodes == 10_000  # Table 2
    assert full.budget.irl_max_iter == 10
    assert full.paper_methods == ("irl_qlearning_paper", "irl_dqn_paper")  # as written
    assert reproduce_config(paper_dqn=False).paper_methods == ("irl_qlearning_paper",)
    assert "irl_dqn_paper" in reproduce_config(fast=True).learners
    assert "irl_dqn_paper" not in reproduce_config(fast=True, paper_dqn=False).learners
    fast = reproduce_config(fast=True).budget
    assert fast.dqn_episodes < full.budget.dqn_episodes
    assert fast.qlearning_episodes < full.budget.qlearning_episodes
    assert reproduce_config(n_runs=4, dqn_episodes=10_000).n_runs == 4
    assert reproduce_config(dqn_episodes=7).budget.dqn_episodes == 7


def test_a_config_replaces_its_own_fields_and_its_budgets():
    config = ExperimentConfig().replace(n_runs=2, qlearning_episodes=3, bc_wind=0.5)
    assert config.n_runs == 2 and config.budget == Budget(qlearning_episodes=3, bc_wind=0.5)
    assert ExperimentConfig().replace(budget=Budget(dqn_episodes=4)).budget.dqn_episodes == 4
    with pytest.raises(ValueError, match=r"ExperimentConfig\.budget = 3 is invalid.*Budget"):
        ExperimentConfig(budget=3)


@pytest.mark.parametrize("named", [Budget.app, Budget.irl_controls])
def test_the_fast_budgets_are_smaller(named):
    fast, full = named(fast=True), named(fast=False)
    assert fast.qlearning_episodes < full.qlearning_episodes == 10_000
    assert fast.dqn_episodes < full.dqn_episodes
    assert fast.irl_max_iter < full.irl_max_iter


def test_the_fast_mode_switch_picks_the_fast_budget(monkeypatch):
    monkeypatch.setenv("UAVIRL_FAST", "1")
    assert Budget.app() == Budget.app(fast=True)
    assert Budget.irl_controls() == Budget.irl_controls(fast=True)
    monkeypatch.setenv("UAVIRL_FAST", "0")
    assert Budget.irl_controls() == Budget(dqn_episodes=1_000)


@pytest.mark.parametrize("field, value", [
    ("dqn_episodes", 0), ("bc_demonstrations", 1.5), ("irl_max_iter", True),
    ("maxent_iterations", -1), ("qlearning_episodes", "many")])
def test_counts_must_be_positive_integers(field, value):
    with pytest.raises(ValueError, match=rf"Budget\.{field} = {value!r}.*positive integer"):
        Budget(**{field: value})


def test_the_demonstrations_wind_is_a_probability():
    with pytest.raises(ValueError, match=r"Budget\.bc_wind = 2.*\[0, 1\]"):
        Budget(bc_wind=2)


def test_a_budget_is_frozen():
    with pytest.raises(AttributeError):
        Budget().dqn_episodes = 3  # type: ignore[misc]


def test_every_learner_reads_its_field_of_the_budget():
    budget = Budget(qlearning_episodes=3, dqn_episodes=4)
    for name in registry.names():
        method = registry.get(name)
        expected = {"qlearning": 3, "dqn": 4, None: 0}[method.budget]
        assert method.episodes(budget) == expected


def test_the_dqn_panel_trains_for_seconds_or_less_in_fast_mode():
    assert dqn_panel_episodes(fast=True) < dqn_panel_episodes(fast=False) == 500
