"""lab.chapters.ch06_dqn: chapter 6's exercises (the training step written into the textbook
loop, checked by behaviour; references from the DQN's own training step) and its stored
results."""

import copy

import numpy as np
import pytest
import torch
import torch.nn.functional as F

from uavirl_edu import UAVEnv
from uavirl_edu.sim.models.paper import DEFAULT_EXPERT_WEIGHTS
from uavirl_edu.lab import check
from uavirl_edu.lab.chapters import ch06_dqn as ch06
from uavirl_edu.lab.chapters.ch06_dqn import (HIDDEN_STEPS, PUBLIC_STEPS, step_arguments,
                                              training_step)
from uavirl_edu.lab.stored import stored_builders
from uavirl_edu.learners.dqn import DQN
from uavirl_edu.learners.networks import StackedQNetwork
from uavirl_edu.sim.mdp import FlatMDP
from uavirl_edu.textbook.algorithm_3 import training_step as textbook_step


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


def _step(target_from_online=False, no_done=False, no_zero_grad=False, huber=False,
          gradient_through_target=False, no_optimizer_step=False):
    """A student's training step, right by default, or with one plausible mistake."""
    def step(memory, rng, q_network, target_network, optimizer, batch_size, gamma):
        obs, actions, rewards, next_obs, dones = memory.sample(rng, batch_size)
        bootstrap = q_network if target_from_online else target_network
        with torch.set_grad_enabled(gradient_through_target):
            next_q = bootstrap(next_obs).max(dim=1).values
        td_target = rewards + gamma * next_q * (1.0 if no_done else 1.0 - dones)
        q_sa = q_network(obs).gather(1, actions[:, None]).squeeze(1)
        loss = F.smooth_l1_loss(q_sa, td_target) if huber else ((td_target - q_sa) ** 2).mean()
        if not no_zero_grad:
            optimizer.zero_grad()
        loss.backward()
        if not no_optimizer_step:
            optimizer.step()
        return loss.item()
    return step


@pytest.mark.parametrize("hidden", [False, True])
def test_training_step_the_reference_and_a_right_answer_pass(hidden):
    assert check("06-training-step", textbook_step, hidden=hidden).solved
    assert check("06-training-step", _step(), hidden=hidden).solved


def test_training_step_every_minibatch_holds_a_terminal_transition():
    for seed, same in PUBLIC_STEPS + HIDDEN_STEPS:
        memory, rng = step_arguments(seed, same)[:2]
        assert memory.sample(rng, 24)[4].sum() >= 1


@pytest.mark.parametrize("hidden", [False, True])
@pytest.mark.parametrize("mistake", ["target_from_online", "no_done", "no_zero_grad", "huber",
                                     "gradient_through_target", "no_optimizer_step"])
def test_training_step_plausible_mistakes_are_rejected(mistake, hidden):
    verdict = check("06-training-step", _step(**{mistake: True}), hidden=hidden)
    assert verdict.status == "not yet right"


def test_training_step_a_step_that_does_not_learn_fails_the_training(monkeypatch):
    monkeypatch.setattr(ch06, "PUBLIC_STEPS", ())  # only the training: the loop must arrive
    verdict = check("06-training-step", lambda *args: 0.0)
    assert verdict.status == "not yet right" and "does not reach" in verdict.message
    assert check("06-training-step", textbook_step).solved


def test_training_step_blank_and_malformed():
    def blank(*args):
        raise NotImplementedError()

    assert check("06-training-step", None).status == "not solved yet"
    assert check("06-training-step", blank).status == "not solved yet"
    assert check("06-training-step", 3).status == "malformed"
    assert check("06-training-step", lambda *args: "loss").status == "malformed"
    assert check("06-training-step", lambda *args: 1 / 0).status == "malformed"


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
