"""The textbook Algorithm 2 against the engine: ``QLearningLFA.fit_runs`` at R = 1 with the
textbook's settings flies the textbook's path over the first 1,000 steps and ends with its
theta, on the same seed, on a small world and on the paper's.

The one-hot basis agrees bit for bit. The raw basis agrees bit for bit on a world whose
features are float32 numbers; on the others theta agrees to float32 precision only: the
textbook reads the observations the environment emits (float32, its observation space),
the engine its float64 feature table."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

from uavirl_edu import DEFAULT_EXPERT_WEIGHTS, SimConfig, UAVEnv
from uavirl_edu.learners import QLearningLFA
from uavirl_edu.textbook import algorithm_2
from uavirl_edu.textbook.algorithm_2 import (exploration_draws, one_hot_basis, q_learning_lfa,
                                             raw_basis, td_update)

STEPS = 1_000
"""The steps over which the paths must agree."""


class FlightRecorder(gym.Wrapper):
    """Records the cell and the power index of every state the textbook's steps reach."""

    def __init__(self, env: UAVEnv) -> None:
        super().__init__(env)
        self.cells: list[int] = []
        self.powers: list[int] = []

    def step(self, action):
        out = self.env.step(action)
        self.cells.append(out[4]["cell"])
        self.powers.append(out[4]["power_index"])
        return out


def small_world() -> UAVEnv:
    """The 2x3 world of tests/learners/conftest.py."""
    return UAVEnv(SimConfig(n_rows=2, n_cols=3, hop_limit=3, ue_layout="random", n_ues=12,
                            ue_seed=9, source_cell=0, destination_cell=5),
                  weights=np.array([-0.5, -0.5, 1.0, 0.0, -1.0]))


def float32_world(env: UAVEnv) -> UAVEnv:
    """``env`` with its feature table rounded to float32, so that the observations the
    environment emits and the table the engine reads hold the same numbers."""
    env.features = dataclasses.replace(
        env.features, values=env.features.values.astype(np.float32).astype(np.float64))
    env.tables = dataclasses.replace(env.tables, features=env.features)
    env.set_weights(env.weights)
    return env


WORLDS = {"small": (small_world, 500), "default":
          (lambda: UAVEnv(weights=DEFAULT_EXPERT_WEIGHTS), 300)}
"""name -> (the world, episodes: enough for more than 1,000 steps)."""


def both(env: UAVEnv, basis: str, seed: int, n_episodes: int, alpha: float):
    """The textbook's run (with its recorded path) and the engine's, same settings and seed."""
    recorder = FlightRecorder(env)
    book = q_learning_lfa(recorder, seed, n_episodes, alpha=alpha,
                          feature_map=raw_basis if basis == "raw" else one_hot_basis(env))
    (engine,) = QLearningLFA(n_episodes=n_episodes, learning_rate=alpha, l2=0.0,
                             epsilon_min=0.1, max_episode_steps="hop_limit",
                             truncation="bootstrap", basis=basis, eval_every=None
                             ).fit_runs(env, env.weights[None], [seed])
    return recorder, book, engine


def assert_same_path(recorder: FlightRecorder, engine: QLearningLFA) -> None:
    """The first :data:`STEPS` states reached: the engine's recorded episodes, their start
    states left out, against the textbook's."""
    reached = engine.episode_cells_[:, 1:] >= 0
    cells = engine.episode_cells_[:, 1:][reached]
    powers = engine.episode_powers_[:, 1:][reached]
    assert len(recorder.cells) > STEPS and len(cells) == len(recorder.cells)
    np.testing.assert_array_equal(cells[:STEPS], recorder.cells[:STEPS])
    np.testing.assert_array_equal(powers[:STEPS], recorder.powers[:STEPS])


@pytest.mark.parametrize("world", list(WORLDS))
@pytest.mark.parametrize("seed", [0, 3])
def test_one_hot_engine_equals_the_textbook_bit_for_bit(world, seed):
    make, n_episodes = WORLDS[world]
    recorder, book, engine = both(make(), "onehot", seed, n_episodes, alpha=0.5)
    assert_same_path(recorder, engine)
    np.testing.assert_array_equal(book.theta, engine.theta_)
    np.testing.assert_array_equal(book.returns, engine.episode_returns_)


@pytest.mark.parametrize("world", list(WORLDS))
@pytest.mark.parametrize("alpha", [0.001, 0.01])
def test_raw_engine_equals_the_textbook_on_float32_features(world, alpha):
    make, n_episodes = WORLDS[world]
    recorder, book, engine = both(float32_world(make()), "raw", 1, n_episodes, alpha)
    assert_same_path(recorder, engine)
    np.testing.assert_array_equal(book.theta, engine.theta_)


@pytest.mark.parametrize("world", list(WORLDS))
def test_raw_engine_equals_the_textbook_to_float32_precision(world):
    make, n_episodes = WORLDS[world]
    recorder, book, engine = both(make(), "raw", 2, n_episodes, alpha=0.01)
    assert_same_path(recorder, engine)
    np.testing.assert_allclose(book.theta, engine.theta_, rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(book.returns, engine.episode_returns_, rtol=1e-12)


def test_exploration_draws_come_in_blocks_of_uniforms_then_actions():
    pairs = exploration_draws(np.random.default_rng(4), 36)
    first = [next(pairs) for _ in range(algorithm_2.BLOCK + 1)]
    rng = np.random.default_rng(4)
    uniforms, actions = rng.random(algorithm_2.BLOCK), rng.integers(36, size=algorithm_2.BLOCK)
    assert first[:3] == list(zip(uniforms[:3].tolist(), actions[:3].tolist()))
    assert first[-1][0] == rng.random(algorithm_2.BLOCK)[0]


def test_td_update_bootstraps_except_at_the_destination_and_moves_one_row():
    theta = np.random.default_rng(0).normal(size=(36, 6))
    x_s, x_next = np.r_[1.0, np.full(5, 0.5)], np.r_[1.0, np.full(5, 0.25)]
    for terminated in (False, True):
        after = theta.copy()
        td_update(after, x_s, 7, 0.3, x_next, terminated, gamma=0.9, alpha=0.1)
        target = 0.3 + (0.0 if terminated else 0.9 * (theta @ x_next).max())
        expected = theta[7] + 0.1 * (target - theta[7] @ x_s) * x_s
        np.testing.assert_allclose(after[7], expected, rtol=1e-12)
        np.testing.assert_array_equal(np.delete(after, 7, axis=0), np.delete(theta, 7, axis=0))


def test_one_hot_basis_marks_the_observation_seen():
    env = small_world()
    x = one_hot_basis(env)
    obs, _ = env.reset()
    first = x(obs)
    n_distinct = len(np.unique(env.features.values.reshape(-1, 5).astype(np.float32), axis=0))
    assert first.shape == (n_distinct,) and first.sum() == 1.0
    obs, *_ = env.step(5)
    assert x(obs).argmax() != first.argmax()


@pytest.mark.parametrize("name, value, message", [
    ("n_episodes", 0, r"n_episodes = 0 is invalid: expected an integer >= 1"),
    ("n_episodes", 2.0, r"n_episodes = 2.0 is invalid: expected an integer >= 1"),
    ("alpha", "fast", r"alpha = .fast. is invalid: expected a number > 0"),
    ("gamma", 1.5, r"gamma = 1.5 is invalid: expected a number in \[0, 1\]"),
    ("alpha", 0.0, r"alpha = 0.0 is invalid: expected a number > 0"),
    ("epsilon_min", -0.1, r"epsilon_min = -0.1 is invalid"),
])
def test_bad_parameters_are_named(name, value, message):
    kwargs = {"n_episodes": 1, name: value}
    with pytest.raises(ValueError, match=message):
        q_learning_lfa(small_world(), 0, **kwargs)
