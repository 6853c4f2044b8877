"""The pieces Algorithms 2 and 3 share: batched runs, parameter checks, exploration draws,
and the DQN's public training step (eqs. (26) and (29))."""

import copy

import numpy as np
import pytest
import torch

from uavirl_edu.learners import DQN, QLearningLFA
from uavirl_edu.learners.exploration import draw_block
from uavirl_edu.learners.networks import StackedQNetwork, run_state, sequential_network
from uavirl_edu.learners.runs import (EpisodeReports, check_obs, check_run_weights, due_flights,
                                     record_episodes)

W = np.array([-0.5, -0.5, 1.0, 0.0, -1.0])  # the weights of small_env (conftest.py)



def test_reports_come_once_per_point_when_the_slowest_run_gets_there():
    calls = []
    reports = EpisodeReports(frozenset({2, 4, 5}), lambda n, r: calls.append((n, r.shape)))
    returns = np.zeros((2, 5))
    for episodes in ([1, 3], [2, 3], [2, 4], [4, 4], [5, 5], [5, 5]):
        reports.update(np.array(episodes), returns)
    assert calls == [(2, (2, 2)), (4, (2, 4)), (5, (2, 5))]


def test_due_flights_every_k_episodes_and_after_the_last():
    ended, episode = np.array([0, 1, 2]), np.array([20, 7, 30])
    assert due_flights(ended, episode, 10, 30).tolist() == [0, 2]
    assert due_flights(ended, episode, 7, 30).tolist() == [1, 2]
    assert due_flights(ended, episode, None, 30).size == 0


def test_recorded_episodes_are_cells_and_powers_padded_with_minus_one(small_env):
    n_hops, n_powers = small_env.tables.features.values.shape[1:3]
    state = (4 * n_hops + 2) * n_powers + 1  # cell 4, two hops, power 1
    model = type("Run", (), {})()
    record_episodes(model, small_env, np.array([[state, -1]]))
    assert model.episode_cells_.tolist() == [[4, -1]]
    assert model.episode_powers_.tolist() == [[1, -1]]


def test_run_weights_need_one_row_of_five_finite_numbers_per_seed():
    w, seeds = check_run_weights(np.stack([W, -W]), (3, None))
    assert w.shape == (2, 5) and seeds == [3, None]
    with pytest.raises(ValueError, match=r"weights of shape \(2, 5\) is invalid with 1 "
                       r"random_states: expected \(1, 5\)"):
        check_run_weights(np.stack([W, W]), [0])
    with pytest.raises(ValueError, match="weights = .* is invalid: expected 5 finite"):
        check_run_weights([[np.nan, 0, 0, 0, 0]], [0])


@pytest.mark.parametrize("obs, message", [
    (np.zeros(4), r"obs of shape \(4,\) is invalid: expected \(5,\) or \(n, 5\)"),
    (np.zeros((1, 2, 5)), r"obs of shape \(1, 2, 5\) is invalid"),
    (np.full(5, np.inf), "obs is invalid: expected finite features"),
])
def test_both_learners_check_observations_alike(small_env, obs, message):
    with pytest.raises(ValueError, match=message):
        check_obs(obs, 5)
    for learner in (QLearningLFA(n_episodes=2, random_state=0),
                    DQN(n_episodes=2, learning_starts=1, random_state=0)):
        with pytest.raises(ValueError, match=message):
            learner.fit(small_env, W).q_values(obs)


def test_a_callback_that_is_not_a_function_is_rejected_by_both(small_env):
    for learner in (QLearningLFA(n_episodes=2), DQN(n_episodes=2)):
        with pytest.raises(ValueError, match="callback = 3 is invalid: expected None or a "
                           "function"):
            learner.fit(small_env, W, callback=3)


def test_draw_block_is_the_generators_stream_in_order():
    uniforms, actions, rows = draw_block(np.random.default_rng(5), 36, 4, batch_size=3)
    rng = np.random.default_rng(5)
    np.testing.assert_array_equal(uniforms, rng.random(4))
    np.testing.assert_array_equal(actions, rng.integers(36, size=4))
    np.testing.assert_array_equal(rows, rng.random((4, 3)))
    assert len(draw_block(np.random.default_rng(5), 36, 4)) == 2


def test_a_run_of_a_stacked_network_as_a_sequential_gives_the_same_values():
    network = StackedQNetwork(5, (7, 4), 6, [torch.Generator().manual_seed(k) for k in (1, 2)])
    obs = torch.rand(3, 5, generator=torch.Generator().manual_seed(0))
    with torch.no_grad():
        stacked = network(obs.expand(2, 3, 5))
        for run in (0, 1):
            torch.testing.assert_close(sequential_network(run_state(network, run))(obs),
                                       stacked[run])


@pytest.mark.parametrize("double_q", [False, True])
def test_td_targets_are_eq_26_and_minibatch_losses_change_nothing(double_q):
    online = StackedQNetwork(5, (8,), 6, [torch.Generator().manual_seed(k) for k in (0, 1)])
    target = StackedQNetwork(5, (8,), 6, [torch.Generator().manual_seed(k) for k in (2, 3)])
    phi = torch.rand(10, 5, generator=torch.Generator().manual_seed(4))
    rng = np.random.default_rng(0)
    s, a, s_next = (torch.from_numpy(rng.integers(n, size=(2, 4))) for n in (10, 6, 10))
    r = torch.from_numpy(rng.normal(size=(2, 4)).astype(np.float32))
    done = torch.tensor([[1.0, 0, 0, 0], [0, 0, 1, 0]])
    learner = DQN(gamma=0.9, target_update=1, double_q=double_q, loss="mse")
    with torch.no_grad():
        if double_q:
            best = online(phi[s_next]).argmax(dim=2, keepdim=True)
            next_q = target(phi[s_next]).gather(2, best)[..., 0]
        else:
            next_q = target(phi[s_next]).max(dim=2).values
        q_sa = online(phi[s]).gather(2, a[..., None])[..., 0]
    expected = r + 0.9 * next_q * (1 - done)
    torch.testing.assert_close(learner.td_targets(online, target, r, phi[s_next], done),
                               expected)
    before = copy.deepcopy(online.state_dict())
    targets, losses = learner.minibatch_losses(online, target, (s, a, r, s_next, done), phi)
    torch.testing.assert_close(targets, expected)
    torch.testing.assert_close(losses.detach(), ((q_sa - expected) ** 2).mean(dim=1))
    assert all(torch.equal(before[k], v) for k, v in online.state_dict().items())
