"""lab.chapters.ch06_dqn: chapter 6's exercises (references from the DQN's own training step) and
its stored results."""

import copy

import numpy as np
import pytest
import torch

from uavirl_edu import UAVEnv
from uavirl_edu.expert import DEFAULT_EXPERT_WEIGHTS
from uavirl_edu.lab import check
from uavirl_edu.lab.chapters.ch06_dqn import training_step
from uavirl_edu.lab.stored import stored_builders
from uavirl_edu.learners.dqn import DQN, StackedQNetwork
from uavirl_edu.learners.flat_mdp import FlatMDP


@pytest.fixture(scope="module")
def minibatch():
    env = UAVEnv()
    mdp = FlatMDP.from_env(env, np.array(DEFAULT_EXPERT_WEIGHTS))
    rng = np.random.default_rng(0)
    s = rng.integers(mdp.phi.shape[0], size=(2, 8))
    a = rng.integers(36, size=(2, 8))
    s_next = mdp.next_state[s, a]
    r = mdp.reward[s_next].astype(np.float32)
    done = mdp.done[s_next].astype(np.float32)
    done[0, 0] = 1.0  # at least one terminal transition
    batch = tuple(torch.from_numpy(np.ascontiguousarray(x)) for x in (s, a, r, s_next, done))
    phi = torch.from_numpy(mdp.phi.astype(np.float32))
    online = StackedQNetwork(5, (30, 30), 36, [torch.Generator().manual_seed(k) for k in (0, 1)])
    target = StackedQNetwork(5, (30, 30), 36, [torch.Generator().manual_seed(k) for k in (7, 8)])
    return online, target, batch, phi


def _by_hand(network, batch, phi, gamma=0.99):
    _, _, r, s_next, done = batch
    with torch.no_grad():
        return (r + gamma * network(phi[s_next]).max(dim=2).values * (1 - done)).numpy()


def test_dqn_target_right_wrong_and_malformed(minibatch):
    online, target, batch, phi = minibatch
    inputs = dict(target=target, batch=batch, phi=phi, gamma=0.99)
    assert check("06-dqn-target", _by_hand(target, batch, phi), **inputs).solved
    assert check("06-dqn-target", _by_hand(online, batch, phi), **inputs).status == \
        "not yet right"
    assert check("06-dqn-target", _by_hand(target, batch, phi)[0], **inputs).status == \
        "malformed"
    assert check("06-dqn-target", None, **inputs).status == "not solved yet"


def test_training_step_leaves_the_networks_alone_and_matches_the_learner(minibatch):
    online, target, batch, phi = minibatch
    before = copy.deepcopy(online.state_dict())
    learner = DQN(target_update=1, double_q=True, loss="huber")
    targets, losses = training_step(learner, online, target, batch, phi)
    assert all(torch.equal(before[k], v) for k, v in online.state_dict().items())
    s, a = batch[0], batch[1]
    with torch.no_grad():
        best = online(phi[batch[3]]).argmax(dim=2, keepdim=True)
        double = batch[2] + 0.99 * target(phi[batch[3]]).gather(2, best)[..., 0] * (1 - batch[4])
        q_sa = online(phi[s]).gather(2, a[..., None])[..., 0]
    assert np.allclose(targets, double.numpy(), rtol=1e-6)
    huber = torch.nn.functional.smooth_l1_loss(q_sa, double, reduction="none").mean(dim=1)
    assert np.allclose(losses, huber.numpy(), rtol=1e-5)


def test_dqn_loss_right_wrong_and_malformed():
    def right(q_sa, q_plus, loss):
        d = np.asarray(q_plus) - np.asarray(q_sa)
        if loss == "mse":
            return float(np.mean(d ** 2))
        return float(np.mean(np.where(np.abs(d) < 1, 0.5 * d ** 2, np.abs(d) - 0.5)))

    assert check("06-dqn-loss", right).solved
    assert check("06-dqn-loss", lambda q, t, loss: float(np.mean((np.asarray(t) - q) ** 2))
                 ).status == "not yet right"
    assert check("06-dqn-loss", lambda q, t, loss: [1.0, 2.0]).status == "malformed"
    assert check("06-dqn-loss", lambda q, t, loss: 1 / 0).status == "malformed"


def test_double_dqn_target_right_wrong_and_malformed(minibatch):
    online, target, batch, phi = minibatch
    _, _, r, s_next, done = batch
    with torch.no_grad():
        picked = online(phi[s_next]).argmax(dim=2, keepdim=True)
        right = (r + 0.99 * target(phi[s_next]).gather(2, picked)[..., 0] * (1 - done)).numpy()
        swapped = target(phi[s_next]).argmax(dim=2, keepdim=True)  # target picks, online values
        wrong_way = (r + 0.99 * online(phi[s_next]).gather(2, swapped)[..., 0] * (1 - done)).numpy()
    inputs = dict(online=online, target=target, batch=batch, phi=phi, gamma=0.99)
    assert check("06-double-dqn-target", right, **inputs).solved
    for wrong in (_by_hand(target, batch, phi), _by_hand(online, batch, phi), wrong_way):
        assert check("06-double-dqn-target", wrong, **inputs).status == "not yet right"
    assert check("06-double-dqn-target", right[0], **inputs).status == "malformed"
    assert check("06-double-dqn-target", None, **inputs).status == "not solved yet"
    assert (right <= _by_hand(target, batch, phi) + 1e-6).all()  # never above the plain max


def test_the_stored_results_have_builders():
    builders = stored_builders()
    assert {"06-comparison", "06-irl"} <= set(builders)
