"""Lines 7-15 of Algorithm 3 (section 3.4) for R runs, with the backward pass written out.

:meth:`~uavirl_edu.learners.dqn.DQN.minibatch_losses` states the training step the way
CleanRL's ``dqn.py`` does: the TD targets of eq. (26), the loss of eq. (29) (or Huber's), then
``loss.backward()`` and Adam. :class:`TrainingStep` takes the same step without autograd, in
fewer and larger operations:

- one forward pass over the minibatch's states s and, when the online network bootstraps or
  picks a' (Double DQN), its next states s', stacked (R, 2B, n_features);
- the target network, between its copies, as a table of its values in every state of the
  flat MDP (:meth:`TrainingStep.copy_target`), read at (s', a');
- the gradient of each run's loss by the chain rule through the ReLU layers, written into
  one flat gradient tensor beside :attr:`StackedQNetwork.flat`, so that one fused Adam step
  (the kernel of ``torch.optim.Adam(fused=True)`` with its defaults) moves every parameter of
  every run.

The small operations on (R, B) arrays run in NumPy on the same storage; the layers' matrix
products in PyTorch.

Each run's gradient is that of its own loss, as with ``sum(losses).backward()``; the tests
check the step against autograd's gradient of :meth:`DQN.minibatch_losses`.
"""

from __future__ import annotations

import functools

import numpy as np
import torch

from .networks import StackedQNetwork

__all__ = ["TrainingStep", "regression_losses"]

_relu_backward = torch.ops.aten.threshold_backward
"""The gradient through a ReLU: ``grad`` where the layer's output is > 0, else 0."""


class TrainingStep:
    """One Adam step on every run's minibatch loss, for the network ``network``.

    ``observations`` (n_states, n_features) is what the network reads in each state of the
    flat MDP; ``loss`` is ``"mse"`` (eq. (29)) or ``"huber"``; ``target_update`` > 0 keeps a
    target network, copied by :meth:`copy_target`; ``double_q`` picks a' with the online
    network and values it with the target network.
    """

    def __init__(self, network: StackedQNetwork, observations: torch.Tensor, *,
                 gamma: float, loss: str, learning_rate: float, target_update: int | None,
                 double_q: bool) -> None:
        self.network, self.observations = network, observations
        self.gamma, self.loss = gamma, loss
        self.use_target, self.double_q = bool(target_update), double_q
        self.online_next = not self.use_target or double_q  # the online net reads s'
        self.learning_rate = learning_rate
        self.gradient = torch.zeros_like(network.flat)
        self.gradients = network.layers_of(self.gradient)  # (weight, bias) of each layer
        # Adam's moments and step count (torch.optim.Adam's state, for the one flat tensor)
        self.exp_avg, self.exp_avg_sq = torch.zeros_like(network.flat), torch.zeros_like(
            network.flat)
        self._adam_steps = np.zeros((), dtype=np.float32)  # counted in NumPy, read by torch
        self.adam_steps = torch.from_numpy(self._adam_steps)
        self.target_values: np.ndarray | None = None
        if self.use_target:
            self.copy_target()

    def copy_target(self) -> None:
        """The target network := the online network, kept as its values in every state:
        (R, n_states, n_actions) with Double DQN, else their max over a' (R, n_states)."""
        n_runs = self.network.layers[0][0].shape[0]
        with torch.no_grad():
            every_state = self.observations.expand(n_runs, -1, -1).contiguous()
            values = self.network.q_values(every_state).numpy()
        self.target_values = values if self.double_q else values.max(axis=2)

    def __call__(self, batch: tuple[np.ndarray, ...]) -> np.ndarray:
        """One step on ``batch = (s, a, R, s', done)`` (NumPy, each (R, B)); returns the TD
        errors Q(s, a) - Q+(s, a) (R, B), whose :func:`regression_losses` are each run's loss."""
        s, a, r, s_next, done = batch
        n_runs, batch_size = s.shape
        rows = np.concatenate((s, s_next), axis=1) if self.online_next else s
        obs = self.observations.index_select(0, torch.from_numpy(rows.reshape(-1)))
        activations = self.network.hidden_activations(obs.view(n_runs, rows.shape[1], -1))
        q = self.network.output(activations[-1]).numpy()  # (R, B or 2B, n_actions)
        runs, samples = _entry_indices(n_runs, batch_size)
        q_sa = q[runs, samples, a]

        # lines 10-13, eq. (26): Q+ = R where done, else R + gamma * Q(s', a')
        if self.use_target and not self.double_q:
            next_q = self.target_values[runs, s_next]
        else:
            best = q[:, batch_size:].argmax(axis=2)  # a' (argmax: the first maximum)
            next_q = (self.target_values[runs, s_next, best] if self.use_target
                      else q[:, batch_size:][runs, samples, best])
        td_error = q_sa - (r + self.gamma * next_q * (1.0 - done))
        # the derivative in Q(s, a) of each run's mean loss over B, eq. (29) or Huber's
        d_q_sa = (td_error * np.float32(2.0 / batch_size) if self.loss == "mse"
                  else np.clip(td_error, -1.0, 1.0) / np.float32(batch_size))

        # line 15: the chain rule back through the layers, then one Adam step
        d_q = np.zeros((n_runs, batch_size, q.shape[2]), dtype=np.float32)
        d_q[runs, samples, a] = d_q_sa
        d_out = torch.from_numpy(d_q)
        for layer in reversed(range(len(self.network.layers))):
            weight, _ = self.network.layers[layer]
            d_weight, d_bias = self.gradients[layer]
            inputs = activations[layer][:, :batch_size]
            torch.bmm(inputs.transpose(1, 2), d_out, out=d_weight)
            torch.sum(d_out, dim=1, keepdim=True, out=d_bias)
            if layer:
                d_out = _relu_backward(torch.bmm(d_out, weight.transpose(1, 2)), inputs, 0)
        self._adam_steps += 1
        torch._fused_adam_([self.network.flat], [self.gradient], [self.exp_avg],
                           [self.exp_avg_sq], [], [self.adam_steps], lr=self.learning_rate,
                           beta1=0.9, beta2=0.999, weight_decay=0.0, eps=1e-8, amsgrad=False,
                           maximize=False)
        return td_error


def regression_losses(td_errors: np.ndarray, loss: str) -> np.ndarray:
    """The loss of each minibatch, the mean over its last axis (B) of the TD errors
    ``td_errors`` squared (``"mse"``, eq. (29)) or of Huber's loss of them (``"huber"``)."""
    if loss == "mse":
        return np.square(td_errors).mean(axis=-1)
    size = np.abs(td_errors)
    return np.where(size < 1.0, 0.5 * np.square(td_errors), size - 0.5).mean(axis=-1)


@functools.lru_cache(maxsize=8)
def _entry_indices(n_runs: int, batch_size: int) -> tuple[np.ndarray, np.ndarray]:
    """Index arrays (R, 1) and (1, B) that pick one entry per run and sample."""
    return np.arange(n_runs)[:, None], np.arange(batch_size)[None, :]
