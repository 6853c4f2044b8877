"""DQN (section 3.3, Algorithm 3): learning, determinism, the target network, files."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import torch
from sklearn.base import clone
from sklearn.exceptions import NotFittedError

from uavirl_edu import SimConfig, UAVEnv, rollout
from uavirl_edu.learners import DQN
from uavirl_edu._internal.loading import FileCheck, digest
from uavirl_edu.learners.dqn import PAPER_DQN, _as_arrays
from uavirl_edu.learners.replay import ReplayMemory
from uavirl_edu.learners.networks import StackedQNetwork
from uavirl_edu.learners.exploration import exploration_rates
from uavirl_edu.learners.exploration import epsilon_schedule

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


QUICK = {"learning_starts": 100, "target_update": 10, "train_frequency": 2}
"""The tiny grid's episodes last at most 3 steps: train early and often."""


def flat(model: DQN) -> torch.Tensor:
    """Every parameter of a fitted DQN in one vector."""
    return torch.cat([p.detach().reshape(-1) for p in model.q_network_.parameters()])


@pytest.fixture(scope="module")
def fitted(tiny_env) -> DQN:
    return DQN(n_episodes=600, random_state=0, **QUICK).fit(tiny_env)


def test_learns_the_optimal_policy_of_a_tiny_grid(tiny_env, fitted):
    optimum = brute_force_optimum(tiny_env, W_TINY)
    for model in (fitted, DQN(n_episodes=600, random_state=1, **QUICK).fit(tiny_env)):
        traj = rollout(tiny_env, model)
        assert traj.terminal
        assert discounted_return(traj, W_TINY) == pytest.approx(optimum, abs=1e-6)


def test_paper_setting_learns_the_tiny_grid(tiny_env):
    """Algorithm 3 as written (no target network, MSE, a step per move) also finds it."""
    model = DQN.paper(n_episodes=600, random_state=0).fit(tiny_env)
    assert model.get_params()["loss"] == "mse" and model.target_update is None
    traj = rollout(tiny_env, model)
    assert discounted_return(traj, W_TINY) == pytest.approx(
        brute_force_optimum(tiny_env, W_TINY), abs=1e-6)


def test_paper_setting_is_table_2():
    model = DQN.paper()
    assert (model.learning_rate, model.batch_size, model.buffer_size, model.hidden_sizes,
            model.epsilon_min, model.gamma, model.n_episodes) == (
        1e-3, 24, 10_000, (30, 30), 0.1, 0.99, 10_000)
    assert model.exploration_fraction is None and model.train_frequency == 1
    assert DQN.paper(n_episodes=5).n_episodes == 5
    assert DQN(**PAPER_DQN).get_params() == DQN.paper().get_params()


def test_run_of_a_batch_equals_that_run_alone(tiny_env):
    """fit_runs trains each run from its own seed and weights: run r of the batch is run r
    trained alone, bit for bit, and the batch of one is fit."""
    w = np.array([W_TINY, [0.3, -0.2, 0.8, 0.1, -0.4], -W_TINY])
    learner = DQN(n_episodes=120, **QUICK)
    batch = learner.fit_runs(tiny_env, w, [5, 6, 7])
    for run, seed in enumerate([5, 6, 7]):
        alone = clone(learner).set_params(random_state=seed).fit(tiny_env, w[run])
        assert torch.equal(flat(batch[run]), flat(alone))  # bit for bit
        np.testing.assert_array_equal(batch[run].episode_returns_, alone.episode_returns_)
        np.testing.assert_array_equal(batch[run].episode_losses_, alone.episode_losses_)
        np.testing.assert_array_equal(batch[run].weights_, w[run])
        assert batch[run].random_state == seed
        assert batch[run].n_gradient_steps_ == alone.n_gradient_steps_
    assert not torch.equal(flat(batch[0]), flat(batch[1]))


def test_fit_runs_checks_its_arguments(tiny_env):
    with pytest.raises(ValueError, match=r"weights of shape \(2, 5\) is invalid with 1 "
                       "random_states"):
        DQN(n_episodes=5).fit_runs(tiny_env, np.stack([W_TINY, W_TINY]), [0])
    with pytest.raises(ValueError, match="weights"):
        DQN(n_episodes=5).fit_runs(tiny_env, np.zeros((2, 3)), [0, 1])


def test_same_seed_same_weights_bit_for_bit(tiny_env, fitted):
    again = DQN(n_episodes=600, random_state=0, **QUICK).fit(tiny_env)
    assert torch.equal(flat(fitted), flat(again))
    assert np.array_equal(fitted.episode_returns_, again.episode_returns_)
    other = DQN(n_episodes=600, random_state=1, **QUICK).fit(tiny_env)
    assert not torch.equal(flat(fitted), flat(other))


def test_generator_random_state_is_reproducible(tiny_env):
    a = DQN(n_episodes=50, random_state=np.random.default_rng(3), **QUICK).fit(tiny_env)
    b = DQN(n_episodes=50, random_state=np.random.default_rng(3), **QUICK).fit(tiny_env)
    assert torch.equal(flat(a), flat(b))


def test_target_update_one_equals_no_target_network(tiny_env):
    """Synced after every step, the target network holds the weights the online network
    bootstraps from anyway; a longer period changes the result."""
    common = dict(QUICK, n_episodes=80, random_state=4, eval_every=None)
    del common["target_update"]
    off = DQN(target_update=None, **common).fit(tiny_env)
    every_step = DQN(target_update=1, **common).fit(tiny_env)
    zero = DQN(target_update=0, **common).fit(tiny_env)
    slow = DQN(target_update=25, **common).fit(tiny_env)
    assert torch.equal(flat(off), flat(every_step))
    assert torch.equal(flat(off), flat(zero))
    assert not torch.equal(flat(off), flat(slow))


def test_double_q_changes_the_bootstrap(tiny_env):
    common = dict(n_episodes=80, random_state=4, eval_every=None, **QUICK)
    assert not torch.equal(flat(DQN(double_q=True, **common).fit(tiny_env)),
                           flat(DQN(double_q=False, **common).fit(tiny_env)))


def test_truncation_decides_the_target_at_the_hop_limit():
    """With one hop per episode every target is R when the hop limit ends the episode
    ("terminal", as with gamma = 0), but bootstraps short of the destination ("bootstrap")."""
    env = UAVEnv(TINY.replace(hop_limit=1), weights=W_TINY)
    common = dict(n_episodes=200, random_state=2, eval_every=None, **QUICK)
    myopic = DQN(gamma=0.0, **common).fit(env)
    terminal = DQN(truncation="terminal", **common).fit(env)
    bootstrap = DQN(truncation="bootstrap", **common).fit(env)
    assert torch.equal(flat(terminal), flat(myopic))
    assert not torch.equal(flat(bootstrap), flat(myopic))


def test_keeps_the_best_evaluated_network(tiny_env):
    """eval_every: the returned network's greedy flight earns the most of every flight
    evaluated; without it the network of the last episode is returned."""
    common = dict(n_episodes=300, random_state=3, **QUICK)
    last = DQN(eval_every=None, **common).fit(tiny_env)
    best = DQN(eval_every=10, **common).fit(tiny_env)
    assert last.best_episode_ == 299
    assert best.best_episode_ % 10 == 9
    assert (discounted_return(rollout(tiny_env, best), W_TINY)
            >= discounted_return(rollout(tiny_env, last), W_TINY) - 1e-6)


def test_fit_restores_torch_threads(tiny_env):
    before = torch.get_num_threads()
    DQN(n_episodes=5, random_state=0).fit(tiny_env)
    assert torch.get_num_threads() == before


def test_training_record_matches_the_episodes(tiny_env, fitted):
    """episode_returns_ is the reward summed over the states in episode_cells_/powers_, and
    Adam steps every train_frequency steps from learning_starts on."""
    values = tiny_env.features.values @ W_TINY
    for e in range(fitted.n_episodes):
        cells, powers = fitted.episode_cells_[e], fitted.episode_powers_[e]
        n = int((cells >= 0).sum()) - 1
        hops = np.arange(1, n + 1)
        assert fitted.episode_returns_[e] == pytest.approx(
            values[cells[1:n + 1], hops, powers[1:n + 1]].sum(), abs=1e-5)
    steps = int((fitted.episode_cells_[:, 1:] >= 0).sum())
    expected = sum(1 for t in range(steps) if t >= fitted.learning_starts
                   and (t + 1) % fitted.train_frequency == 0)
    assert fitted.n_gradient_steps_ == expected
    first = int(np.argmax(np.isfinite(fitted.episode_losses_)))
    assert np.isnan(fitted.episode_losses_[:first]).all() and first > 0


def test_exploration_schedules():
    paper = exploration_rates(1000, 0.1, None)
    np.testing.assert_array_equal(paper, epsilon_schedule(1000, 0.1))
    linear = exploration_rates(1000, 0.05, 0.5)
    assert linear[0] == 1.0 and linear[250] == pytest.approx(1 - 0.95 * 0.5)
    np.testing.assert_allclose(linear[500:], 0.05)
    assert (np.diff(linear) <= 0).all()


def test_returns_rise_as_epsilon_falls(fitted):
    """Fig. 8: the accumulated reward per episode rises as exploration gives way to the
    learned policy."""
    assert fitted.episode_returns_[-60:].mean() > fitted.episode_returns_[:60].mean() + 0.3


def test_stacked_network_equals_its_sequential_runs():
    gens = [torch.Generator().manual_seed(k) for k in range(3)]
    net = StackedQNetwork(5, (30, 30), 36, gens)
    assert [tuple(p.shape) for p in net.weights] == [(3, 5, 30), (3, 30, 30), (3, 30, 36)]
    assert net.weights[0].abs().max() <= 1 / np.sqrt(5)
    obs = torch.rand(3, 7, 5, generator=torch.Generator().manual_seed(9))
    with torch.no_grad():
        stacked = net(obs)
        for run in range(3):
            seq = net.sequential(run)
            assert isinstance(seq[1], torch.nn.ReLU) and isinstance(seq[-1], torch.nn.Linear)
            torch.testing.assert_close(seq(obs[run]), stacked[run], rtol=1e-5, atol=1e-6)
    same = StackedQNetwork(5, (30, 30), 36, [torch.Generator().manual_seed(1)])
    assert torch.equal(same.weights[0][0], net.weights[0][1])  # run 1's seed, run 1's init


def test_one_backward_gives_each_run_its_own_gradient():
    """The summed loss of the runs: each run's gradient is that of its own loss alone."""
    gens = [torch.Generator().manual_seed(k) for k in range(2)]
    net = StackedQNetwork(5, (4,), 3, gens)
    obs = torch.rand(2, 6, 5, generator=torch.Generator().manual_seed(1))
    target = torch.rand(2, 6, 3, generator=torch.Generator().manual_seed(2))
    ((net(obs) - target) ** 2).mean(dim=(1, 2)).sum().backward()
    both = net.weights[0].grad.clone()
    for run in range(2):
        seq = net.sequential(run).train()
        ((seq(obs[run]) - target[run]) ** 2).mean().backward()
        torch.testing.assert_close(seq[0].weight.grad.T, both[run])


def test_replay_memory_ring_and_sampling():
    """Transitions stored as state-action pairs; a minibatch looks up s', R(s') and done."""
    next_state = np.array([[1, 2], [2, 0], [0, 1], [3, 3]])  # 4 states, 2 actions
    reward = np.array([[0.0, 1.0, 2.0, 3.0], [0.0, 10.0, 20.0, 30.0]], dtype=np.float32)
    done = np.array([0.0, 0.0, 1.0, 1.0], dtype=np.float32)
    memory = ReplayMemory(2, 4, next_state, reward, done)
    for i in range(6):  # run 0 in state i % 4, run 1 in state (i + 1) % 4, action i % 2
        memory.add(np.array([i % 4, (i + 1) % 4]), np.array([i % 2, i % 2]))
    assert memory.n_added == 6
    u = np.array([[0.0, 0.26, 0.51, 0.99], [0.0, 0.26, 0.51, 0.99]])
    s, a, r, s_next, d = memory.sample(u)  # floor(u * 4) = rows 0, 1, 2, 3 of the ring
    assert s.shape == (2, 4) and s.dtype == np.int64 and r.dtype == np.float32
    np.testing.assert_array_equal(s[0], [0, 1, 2, 3])  # steps 4 and 5 overwrote rows 0 and 1
    np.testing.assert_array_equal(a[0], [0, 1, 0, 1])
    np.testing.assert_array_equal(s[1], [1, 2, 3, 0])
    np.testing.assert_array_equal(s_next, next_state[s, a])
    np.testing.assert_array_equal(r, np.take_along_axis(reward, s_next, axis=1))
    np.testing.assert_array_equal(d, done[s_next])


def test_clone_keeps_params(fitted):
    copy = clone(fitted)
    assert copy.get_params() == fitted.get_params()
    assert not hasattr(copy, "q_network_")


def test_act_reads_obs_and_greedy(fitted, tiny_env):
    obs, info = tiny_env.reset()
    assert fitted.act(obs, info) == int(np.argmax(fitted.q_values(obs)))
    assert fitted.q_values(np.stack([obs, obs])).shape == (2, 36)


@pytest.mark.parametrize("obs, message", [
    (np.zeros(3), r"obs of shape \(3,\) is invalid"),
    (np.full(5, np.nan), "finite features"),
])
def test_bad_obs_raises(fitted, obs, message):
    with pytest.raises(ValueError, match=message):
        fitted.act(obs)


def test_unfitted_act_raises():
    with pytest.raises(NotFittedError, match="not fitted"):
        DQN().act(np.zeros(5, dtype=np.float32), {})


def test_weights_default_to_env_weights(tiny_env):
    a = DQN(n_episodes=20, random_state=0).fit(tiny_env)
    b = DQN(n_episodes=20, random_state=0).fit(UAVEnv(TINY), weights=W_TINY)
    assert torch.equal(flat(a), flat(b))
    np.testing.assert_array_equal(a.weights_, W_TINY)
    with pytest.raises(ValueError, match="weights = None"):
        DQN(n_episodes=5).fit(UAVEnv(TINY))


@pytest.mark.parametrize("param, value, message", [
    ("n_episodes", 0, "n_episodes = 0 is invalid"),
    ("gamma", 1.5, "gamma = 1.5 is invalid"),
    ("learning_rate", -1.0, "learning_rate = -1.0 is invalid"),
    ("learning_rate", True, "learning_rate = True is invalid"),
    ("batch_size", 0, "batch_size = 0 is invalid"),
    ("buffer_size", 2.5, "buffer_size = 2.5 is invalid"),
    ("hidden_sizes", (30, 0), r"hidden_sizes = \(30, 0\) is invalid"),
    ("hidden_sizes", [30, 30], r"hidden_sizes = \[30, 30\] is invalid"),
    ("epsilon_min", 2.0, "epsilon_min = 2.0 is invalid"),
    ("exploration_fraction", 0.0, "exploration_fraction = 0.0 is invalid"),
    ("learning_starts", -1, "learning_starts = -1 is invalid"),
    ("train_frequency", 0, "train_frequency = 0 is invalid"),
    ("target_update", -3, "target_update = -3 is invalid"),
    ("double_q", "yes", "double_q = 'yes' is invalid"),
    ("loss", "l1", "loss = 'l1' is invalid"),
    ("truncation", "cut", "truncation = 'cut' is invalid"),
    ("eval_every", 0, "eval_every = 0 is invalid"),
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
    np.testing.assert_array_equal(loaded.weights_, fitted.weights_)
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
    memory = ReplayMemory(1, 1, np.zeros((1, 1), dtype=np.int64),
                          np.zeros((1, 1), dtype=np.float32), np.zeros(1, dtype=np.float32))
    torch.save({"format": "uavirl_edu.DQN", "obj": memory}, pickled)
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
    with pytest.raises(NotFittedError, match="not fitted"):
        DQN().save(tmp_path / "x.pt")


def test_generator_seed_is_saved_as_none(tiny_env, tmp_path):
    model = DQN(n_episodes=5, random_state=np.random.default_rng(0)).fit(tiny_env)
    loaded = DQN.load(model.save(tmp_path / "g.pt"))
    assert loaded.random_state is None
    assert torch.equal(flat(loaded), flat(model))


def test_callback_reports_every_n_episodes_without_changing_the_training(tiny_env, fitted):
    calls = []
    model = DQN(n_episodes=600, random_state=0, **QUICK).fit(
        tiny_env, callback=lambda n, returns: calls.append((n, returns)), callback_every=250)
    assert [n for n, _ in calls] == [250, 500, 600]  # every 250 episodes and the last
    for n, returns in calls:
        np.testing.assert_array_equal(returns, model.episode_returns_[:n])
    assert torch.equal(flat(fitted), flat(model))  # `fitted` had no callback
    assert np.array_equal(fitted.episode_losses_, model.episode_losses_, equal_nan=True)


@pytest.mark.parametrize("every", [0, 1.0, False])
def test_bad_callback_every_raises(tiny_env, every):
    with pytest.raises(ValueError, match=r"callback_every = .*integer"):
        DQN(n_episodes=5).fit(tiny_env, callback=print, callback_every=every)


# -- crafted files ---------------------------------------------------------------------------
def signed(path, payload: dict) -> dict:
    """``payload`` with a checksum recomputed over it where its tensors allow (a crafted file
    that passes the checksum, so the field checks must catch it)."""
    payload = dict(payload)
    try:
        payload["sha256"] = digest(_as_arrays(FileCheck(path, "DQN"), payload))
    except ValueError:
        pass  # not tensors where tensors belong: rejected before the checksum
    return payload


def with_state(payload: dict, name: str, value) -> dict:
    return {**payload, "state_dict": {**payload["state_dict"], name: value}}


def with_params(payload: dict, **changes) -> dict:
    return {**payload, "params": {**payload["params"], **changes}}


CRAFTED = [
    (lambda p: [p], r"holds a list: not a DQN file"),
    (lambda p: {**p, "params": [1, 2]}, r"field 'params' is a list, expected a dict"),
    (lambda p: with_params(p, gamma=5.0), r"field 'params' holds an invalid parameter: gamma = "
     r"5.0 is invalid"),
    (lambda p: with_params(p, hidden_sizes=(30, 0)), r"field 'params' holds an invalid "
     r"parameter: hidden_sizes = \(30, 0\)"),
    (lambda p: with_params(p, double_q=1), r"field 'params' holds double_q = 1: expected True "
     "or False"),
    (lambda p: with_params(p, gamma=torch.tensor(0.5)), r"field 'params' holds gamma = "
     r"tensor\(0.5000\): expected None, a number"),
    (lambda p: with_params(p, random_state=1.5), r"field 'params' holds random_state = 1.5"),
    (lambda p: with_params(p, n_episodes=10**9), r"field 'episode_returns' has shape \(600,\), "
     r"expected \(1000000000,\)"),
    (lambda p: {**p, "params": {k: v for k, v in p["params"].items() if k != "loss"}},
     r"field 'params' missing parameters \['loss'\]"),
    (lambda p: {**p, "state_dict": [1]}, r"field 'state_dict' is a list, expected a non-empty "
     "dict"),
    (lambda p: with_state(p, "0.weight", [[0.0] * 5] * 30), r"field 'state_dict\[0.weight\]' "
     "is a list, expected a tensor"),
    (lambda p: with_state(p, "0.weight", torch.zeros(30, 4)), r"field 'state_dict\[0.weight\]' "
     r"has shape \(30, 4\), expected \(30, 5\)"),
    (lambda p: with_state(p, "2.bias", torch.zeros(31)), r"field 'state_dict\[2.bias\]' has "
     r"shape \(31,\), expected \(30,\)"),
    (lambda p: with_state(p, "4.weight", torch.zeros(35, 30)), r"field 'state_dict\[4.weight\]' "
     r"has shape \(35, 30\), expected \(n_actions, 30\) with n_actions a positive multiple of 6"),
    (lambda p: with_state(p, "0.weight", torch.zeros(30, 5, dtype=torch.float64)),
     r"field 'state_dict\[0.weight\]' has dtype float64, expected floating-point numbers "
     r"\(float32\)"),
    (lambda p: with_state(p, "0.bias", torch.full((30,), float("nan"))),
     r"field 'state_dict\[0.bias\]' holds nan at \(0,\), expected finite numbers"),
    (lambda p: with_state(p, "0.bias", torch.zeros(30, dtype=torch.bfloat16)),
     r"field 'state_dict\[0.bias\]' is a torch.bfloat16 torch.strided tensor NumPy cannot hold"),
    (lambda p: with_state(p, "6.weight", torch.zeros(36, 30)), r"field 'state_dict' unexpected "
     r"tensors \['6.weight'\]"),
    (lambda p: {**p, "reward_weights": torch.zeros(4, dtype=torch.float64)},
     r"field 'reward_weights' has shape \(4,\), expected \(5,\)"),
    (lambda p: {**p, "reward_weights": torch.full((5,), float("nan"), dtype=torch.float64)},
     r"field 'reward_weights' holds nan at \(0,\), expected finite numbers"),
    (lambda p: {**p, "reward_weights": [0.0] * 5}, r"field 'reward_weights' is a list, expected "
     "a tensor"),
    (lambda p: {**p, "episode_returns": p["episode_returns"].long()},
     r"field 'episode_returns' has dtype int64, expected floating-point"),
    (lambda p: {**p, "episode_losses": p["episode_losses"].to(torch.complex128)},
     r"field 'episode_losses' has dtype complex128"),
    (lambda p: {**p, "episode_losses": torch.full((600,), -1.0, dtype=torch.float64)},
     r"field 'episode_losses' holds -1.0 at \(0,\), expected values >= 0.0"),
    (lambda p: {**p, "episode_losses": torch.full((600,), float("inf"), dtype=torch.float64)},
     r"field 'episode_losses' holds inf at \(0,\), expected finite numbers \(or NaN\)"),
    (lambda p: {**p, "n_gradient_steps": -1}, r"field 'n_gradient_steps' = -1 is invalid: "
     r"expected an integer in 0..inf"),
    (lambda p: {**p, "n_gradient_steps": "many"}, r"field 'n_gradient_steps' = 'many' is "
     "invalid: expected an integer"),
    (lambda p: {**p, "best_episode": 600}, r"field 'best_episode' = 600 is invalid: expected an "
     r"integer in 0..599"),
    (lambda p: {**p, "best_episode": True}, r"field 'best_episode' = True is invalid"),
    (lambda p: {**p, "version": torch.tensor([2, 2])}, r"field 'version' says format version "
     r"tensor\(\[2, 2\]\), which is not supported"),
    (lambda p: {**p, "format": ["uavirl_edu.DQN"]}, r"field 'format' holds \['uavirl_edu.DQN'\]: "
     "not a DQN file"),
    (lambda p: {**p, "notes": "hello"}, r"unexpected fields \['notes'\]"),
    (lambda p: {k: v for k, v in p.items() if k != "best_episode"},
     r"missing fields \['best_episode'\]"),
]


@pytest.mark.parametrize("craft, message", CRAFTED)
def test_crafted_payloads_are_rejected_naming_file_and_field(fitted, tmp_path, craft, message):
    path = fitted.save(tmp_path / "dqn.pt")
    payload = torch.load(path, weights_only=True)
    crafted = craft(payload)
    torch.save(signed(path, crafted) if isinstance(crafted, dict) else crafted, path)
    with pytest.raises(ValueError, match=f"dqn.pt' is not a valid DQN file: {message}"):
        DQN.load(path)


def test_a_signed_copy_of_the_payload_loads_equal(fitted, tmp_path):
    path = fitted.save(tmp_path / "dqn.pt")
    torch.save(signed(path, torch.load(path, weights_only=True)), path)
    assert torch.equal(flat(DQN.load(path)), flat(fitted))


def test_save_returns_the_path_and_the_checksum_covers_the_payload(fitted, tmp_path):
    path = fitted.save(tmp_path / "sub" / "dqn.pt")
    assert path == tmp_path / "sub" / "dqn.pt"
    payload = torch.load(path, weights_only=True)
    assert payload["sha256"] == digest(_as_arrays(FileCheck(path, "DQN"), payload))
    torch.save({**payload, "sha256": 7}, path)
    with pytest.raises(ValueError, match=r"dqn\.pt'.*DQN file.*'sha256' = 7.*text"):
        DQN.load(path)
    payload["episode_returns"][3] += 1.0
    torch.save(payload, path)
    with pytest.raises(ValueError, match=r"dqn\.pt'.*DQN file.*'sha256'.*checksum"):
        DQN.load(path)


def test_a_directory_is_not_a_dqn_file(tmp_path):
    with pytest.raises(IsADirectoryError, match="is a directory, not a DQN file"):
        DQN.load(tmp_path)
