"""bench.py: ``run_benchmarks(fast=True)`` reports every key as a finite number (a smoke test of
the benchmarks, not a timing assertion)."""

import math

import pytest

from uavirl_edu.cli import bench

RATES_AND_TIMES = (
    "env_steps_per_s", "world_build_100x100_s", "world_build_100x100_mib",
    "qlfa_env_steps_per_s_r1", "qlfa_env_steps_per_s_r25",
    "qlfa_batch_speedup", "dqn_updates_per_s_r1", "dqn_updates_per_s_r25", "dqn_batch_speedup",
    "dqn_paper_updates_per_s_r25", "dqn_bare_updates_per_s_r25", "dqn_bare_gflops",
    "float32_peak_gflops", "dqn_update_limit_per_s_r25", "dqn_updates_r25_of_bare",
    "dqn_updates_r25_of_limit",
    "irl_qlfa_s", "irl_dqn_s", "irl_dqn_markov_s", "expert_fit_reward_ms", "expert_fit_paper_ms",
    "expert_windy_demos_per_s", "reproduce_5_runs_s", "reproduce_paper_s_extrapolated",
    "transfer_worlds_per_min_w1", "transfer_worlds_per_min_w2",
    "transfer_worlds_per_min_dask_w2", "peak_memory_mib",
)
REGRETS = ("dqn_regret", "dqn_regret_markov", "irl_qlfa_regret", "irl_dqn_regret",
           "irl_dqn_markov_regret")


@pytest.fixture(scope="module")
def results():
    return bench.run_benchmarks(fast=True)


def test_every_rate_and_time_is_a_finite_positive_number(results):
    for key in RATES_AND_TIMES:
        assert isinstance(results[key], float) and math.isfinite(results[key]), key
        assert results[key] > 0, key


def test_regrets_are_finite_and_non_negative(results):
    for key in REGRETS:
        assert math.isfinite(results[key]) and results[key] >= 0, key


def test_derived_keys_follow_from_the_measured_ones(results):
    assert results["qlfa_batch_speedup"] == pytest.approx(
        results["qlfa_env_steps_per_s_r25"] / results["qlfa_env_steps_per_s_r1"])
    assert results["dqn_batch_speedup"] == pytest.approx(
        results["dqn_updates_per_s_r25"] / results["dqn_updates_per_s_r1"])
    assert results["dqn_updates_r25_of_bare"] == pytest.approx(
        results["dqn_updates_per_s_r25"] / results["dqn_bare_updates_per_s_r25"])
    assert results["dqn_updates_r25_of_limit"] == pytest.approx(
        results["dqn_updates_per_s_r25"] / results["dqn_update_limit_per_s_r25"])
    assert results["reproduce_paper_s_extrapolated"] == pytest.approx(
        5 * results["reproduce_5_runs_s"])  # linear in the runs, 25 / 5
    assert results["irl_dqn_reaches_destination"] in (0.0, 1.0)
    assert results["irl_dqn_markov_reaches_destination"] in (0.0, 1.0)
    assert 1 <= results["irl_qlfa_iterations"] <= 2 and 1 <= results["irl_dqn_iterations"] <= 2
    assert 1 <= results["irl_dqn_markov_iterations"] <= 2

