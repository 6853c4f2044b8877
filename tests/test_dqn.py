"""DQN (section 3.3, Algorithm 3): learning, determinism, the target network, files."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import torch
from sklearn.base import clone

from uavirl_edu import SimConfig, UAVEnv, rollout
from uavirl_edu.learners import DQN
from uavirl_edu.learners.dqn import QNetwork, ReplayBuffer, numpy_q_values
from uavirl_edu.learners.qlearning_lfa import epsilon_schedule

TINY = SimConfig(n_rows=2, n_cols=3, hop_limit=3, ue_layout="random", n_ues=12, ue_seed=9,
                 source_cell=0, destination_cell=5)
"""A 2x3 world whose features tell every cell apart (distinct neighbour-UE counts)."""
W_TINY = np.array([-0.5, -0.5, 1.0, 0.0, -1.0])
"""Success pays, interference costs: the optimum beats every other first move by > 0.16."""


@pytest.fixture(scope="module")
def tiny_env() -> UAVEnv:
    return UAVEnv(TINY, weights=W_TINY)


def discounted_return(traj, w, gamma=0.99) -> float:
    return float(sum(gamma ** t * (w @ phi) for t, phi in enumerate(traj.obs[1:])))


def brute_force_optimum(env: UAVEnv, w, gamma=0.99) -> float:
    """The best discounted return over all 36^hop_limit action sequences from the source
    (an episode ends at the destination, so shorter episodes are prefixes of these)."""
    t = env.tables
    reward = t.features.values @ w
    seqs = np.array(list(itertools.product(range(t.n_actions), repeat=t.hop_limit)))
    cell = np.full(len(seqs), t.source_cell)
    alive = np.ones(len(seqs), dtype=bool)
    total = np.zeros(len(seqs))
    for h in range(1, t.hop_limit + 1):
        a = seqs[:, h - 1]
        cell = np.where(alive, t.next_cell[cell, a], cell)
        total += np.where(alive, gamma ** (h - 1) * reward[cell, h, t.power_of_action[a]], 0.0)
        alive &= cell != t.destination_cell
    return float(total.max())


@pytest.fixture(scope="module")
def fitted(tiny_env) -> DQN:
    return DQN(n_episodes=600, random_state=0).fit(tiny_env)


def test_learns_the_optimal_policy_of_a_tiny_grid(tiny_env, fitted):
    optimum = brute_force_optimum(tiny_env, W_TINY)
    for model in (fitted, DQN(n_episodes=600, random_state=1).fit(tiny_env)):
        traj = rollout(tiny_env, model)
        assert traj.terminal
        assert discounted_return(traj, W_TINY) == pytest.approx(optimum, abs=1e-6)


def test_learns_with_a_target_network(tiny_env):
    optimum = brute_force_optimum(tiny_env, W_TINY)
    traj = rollout(tiny_env, DQN(n_episodes=600, target_update=20, random_state=0)
                   .fit(tiny_env))
    assert discounted_return(traj, W_TINY) == pytest.approx(optimum, abs=1e-6)


def test_same_seed_same_weights_bit_for_bit(tiny_env, fitted):
    again = DQN(n_episodes=600, random_state=0).fit(tiny_env)
    for a, b in zip(fitted.q_network_.state_dict().values(),
                    again.q_network_.state_dict().values()):
        assert torch.equal(a, b)
    assert np.array_equal(fitted.episode_returns_, again.episode_returns_)
    other = DQN(n_episodes=600, random_state=1).fit(tiny_env)
    assert not torch.equal(fitted.q_network_.theta, other.q_network_.theta)


def test_generator_random_state_is_reproducible(tiny_env):
    a = DQN(n_episodes=50, random_state=np.random.default_rng(3)).fit(tiny_env)
    b = DQN(n_episodes=50, random_state=np.random.default_rng(3)).fit(tiny_env)
    assert torch.equal(a.q_network_.theta, b.q_network_.theta)


def test_target_update_one_equals_no_target_network(tiny_env):
    """Synced after every step, the target network holds the weights the online network
    bootstraps from anyway; a longer period changes the result."""
    off = DQN(n_episodes=80, random_state=4).fit(tiny_env)
    every_step = DQN(n_episodes=80, target_update=1, random_state=4).fit(tiny_env)
    zero = DQN(n_episodes=80, target_update=0, random_state=4).fit(tiny_env)
    slow = DQN(n_episodes=80, target_update=25, random_state=4).fit(tiny_env)
    assert torch.equal(off.q_network_.theta, every_step.q_network_.theta)
    assert torch.equal(off.q_network_.theta, zero.q_network_.theta)
    assert not torch.equal(off.q_network_.theta, slow.q_network_.theta)


def test_truncation_decides_the_target_at_the_hop_limit():
    """With one hop per episode every target is R when the hop limit ends the episode
    ("terminal", as with gamma = 0), but bootstraps short of the destination ("bootstrap")."""
    env = UAVEnv(TINY.replace(hop_limit=1), weights=W_TINY)
    myopic = DQN(n_episodes=60, gamma=0.0, random_state=2).fit(env)
    terminal = DQN(n_episodes=60, truncation="terminal", random_state=2).fit(env)
    bootstrap = DQN(n_episodes=60, truncation="bootstrap", random_state=2).fit(env)
    assert torch.equal(terminal.q_network_.theta, myopic.q_network_.theta)
    assert not torch.equal(bootstrap.q_network_.theta, myopic.q_network_.theta)


def test_fit_restores_torch_threads(tiny_env):
    before = torch.get_num_threads()
    DQN(n_episodes=5, random_state=0).fit(tiny_env)
    assert torch.get_num_threads() == before


def test_training_record_matches_the_episodes(tiny_env, fitted):
    """episode_returns_ is the reward summed over the states in episode_cells_/powers_, and
    Adam steps once per step from episode NUM_EPS/10 on."""
    values = tiny_env.features.values @ W_TINY
    for e in range(fitted.n_episodes):
        cells, powers = fitted.episode_cells_[e], fitted.episode_powers_[e]
        n = int((cells >= 0).sum()) - 1
        hops = np.arange(1, n + 1)
        assert fitted.episode_returns_[e] == pytest.approx(
            values[cells[1:n + 1], hops, powers[1:n + 1]].sum())
    steps = (fitted.episode_cells_[:, 1:] >= 0).sum(axis=1)
    warmup = fitted.n_episodes // 10
    assert fitted.n_gradient_steps_ == steps[warmup:].sum()
    assert np.isnan(fitted.episode_losses_[:warmup]).all()
    assert np.isfinite(fitted.episode_losses_[warmup:]).all()


def test_returns_rise_as_epsilon_falls(fitted):
    """Fig. 7: the accumulated reward per episode rises as exploration gives way to the
    learned policy (epsilon from 1 down towards 0.1, the Q-learning schedule)."""
    eps = epsilon_schedule(fitted.n_episodes)
    assert eps[0] == 1.0 and eps[-1] < 0.2
    assert fitted.episode_returns_[-60:].mean() > fitted.episode_returns_[:60].mean() + 0.3


def test_hand_written_backward_equals_autograd():
    net = QNetwork(5, (30, 30), 36, torch.Generator().manual_seed(0))
    gen = torch.Generator().manual_seed(1)
    obs = torch.rand(24, 5, generator=gen)
    actions = torch.randint(36, (24,), generator=gen)
    targets = torch.rand(24, generator=gen)
    loss = net.mse_backward(obs, actions, targets)
    manual = net.theta.grad.clone()
    for p in net.parameters():
        p.grad = None
    q = net(obs).gather(1, actions[:, None]).squeeze(1)
    reference = torch.nn.functional.mse_loss(q, targets)
    reference.backward()
    reference = reference.detach()
    auto = torch.cat([p.grad.reshape(-1) for p in net.parameters()])
    assert loss == pytest.approx(reference.item(), rel=1e-6)
    torch.testing.assert_close(manual, auto, rtol=1e-5, atol=1e-7)


def test_numpy_forward_equals_torch_forward():
    net = QNetwork(5, (30, 30), 36, torch.Generator().manual_seed(2))
    obs = torch.rand(7, 5, generator=torch.Generator().manual_seed(3))
    with torch.no_grad():
        expected = net(obs).numpy()
    np.testing.assert_allclose(numpy_q_values(net.numpy_params(), obs.numpy()), expected,
                               rtol=1e-5, atol=1e-6)


def test_network_shape_and_seeded_init():
    net = QNetwork(5, (30, 30), 36, torch.Generator().manual_seed(0))
    assert [tuple(p.shape) for p in net.parameters()] == [
        (30, 5), (30,), (30, 30), (30,), (36, 30), (36,)]
    assert isinstance(net[1], torch.nn.ReLU) and isinstance(net[-1], torch.nn.Linear)
    first = net[0].weight.detach()
    assert first.abs().max() <= 1 / np.sqrt(5)
    same = QNetwork(5, (30, 30), 36, torch.Generator().manual_seed(0))
    assert torch.equal(net.theta, same.theta)


def test_replay_buffer_ring_and_distinct_samples():
    buf = ReplayBuffer(capacity=4, n_features=2)
    for i in range(6):
        buf.add(np.array([i, i]), i, float(i), np.array([i + 1, i + 1]), i % 2 == 1)
    assert len(buf) == 4
    assert sorted(buf.rows[:, 2].tolist()) == [2, 3, 4, 5]  # the two oldest overwritten
    obs, actions, rewards, next_obs, dones = buf.sample(4, np.random.default_rng(0))
    assert sorted(actions.tolist()) == [2, 3, 4, 5]  # without replacement
    assert actions.dtype == np.int64
    np.testing.assert_array_equal(obs[:, 0], actions)
    np.testing.assert_array_equal(next_obs[:, 0], actions + 1)
    np.testing.assert_array_equal(rewards, actions)
    np.testing.assert_array_equal(dones, actions % 2)
    assert buf.sample(24, np.random.default_rng(0))[0].shape == (4, 2)


def test_clone_keeps_params(fitted):
    copy = clone(fitted)
    assert copy.get_params() == fitted.get_params()
    assert not hasattr(copy, "q_network_")


def test_act_reads_obs_and_greedy(fitted, tiny_env):
    obs, info = tiny_env.reset()
    assert fitted.act(obs, info) == int(np.argmax(fitted.q_values(obs)))
    assert fitted.q_values(np.stack([obs, obs])).shape == (2, 36)


def test_unfitted_act_raises():
    with pytest.raises(RuntimeError, match="not fitted"):
        DQN().act(np.zeros(5, dtype=np.float32), {})


def test_weights_default_to_env_weights(tiny_env):
    a = DQN(n_episodes=20, random_state=0).fit(tiny_env)
    b = DQN(n_episodes=20, random_state=0).fit(UAVEnv(TINY), weights=W_TINY)
    assert torch.equal(a.q_network_.theta, b.q_network_.theta)
    np.testing.assert_array_equal(a.reward_weights_, W_TINY)
    with pytest.raises(ValueError, match="weights = None"):
        DQN(n_episodes=5).fit(UAVEnv(TINY))


@pytest.mark.parametrize("param, value, message", [
    ("n_episodes", 0, "n_episodes = 0 is invalid"),
    ("gamma", 1.5, "gamma = 1.5 is invalid"),
    ("learning_rate", -1.0, "learning_rate = -1.0 is invalid"),
    ("batch_size", 0, "batch_size = 0 is invalid"),
    ("buffer_size", 2.5, "buffer_size = 2.5 is invalid"),
    ("hidden_sizes", (30, 0), r"hidden_sizes = \(30, 0\) is invalid"),
    ("hidden_sizes", [30, 30], r"hidden_sizes = \[30, 30\] is invalid"),
    ("epsilon_min", 2.0, "epsilon_min = 2.0 is invalid"),
    ("target_update", -3, "target_update = -3 is invalid"),
    ("truncation", "cut", "truncation = 'cut' is invalid"),
])
def test_bad_params_raise(tiny_env, param, value, message):
    with pytest.raises(ValueError, match=message):
        DQN(**{"n_episodes": 5, param: value}).fit(tiny_env)


# -- files -----------------------------------------------------------------------------------
def test_save_load_round_trip(fitted, tmp_path, tiny_env):
    path = fitted.save(tmp_path / "dqn.pt")
    loaded = DQN.load(path)
    assert loaded.get_params() == fitted.get_params()
    for a, b in zip(fitted.q_network_.state_dict().values(),
                    loaded.q_network_.state_dict().values()):
        assert torch.equal(a, b)
    np.testing.assert_array_equal(loaded.episode_returns_, fitted.episode_returns_)
    np.testing.assert_array_equal(loaded.episode_losses_, fitted.episode_losses_)
    np.testing.assert_array_equal(loaded.reward_weights_, fitted.reward_weights_)
    assert loaded.n_gradient_steps_ == fitted.n_gradient_steps_
    assert rollout(tiny_env, loaded).acts.tolist() == rollout(tiny_env, fitted).acts.tolist()
    assert [p.name for p in tmp_path.iterdir()] == ["dqn.pt"]  # no temp file left behind


def test_truncated_file_rejected(fitted, tmp_path):
    path = fitted.save(tmp_path / "dqn.pt")
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match="dqn.pt"):
        DQN.load(path)


def test_corrupted_bytes_rejected(fitted, tmp_path):
    path = fitted.save(tmp_path / "dqn.pt")
    data = bytearray(path.read_bytes())
    start = data.find(b"data/0") + 200  # inside the first tensor's bytes
    data[start:start + 16] = bytes(16)
    path.write_bytes(bytes(data))
    with pytest.raises(ValueError, match="dqn.pt"):
        DQN.load(path)


def test_edited_weights_rejected(fitted, tmp_path):
    path = fitted.save(tmp_path / "dqn.pt")
    payload = torch.load(path, weights_only=True)
    payload["state_dict"]["0.weight"][0, 0] += 1.0
    torch.save(payload, path)
    with pytest.raises(ValueError, match="dqn.pt.*checksum"):
        DQN.load(path)


def test_other_files_rejected(tmp_path):
    wrong = tmp_path / "wrong.pt"
    torch.save({"format": "something else"}, wrong)
    with pytest.raises(ValueError, match="wrong.pt.*not a DQN file"):
        DQN.load(wrong)
    pickled = tmp_path / "pickled.pt"
    torch.save({"format": "uavirl_edu.DQN", "obj": ReplayBuffer(1, 1)}, pickled)
    with pytest.raises(ValueError, match="pickled.pt.*not a readable DQN file"):
        DQN.load(pickled)  # weights_only refuses arbitrary objects
    with pytest.raises(FileNotFoundError):
        DQN.load(tmp_path / "missing.pt")


def test_version_checked(fitted, tmp_path):
    path = fitted.save(tmp_path / "dqn.pt")
    payload = torch.load(path, weights_only=True)
    payload["version"] = 99
    torch.save(payload, path)
    with pytest.raises(ValueError, match="dqn.pt.*version 99"):
        DQN.load(path)


def test_save_unfitted_raises(tmp_path):
    with pytest.raises(RuntimeError, match="not fitted"):
        DQN().save(tmp_path / "x.pt")


def test_generator_seed_is_saved_as_none(tiny_env, tmp_path):
    model = DQN(n_episodes=5, random_state=np.random.default_rng(0)).fit(tiny_env)
    loaded = DQN.load(model.save(tmp_path / "g.pt"))
    assert loaded.random_state is None
    assert torch.equal(loaded.q_network_.theta, model.q_network_.theta)


def test_callback_reports_every_n_episodes_without_changing_the_training(tiny_env, fitted):
    calls = []
    model = DQN(n_episodes=600, random_state=0).fit(
        tiny_env, callback=lambda n, returns: calls.append((n, returns)), callback_every=250)
    assert [n for n, _ in calls] == [250, 500, 600]  # every 250 episodes and the last
    for n, returns in calls:
        np.testing.assert_array_equal(returns, model.episode_returns_[:n])
    for a, b in zip(fitted.q_network_.state_dict().values(),  # `fitted` had no callback
                    model.q_network_.state_dict().values()):
        assert torch.equal(a, b)
    assert np.array_equal(fitted.episode_losses_, model.episode_losses_, equal_nan=True)


@pytest.mark.parametrize("every", [0, 1.0, False])
def test_bad_callback_every_raises(tiny_env, every):
    with pytest.raises(ValueError, match=r"callback_every = .* is invalid: expected an integer"):
        DQN(n_episodes=5).fit(tiny_env, callback=print, callback_every=every)
