"""QLearningLFA (Algorithm 2): the epsilon schedule, the flat MDP against env.step, the update
rule against a plain env-driven re-implementation, the optimal policy of a tiny grid, seeds,
and files."""

import itertools

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.exceptions import NotFittedError

from uavirl_edu import SimConfig, UAVEnv, rollout
from uavirl_edu.irl import feature_expectation
from uavirl_edu.learners import QLearningLFA
from uavirl_edu.learners.flat_mdp import FlatMDP
from uavirl_edu.learners.qlearning_lfa import epsilon_schedule

W = np.array([-0.5, -0.2, 1.0, 0.3, 0.0])  # shortest path at full power is optimal


@pytest.fixture(scope="module")
def env():
    return UAVEnv()


@pytest.fixture(scope="module")
def tiny():
    """Six cells, destination two moves from the source, four hops."""
    return UAVEnv(SimConfig(n_rows=2, n_cols=3, destination_cell=5, hop_limit=4,
                            ue_layout="random", n_ues=10))


def algorithm_2_epsilons(n_episodes, floor=0.1):
    """The epsilon updates of Algorithm 2, literally."""
    epsilon, used = 1.0, []
    for episode in range(n_episodes):
        used.append(epsilon)
        if epsilon > floor and episode > n_episodes / 10:
            epsilon -= 1 / n_episodes
    return np.array(used)


@pytest.mark.parametrize("n", [1, 7, 10, 15, 100, 1234, 10_000])
def test_epsilon_schedule_is_algorithm_2(n):
    schedule = epsilon_schedule(n)
    literal = algorithm_2_epsilons(n)
    np.testing.assert_allclose(schedule, np.maximum(literal, 0.1), atol=1e-9)
    assert schedule[: n // 10 + 2].tolist() == [1.0] * min(n, n // 10 + 2)


def test_epsilon_schedule_floor():
    assert epsilon_schedule(10_000)[-1] == pytest.approx(0.1002)
    short = epsilon_schedule(100, epsilon_min=0.5)
    assert short.min() == 0.5 and short[0] == 1.0


def test_epsilon_schedule_rejects_bad_input():
    with pytest.raises(ValueError, match="n_episodes = 0 is invalid"):
        epsilon_schedule(0)
    with pytest.raises(ValueError, match="epsilon_min = 1.5 is invalid"):
        epsilon_schedule(10, 1.5)


def test_flat_mdp_steps_like_the_environment(env):
    mdp = FlatMDP.from_env(env, W)
    rng = np.random.default_rng(0)
    env.set_weights(W)
    for _ in range(30):
        obs, _ = env.reset()
        s, done = mdp.start, False
        np.testing.assert_allclose(mdp.phi[s], obs, atol=1e-6)
        while not done:
            a = int(rng.integers(env.action_space.n))
            obs, r, terminated, truncated, info = env.step(a)
            s = mdp.next_state[s, a]
            done = terminated or truncated
            np.testing.assert_allclose(mdp.phi[s], obs, atol=1e-6)
            assert mdp.reward[s] == pytest.approx(r)
            assert (mdp.done[s], mdp.at_destination[s]) == (done, terminated)
    env.set_weights(None)


def reference_fit(env, w, n_episodes, alpha, gamma, seed):
    """Algorithm 2 written plainly on env.step, with the same random draws."""
    rng = np.random.default_rng(seed)
    hop_limit, n_actions = env.config.hop_limit, env.action_space.n
    explore, random_action = rng.random((n_episodes, hop_limit)), rng.integers(
        n_actions, size=(n_episodes, hop_limit))
    theta = np.zeros((n_actions, 6))
    env.set_weights(w)
    for episode, epsilon in enumerate(epsilon_schedule(n_episodes)):
        obs, _ = env.reset()
        for step in range(hop_limit):
            x = np.r_[1.0, obs.astype(float)]
            a = (int(random_action[episode, step]) if explore[episode, step] < epsilon
                 else int(np.argmax(theta @ x)))
            obs, r, terminated, truncated, _ = env.step(a)
            x_next = np.r_[1.0, obs.astype(float)]
            target = r if terminated else r + gamma * np.max(theta @ x_next)
            theta[a] += alpha * (target - theta[a] @ x) * x
            if terminated or truncated:
                break
    env.set_weights(None)
    return theta


def test_update_rule_matches_a_plain_implementation(env):
    model = QLearningLFA(n_episodes=300, alpha=0.05, gamma=0.9, random_state=3).fit(env, W)
    theta = reference_fit(env, W, 300, 0.05, 0.9, 3)
    np.testing.assert_allclose(model.theta_, theta, rtol=1e-5, atol=1e-6)  # float32 obs
    assert model.theta_.shape == (36, 6) and model.episode_returns_.shape == (300,)


@pytest.fixture(scope="module")
def tiny_best(tiny):
    """Brute force on a smaller action set: the reward ignores interference, so only the
    highest power can be optimal and the 6 moves at that power are all that matter."""
    mdp = FlatMDP.from_env(tiny, W)
    high = [a for a in range(mdp.n_actions) if tiny.tables.power_of_action[a] == 5]
    best = -np.inf
    for actions in itertools.product(high, repeat=tiny.config.hop_limit):
        s, total = mdp.start, 0.0
        for t, a in enumerate(actions):
            s = mdp.next_state[s, a]
            total += 0.99 ** t * mdp.reward[s]
            if mdp.done[s]:
                break
        best = max(best, total)
    return best


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_finds_the_optimal_policy_of_a_tiny_grid(tiny, tiny_best, seed):
    model = QLearningLFA(n_episodes=2000, alpha=0.05, random_state=seed).fit(tiny, W)
    traj = rollout(tiny, model)
    assert traj.terminal and len(traj) == tiny.world.hop_distance_to_destination[0]
    assert feature_expectation([traj]) @ W == pytest.approx(tiny_best)


def test_same_seed_same_weights(env):
    a = QLearningLFA(n_episodes=200, random_state=5).fit(env, W)
    b = clone(a).fit(env, W)
    c = QLearningLFA(n_episodes=200, random_state=6).fit(env, W)
    np.testing.assert_array_equal(a.theta_, b.theta_)
    np.testing.assert_array_equal(a.episode_returns_, b.episode_returns_)
    assert not np.array_equal(a.theta_, c.theta_)


def test_fit_uses_env_weights_when_none(env):
    env.set_weights(W)
    try:
        model = QLearningLFA(n_episodes=50, random_state=0).fit(env)
    finally:
        env.set_weights(None)
    np.testing.assert_array_equal(model.weights_, W)
    np.testing.assert_array_equal(
        model.theta_, QLearningLFA(n_episodes=50, random_state=0).fit(env, W).theta_)


def test_fit_rejects_bad_input(env):
    with pytest.raises(ValueError, match="weights = None is invalid when env.weights is None"):
        QLearningLFA(n_episodes=5).fit(env)
    with pytest.raises(ValueError, match=r"weights = \[1, 2\] is invalid"):
        QLearningLFA(n_episodes=5).fit(env, [1, 2])
    for params, message in [(dict(gamma=1.5), "gamma = 1.5 is invalid"),
                            (dict(alpha=0), "alpha = 0 is invalid"),
                            (dict(n_episodes=2.5), "n_episodes = 2.5 is invalid"),
                            (dict(epsilon_min=-1), "epsilon_min = -1 is invalid")]:
        with pytest.raises(ValueError, match=message):
            QLearningLFA(**params).fit(env, W)


def test_greedy_act_and_q_values(env):
    model = QLearningLFA(n_episodes=100, random_state=0).fit(env, W)
    obs, info = env.reset()
    q = model.q_values(obs)
    np.testing.assert_allclose(q, model.theta_ @ np.r_[1.0, obs])
    assert model.act(obs, info) == int(np.argmax(q))
    assert model.q_values(np.stack([obs, obs])).shape == (2, 36)
    with pytest.raises(ValueError, match=r"obs of shape \(4,\) is invalid"):
        model.q_values(np.zeros(4))
    with pytest.raises(NotFittedError):
        QLearningLFA().act(obs, info)


def test_save_load_round_trip(env, tmp_path):
    model = QLearningLFA(n_episodes=80, alpha=0.01, random_state=4).fit(env, W)
    path = tmp_path / "q.npz"
    model.save(path)
    assert [p.name for p in tmp_path.iterdir()] == ["q.npz"]  # no temp file left behind
    loaded = QLearningLFA.load(path)
    assert loaded.get_params() == model.get_params()
    np.testing.assert_array_equal(loaded.theta_, model.theta_)
    np.testing.assert_array_equal(loaded.episode_returns_, model.episode_returns_)
    np.testing.assert_array_equal(loaded.weights_, model.weights_)
    assert rollout(env, loaded).cells == rollout(env, model).cells


def test_save_needs_fit(tmp_path):
    with pytest.raises(NotFittedError):
        QLearningLFA().save(tmp_path / "q.npz")


def test_load_rejects_bad_files(env, tmp_path):
    model = QLearningLFA(n_episodes=20, random_state=0).fit(env, W)
    good = tmp_path / "good.npz"
    model.save(good)
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(good.read_bytes()[:100])
    garbage = tmp_path / "garbage.npz"
    garbage.write_bytes(b"not a numpy file at all")
    other = tmp_path / "other.npz"
    np.savez(other, theta=np.zeros((36, 6)))
    wrong_version = tmp_path / "v99.npz"
    with np.load(good) as data:
        fields = dict(data)
    np.savez(wrong_version, **{**fields, "version": np.array(99)})
    wrong_kind = tmp_path / "dqn.npz"
    np.savez(wrong_kind, **{**fields, "format": np.array("uavirl_edu.DQN")})
    bad_shape = tmp_path / "shape.npz"
    np.savez(bad_shape, **{**fields, "theta": np.zeros((36, 3))})
    for path, message in [(truncated, "truncated.npz' is not a valid QLearningLFA file"),
                          (garbage, "garbage.npz' is not a valid QLearningLFA file"),
                          (other, "other.npz' is not a valid QLearningLFA file"),
                          (wrong_version, "format version 99, expected 1"),
                          (wrong_kind, "holds 'uavirl_edu.DQN'"),
                          (bad_shape, r"theta has shape \(36, 3\)")]:
        with pytest.raises(ValueError, match=message):
            QLearningLFA.load(path)
    with pytest.raises(FileNotFoundError):
        QLearningLFA.load(tmp_path / "missing.npz")


def test_recorded_episodes_add_up_to_the_returns(env):
    model = QLearningLFA(n_episodes=120, random_state=2).fit(env, W)
    cells, powers = model.episode_cells_, model.episode_powers_
    assert cells.shape == powers.shape == (120, env.config.hop_limit + 1)
    assert np.all(cells[:, 0] == env.config.source_cell) and np.all(powers[:, 0] == 0)
    reward = env.features.values @ W  # [cell, hops, power]
    for episode in range(120):
        steps = np.flatnonzero(cells[episode] >= 0)[1:]
        total = reward[cells[episode, steps], steps, powers[episode, steps]].sum()
        assert total == pytest.approx(model.episode_returns_[episode])
        last = cells[episode, steps[-1]]
        assert last == env.config.destination_cell or steps[-1] == env.config.hop_limit
