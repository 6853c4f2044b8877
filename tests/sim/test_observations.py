"""observations.py: what a learner reads, the Markov observation and its Gymnasium wrapper."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from uavirl_edu import SimConfig, UAVEnv
from uavirl_edu.sim.observations import (MarkovObservation, ObservationEncoding, check_observation,
                                         observation_table)
from uavirl_edu.sim.wind import RandomWind

W = [0.1, -0.2, 1.0, 0.3, -0.5]


def flat_state(env, cell, hops, power):
    n_cells, n_hops, n_powers = env.tables.features.values.shape[:3]
    return (cell * n_hops + hops) * n_powers + power


@pytest.mark.filterwarnings("ignore:.*is different from the unwrapped version")
@pytest.mark.parametrize("config", [None, SimConfig(ue_layout="random", ue_mobility=True)])
def test_gymnasium_check_env_passes_on_the_wrapper(config):
    check_env(MarkovObservation(UAVEnv(config, weights=W)), skip_render_check=True)


def test_the_observation_space_is_the_features_then_the_cell_and_the_hop_fraction():
    env = MarkovObservation(UAVEnv())
    space = env.observation_space
    assert isinstance(space, gymnasium.spaces.Box) and space.dtype == np.float32
    assert space.shape == (5 + 25 + 1,)
    np.testing.assert_array_equal(space.low[:5], env.unwrapped.observation_space.low)
    np.testing.assert_array_equal(space.high[:5], env.unwrapped.observation_space.high)
    assert (space.low[5:] == 0).all() and (space.high[5:] == 1).all()
    obs, info = env.reset(seed=0)
    assert obs.dtype == np.float32 and space.contains(obs)
    assert obs[5 + info["cell"]] == 1 and obs[5:30].sum() == 1 and obs[30] == 0


def test_the_default_world_aliases_cell_5_at_hop_0_with_the_source():
    env = UAVEnv()
    source, aliased = flat_state(env, 0, 0, 0), flat_state(env, 5, 0, 0)
    features, markov = observation_table(env), observation_table(env, "markov")
    np.testing.assert_array_equal(features[source].astype(np.float32),
                                  features[aliased].astype(np.float32))
    assert not np.array_equal(markov[source], markov[aliased])
    n_states = features.shape[0]
    assert len(np.unique(features.astype(np.float32), axis=0)) < n_states  # aliasing
    assert len(np.unique(markov.astype(np.float32), axis=0)) == n_states  # none left


def test_the_features_table_is_the_feature_table_bit_for_bit():
    env = UAVEnv()
    table = observation_table(env)
    np.testing.assert_array_equal(table, env.features.values.reshape(-1, 5))
    assert table.dtype == np.float64


def test_the_wrapper_shows_the_table_row_of_the_state_it_is_in():
    env = MarkovObservation(UAVEnv(weights=W))
    table = observation_table(env.unwrapped, "markov").astype(np.float32)
    actions = np.random.default_rng(3).integers(36, size=40)
    obs, info = env.reset(seed=1)
    for action in actions:
        state = env.unwrapped.state
        np.testing.assert_array_equal(obs, table[flat_state(env.unwrapped, *state)])
        encoding = env.encoding
        np.testing.assert_array_equal(
            np.asarray(encoding.from_step(env.unwrapped.features.values[state].astype(
                np.float32), info), dtype=np.float32), obs)
        obs, reward, terminated, truncated, info = env.step(int(action))
        if terminated or truncated:
            obs, info = env.reset()


def test_wind_inside_the_wrapper_encodes_the_gusts_state():
    env = MarkovObservation(RandomWind(UAVEnv(weights=W), 1.0, np.random.default_rng(0)))
    obs, info = env.reset(seed=0)
    obs, _, _, _, info = env.step(0)
    assert obs[5 + info["cell"]] == 1 and obs[30] == np.float32(info["hops"] / 8)


def test_rewards_ends_and_infos_are_the_environments():
    bare, wrapped = UAVEnv(weights=W), MarkovObservation(UAVEnv(weights=W))
    actions = np.random.default_rng(0).integers(36, size=8)
    for env in (bare, wrapped):
        env.reset(seed=4)
    for action in actions:
        a, b = bare.step(int(action)), wrapped.step(int(action))
        np.testing.assert_array_equal(a[0], b[0][:5])
        assert a[1:] == b[1:]
        if a[2] or a[3]:
            break


def test_encoding_size_and_values():
    encoding = ObservationEncoding("markov", n_cells=4, hop_limit=3)
    assert encoding.size == 10 and ObservationEncoding("features", 4, 3).size == 5
    x = encoding.encode(np.arange(5.0), 2, 3)
    np.testing.assert_array_equal(x, [0, 1, 2, 3, 4, 0, 0, 1, 0, 1])
    batch = encoding.encode(np.zeros((2, 5)), [0, 3], [0, 1])
    np.testing.assert_array_equal(batch[:, 5:], [[1, 0, 0, 0, 0], [0, 0, 0, 1, 1 / 3]])
    features = np.ones(5, np.float32)
    assert ObservationEncoding("features", 4, 3).from_step(features, None) is features


@pytest.mark.parametrize("call, message", [
    (lambda: check_observation("pixels"), r"observation = 'pixels' is invalid: expected one of "
     r"\['features', 'markov'\]"),
    (lambda: check_observation(None), r"observation = None is invalid"),
    (lambda: ObservationEncoding("cells", 4, 3), r"observation = 'cells' is invalid"),
    (lambda: ObservationEncoding("markov", 0, 3), r"ObservationEncoding.n_cells = 0 is "
     r"invalid: expected an integer >= 1"),
    (lambda: ObservationEncoding("markov", 4, True), r"ObservationEncoding.hop_limit = True"),
    (lambda: ObservationEncoding("markov", 4, 3).from_step(np.zeros(5), None),
     r"info = None is invalid with the features obs of shape \(5,\): observation = 'markov' "
     r"needs info\['cell'\] and info\['hops'\]"),
    (lambda: ObservationEncoding("markov", 4, 3).from_step(np.zeros(5), {"cell": 4, "hops": 0}),
     r"info cell = 4, hops = 0 is invalid: expected a cell in 0..3 and hops in 0..3"),
    (lambda: ObservationEncoding("markov", 4, 3).from_step(np.zeros(7), {}),
     r"obs of shape \(7,\) is invalid for observation = 'markov': expected \(10,\)"),
    (lambda: ObservationEncoding("markov", 4, 3).table(UAVEnv()), r"env has 25 cells and hop "
     r"limit 8: this 'markov' observation was made for 4 cells and hop limit 3"),
    (lambda: observation_table(UAVEnv(), "Markov"), r"observation = 'Markov' is invalid"),
    (lambda: MarkovObservation(gymnasium.make("CartPole-v1")), r"env = .* is invalid: "
     "expected a UAVEnv or a wrapper of one"),
])
def test_bad_values_are_rejected_naming_the_parameter(call, message):
    with pytest.raises(ValueError, match=message):
        call()

