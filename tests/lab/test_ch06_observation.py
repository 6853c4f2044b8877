"""lab.chapters.ch06_observation: chapter 6's aliased pair (two cells the features cannot tell
apart), judged by property on the paper's world and hidden ones, and the stored measurement of
both learners on Algorithm 1's rewards."""

import numpy as np
import pytest

from uavirl_edu import UAVEnv
from uavirl_edu.sim.config import SimConfig
from uavirl_edu.lab import check
from uavirl_edu.lab.chapters.ch06_observation import (LEARNERS, OBSERVATION_EPISODES, REWARD_SEEDS,
                                                      aliased_pair)
from uavirl_edu.lab.stored import load_stored, stored_builders
from uavirl_edu.sim.observations import observation_table


@pytest.fixture(scope="module")
def env():
    return UAVEnv()


def test_the_reference_finds_two_cells_with_equal_features_and_distinct_markov_inputs(env):
    first, second = aliased_pair(env.features.values)
    table = env.features.values.astype(np.float32)
    assert first[0] != second[0]
    np.testing.assert_array_equal(table[first], table[second])
    markov = observation_table(env, "markov").reshape(*table.shape[:3], -1)
    assert not np.array_equal(markov[first], markov[second])  # the Markov observation tells


def test_a_world_without_aliasing_is_refused():
    table = np.arange(2 * 2 * 1 * 5, dtype=float).reshape(2, 2, 1, 5)
    with pytest.raises(ValueError, match="no two cells share a feature vector"):
        aliased_pair(table)


@pytest.mark.parametrize("hidden", [False, True])
def test_the_reference_passes(env, hidden):
    assert check("06-aliased-pair", aliased_pair, hidden=hidden, env=env).solved


def test_any_aliased_pair_passes_not_only_the_references(env):
    # the wind pair (section 4.6): cell 5 at hop 0 looks like the source
    assert check("06-aliased-pair", lambda table: ((0, 0, 0), (5, 0, 0)), env=env).solved
    assert check("06-aliased-pair", lambda table: [[5, 0, 3], [0, 0, 3]], env=env).solved


@pytest.mark.parametrize("answer, status, says", [
    (lambda table: ((0, 0, 0), (0, 1, 0)), "not yet right", "both states are in cell 0"),
    (lambda table: ((0, 0, 0), (1, 0, 0)), "not yet right", "differ: the network tells"),
    (lambda table: ((0, 0, 0),), "malformed", "expected two states"),
    (lambda table: ((0, 0, 0), (-5, 0, 0)), "malformed", "indices >= 0"),
    (lambda table: ((0, 0, 0), (99, 0, 0)), "malformed", "inside the table's shape"),
    (lambda table: "0 5", "malformed", "expected two states"),
])
def test_wrong_and_malformed_pairs(env, answer, status, says):
    verdict = check("06-aliased-pair", answer, env=env)
    assert verdict.status == status and says in verdict.message


def test_the_hidden_worlds_reject_the_paper_worlds_pair(env):
    # hard-coding the pair of the paper's world passes the public check only
    def memorised(table):
        return (0, 0, 0), (5, 0, 0)
    assert check("06-aliased-pair", memorised, env=env).solved
    assert check("06-aliased-pair", memorised, hidden=True, env=env).status == "not yet right"
    for seed in (1, 2, 3):  # each hidden world has a pair of its own
        table = UAVEnv(SimConfig(ue_layout="random", ue_seed=seed)).features.values
        first, second = aliased_pair(table)
        assert first[0] != second[0]


def test_the_stored_measurement_covers_every_reward_and_setting():
    assert "06-observation" in stored_builders()
    stored = load_stored("06-observation")
    assert stored["n_episodes"] == OBSERVATION_EPISODES
    assert {r["seed"] for r in stored["rewards"]} == set(REWARD_SEEDS)
    settings = {f"{learner}-{obs}" for learner in LEARNERS for obs in ("features", "markov")}
    assert set(stored["settings"]) == settings
    for setting in stored["settings"].values():
        regrets = np.array(setting["regrets"])
        assert regrets.shape == (len(stored["rewards"]),) and np.all(regrets >= -1e-9)
    for reward in stored["rewards"]:
        assert np.isclose(np.linalg.norm(reward["weights"]), 1.0)
