"""training_step.TrainingStep: the hand-written backward pass is autograd's, and the step is
torch.optim.Adam's, on the loss that DQN.minibatch_losses states."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import torch

from uavirl_edu.learners.dqn import DQN
from uavirl_edu.learners.networks import StackedQNetwork
from uavirl_edu.learners.training_step import TrainingStep, regression_losses

N_RUNS, N_STATES, N_ACTIONS, BATCH = 3, 12, 6, 8
SETTINGS = [  # (loss, target_update, double_q): the paper's step, the defaults', and between
    ("mse", None, False), ("huber", 50, True), ("huber", 50, False), ("mse", 50, True),
    ("huber", None, False),
]


def _network(seed: int) -> StackedQNetwork:
    return StackedQNetwork(5, (7, 4), N_ACTIONS, [torch.Generator().manual_seed(seed + k)
                                                   for k in range(N_RUNS)])


def _batch(seed: int) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    s, s_next = rng.integers(N_STATES, size=(2, N_RUNS, BATCH))
    a = rng.integers(N_ACTIONS, size=(N_RUNS, BATCH))
    r = (3 * rng.normal(size=(N_RUNS, BATCH))).astype(np.float32)  # some |TD error| > 1
    done = (rng.random((N_RUNS, BATCH)) < 0.3).astype(np.float32)
    return s, a, r, s_next, done


@pytest.mark.parametrize("loss, target_update, double_q", SETTINGS)
def test_the_step_is_autograd_and_adam_on_the_learners_minibatch_loss(loss, target_update,
                                                                       double_q):
    observations = torch.rand(N_STATES, 5, generator=torch.Generator().manual_seed(7))
    ours = _network(0)
    theirs = copy.deepcopy(ours)
    target = copy.deepcopy(ours)  # the target network: the online one when the step begins
    step = TrainingStep(ours, observations, gamma=0.9, loss=loss, learning_rate=0.01,
                        target_update=target_update, double_q=double_q)
    learner = DQN(gamma=0.9, loss=loss, target_update=target_update, double_q=double_q)
    optimizer = torch.optim.Adam(theirs.parameters(), lr=0.01)
    for seed in range(3):  # three steps: Adam's moments and bias correction come into play
        batch = _batch(seed)
        td_errors = step(batch)
        tensors = [torch.from_numpy(x) for x in batch]
        targets, losses = learner.minibatch_losses(theirs, target, tensors, observations)
        optimizer.zero_grad()
        losses.sum().backward()
        gradients = [p.grad.clone() for p in theirs.parameters()]
        optimizer.step()
        np.testing.assert_allclose(regression_losses(td_errors, loss), losses.detach().numpy(),
                                   rtol=1e-5, atol=1e-6)
        ours_gradients = [w for w, _ in step.gradients] + [b for _, b in step.gradients]
        for mine, reference in zip(ours_gradients, gradients):  # the weights, then the biases
            torch.testing.assert_close(mine, reference, rtol=1e-5, atol=1e-6)
        for mine, reference in zip(ours.parameters(), theirs.parameters()):
            torch.testing.assert_close(mine.detach(), reference.detach(), rtol=1e-5, atol=1e-6)
        if not target_update:
            target = copy.deepcopy(theirs)  # no target network: bootstrap from the online one


def test_copying_the_target_reads_the_online_network_then_holds_still():
    observations = torch.rand(N_STATES, 5, generator=torch.Generator().manual_seed(7))
    network = _network(3)
    step = TrainingStep(network, observations, gamma=0.9, loss="mse", learning_rate=0.1,
                        target_update=10, double_q=True)
    with torch.no_grad():
        expected = network(observations.expand(N_RUNS, -1, -1)).numpy()
    np.testing.assert_array_equal(step.target_values, expected)
    step(_batch(0))
    np.testing.assert_array_equal(step.target_values, expected)  # until the next copy
    step.copy_target()
    assert not np.array_equal(step.target_values, expected)
    plain = TrainingStep(network, observations, gamma=0.9, loss="mse", learning_rate=0.1,
                         target_update=10, double_q=False)
    with torch.no_grad():
        np.testing.assert_array_equal(
            plain.target_values, network(observations.expand(N_RUNS, -1, -1)).amax(2).numpy())


def test_regression_losses_are_eq_29_and_huber():
    td = np.array([[0.5, -2.0, 1.0], [0.0, 3.0, -0.25]], dtype=np.float32)
    np.testing.assert_allclose(regression_losses(td, "mse"), (td ** 2).mean(axis=1))
    huber = np.where(np.abs(td) < 1, 0.5 * td ** 2, np.abs(td) - 0.5).mean(axis=1)
    np.testing.assert_allclose(regression_losses(td, "huber"), huber)
    np.testing.assert_allclose(regression_losses(td, "huber"), [(0.125 + 1.5 + 0.5) / 3,
                                                              (0 + 2.5 + 0.03125) / 3])
