"""What the learners read: ``observation="features"`` (eq. (11), the default) or ``"markov"``."""

import numpy as np
import pytest
import torch

from uavirl_edu import SimConfig, UAVEnv
from uavirl_edu.learners import DQN, QLearningLFA
from uavirl_edu.learners.dqn_file import _as_arrays
from uavirl_edu._internal.loading import FileCheck, digest
from uavirl_edu.sim.observations import MarkovObservation, observation_table
from uavirl_edu.sim.trajectories import rollout

W = np.array([-0.5, -0.5, 1.0, 0.0, -1.0])
ALIASED = SimConfig(n_rows=2, n_cols=3, hop_limit=3, ue_layout="random", n_ues=3, ue_seed=1,
                    source_cell=0, destination_cell=5)
"""A 2x3 world with few UEs, so that some states of different cells share their features."""


def learners(observation):
    return [QLearningLFA(n_episodes=40, observation=observation, random_state=3),
            DQN(n_episodes=30, learning_starts=10, observation=observation, random_state=3)]


@pytest.fixture(scope="module")
def env() -> UAVEnv:
    return UAVEnv(ALIASED, weights=W)


def fitted_values(model):
    if isinstance(model, DQN):
        return [p.detach().numpy() for p in model.q_network_.parameters()]
    return [model.theta_]


def assert_same_bits(a, b):
    for x, y in zip(fitted_values(a) + [a.episode_returns_, a.episode_cells_],
                    fitted_values(b) + [b.episode_returns_, b.episode_cells_]):
        np.testing.assert_array_equal(x, y)


def test_the_world_of_these_tests_aliases_states(env):
    features = observation_table(env).astype(np.float32)
    assert len(np.unique(features, axis=0)) < features.shape[0]
    markov = observation_table(env, "markov").astype(np.float32)
    assert len(np.unique(markov, axis=0)) == markov.shape[0]


@pytest.mark.parametrize("index", [0, 1])
def test_features_is_the_default_and_markov_trains_another_learner(env, index):
    features = learners("features")[index]
    default = type(features)(**{k: v for k, v in features.get_params().items()
                                if k != "observation"})
    assert default.observation == "features"
    assert_same_bits(features.fit(env), default.fit(env))
    markov = learners("markov")[index].fit(env)
    assert fitted_values(markov)[0].shape != fitted_values(default)[0].shape


@pytest.mark.parametrize("observation", ["features", "markov"])
@pytest.mark.parametrize("index", [0, 1])
def test_both_learners_fit_act_and_save_with_both_observations(env, tmp_path, observation,
                                                                 index):
    model = learners(observation)[index].fit(env)
    size = observation_table(env, observation).shape[1]
    assert model.observation_encoding_.size == size == (5 if observation == "features" else 12)
    wrapped = MarkovObservation(UAVEnv(ALIASED, weights=W)) if observation == "markov" else env
    obs, info = wrapped.reset(seed=0)
    bare_obs, bare_info = env.reset(seed=0)
    assert model.act(obs) == model.act(bare_obs, bare_info)  # the wrapper's, or info's
    n_states = observation_table(env).shape[0]
    assert model.q_values(observation_table(env, observation)).shape == (n_states, 36)
    path = model.save(tmp_path / ("m.pt" if isinstance(model, DQN) else "m.npz"))
    loaded = type(model).load(path)
    assert loaded.observation == observation
    assert loaded.observation_encoding_ == model.observation_encoding_
    table = observation_table(env, observation)
    np.testing.assert_array_equal(loaded.q_values(table), model.q_values(table))
    assert rollout(env, loaded) == rollout(env, model)
    np.testing.assert_array_equal(rollout(wrapped, model).acts, rollout(env, model).acts)


@pytest.mark.parametrize("index", [0, 1])
def test_markov_runs_are_the_same_bits_alone_and_in_a_batch(env, index):
    learner = learners("markov")[index]
    batch = learner.fit_runs(env, np.stack([W, -W]), [3, 8])
    again = learner.fit_runs(env, np.stack([W, -W]), [3, 8])
    alone = learner.set_params(random_state=8).fit(env, -W)
    for a, b in zip(batch, again):
        assert_same_bits(a, b)
    assert_same_bits(batch[1], alone)


def test_markov_qlearning_onehot_is_a_table_over_the_states(env):
    model = learners("markov")[0].fit(env)
    assert model.theta_.shape == (36, observation_table(env).shape[0])
    features_model = learners("features")[0].fit(env)
    n_distinct = len(np.unique(observation_table(env).astype(np.float32), axis=0))
    assert features_model.theta_.shape == (36, n_distinct) and n_distinct < 144


def test_markov_raw_basis_is_a_bias_and_the_observation(env):
    model = QLearningLFA(n_episodes=20, basis="raw", learning_rate=0.01, observation="markov",
                         random_state=0).fit(env)
    assert model.theta_.shape == (36, 1 + 12)


@pytest.mark.parametrize("index", [0, 1])
def test_a_markov_learner_rejects_features_without_info(env, index):
    model = learners("markov")[index].fit(env)
    with pytest.raises(ValueError, match=r"obs of shape \(5,\) is invalid: expected \(12,\) "
                       r"or \(n, 12\) 'markov' observations"):
        model.q_values(np.zeros(5))
    with pytest.raises(ValueError, match=r"info = None is invalid with the features obs"):
        model.act(np.zeros(5, np.float32))


@pytest.mark.parametrize("index", [0, 1])
@pytest.mark.parametrize("value", ["pixels", None, 1])
def test_bad_observation_is_rejected_naming_the_parameter(env, index, value):
    learner = learners("features")[index].set_params(observation=value)
    with pytest.raises(ValueError, match=f"observation = {value!r} is invalid: expected one of "
                       r"\['features', 'markov'\]"):
        learner.fit(env)


def test_a_markov_learner_needs_the_world_it_was_fitted_on(env):
    model = learners("markov")[0].fit(env)
    with pytest.raises(ValueError, match=r"info cell = 7, hops = 0 is invalid: expected a "
                       r"cell in 0..5"):
        model.act(np.zeros(5, np.float32), {"cell": 7, "hops": 0})


def test_dqn_file_rejects_an_encoding_that_does_not_fit_its_network(env, tmp_path):
    model = learners("markov")[1].fit(env)
    path = model.save(tmp_path / "m.pt")
    payload = torch.load(path, weights_only=True)
    for changes, message in [({"n_cells": 7}, r"field 'state_dict\[0.weight\]' has shape "
                               r"\(30, 12\), expected \(30, 13\)"),
                              ({"hop_limit": 0}, r"field 'hop_limit' = 0 is invalid"),
                              ({"n_cells": "six"}, r"field 'n_cells' = 'six' is invalid")]:
        crafted = {**payload, **changes}
        crafted["sha256"] = digest(_as_arrays(FileCheck(path, "DQN"), crafted))
        torch.save(crafted, path)
        with pytest.raises(ValueError, match=f"is not a valid DQN file: {message}"):
            DQN.load(path)


def test_qlearning_file_rejects_an_encoding_that_does_not_fit_its_observations(env, tmp_path):
    model = learners("markov")[0].fit(env)
    path = model.save(tmp_path / "m.npz")
    with np.load(path, allow_pickle=False) as data:
        fields = {name: data[name] for name in data.files if name != "sha256"}
    for changes, message in [({"n_cells": np.array(7)}, r"field 'basis_observations' has "
                               r"shape \(144, 12\), expected \(n, 13\)"),
                              ({"hop_limit": np.array(-1)}, r"field 'hop_limit' = -1 is "
                               "invalid")]:
        crafted = {**fields, **changes}
        np.savez(path, **{**crafted, "sha256": np.array(digest(crafted))})
        with pytest.raises(ValueError, match=f"is not a valid QLearningLFA file: {message}"):
            QLearningLFA.load(path)
