"""The Q-network of Fig. 4 for R runs at once, as stacked weight tensors (section 3.4).

5 features phi(s) of eq. (11) -> 30 -> 30 -> 36 joint action values Q(s, .), ReLU hidden
layers and a linear output layer; the input is the Markov observation instead (31 numbers in
the default world, :mod:`~uavirl_edu.sim.observations`) when the DQN reads that.
:class:`StackedQNetwork` holds one such network per run, so one batched forward pass serves
every run of Algorithm 3. All its parameters live in one flat tensor, so that one Adam step
moves every layer of every run (:mod:`~uavirl_edu.learners.training_step`).
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator, Sequence

import numpy as np
import torch
from torch import nn

__all__ = ["StackedQNetwork", "run_state", "sequential_network", "torch_threads"]

_VECTOR = 64
"""The flat parameter tensor's length is a multiple of this many float32, so that the fused
Adam kernel takes every element through the same (vector) path whatever the number of runs."""


class StackedQNetwork(nn.Module):
    """R copies of the network of Fig. 4, one per run, as stacked weight tensors.

    ``weights[l]`` has shape (R, fan_in, fan_out) and ``biases[l]`` (R, 1, fan_out); the
    forward pass maps observations (R, B, n_features) to action values (R, B, n_actions)
    with one ``torch.baddbmm`` per layer. Run r's weights are drawn from ``generators[r]``
    with PyTorch's ``nn.Linear`` rule, U(-1/sqrt(fan_in), 1/sqrt(fan_in)).

    Every weight and bias is a view of one flat tensor, :attr:`flat` (layer by layer, each
    layer's weights then its biases); :attr:`layers` holds the same views as plain tensors,
    for the no-gradient passes of the training loop.
    """

    def __init__(self, n_features: int, hidden_sizes: tuple[int, ...], n_actions: int,
                 generators: Sequence[torch.Generator]) -> None:
        super().__init__()
        sizes = (n_features, *hidden_sizes, n_actions)
        n_runs = len(generators)
        shapes = [shape for fan_in, fan_out in zip(sizes[:-1], sizes[1:])
                  for shape in ((n_runs, fan_in, fan_out), (n_runs, 1, fan_out))]
        size = sum(math.prod(shape) for shape in shapes)
        self.flat = torch.zeros(-(-size // _VECTOR) * _VECTOR)
        self._shapes = shapes
        self.layers = self.layers_of(self.flat)
        self.weights = nn.ParameterList([nn.Parameter(w) for w, _ in self.layers])
        self.biases = nn.ParameterList([nn.Parameter(b) for _, b in self.layers])
        # the (weight, bias) pairs as a plain list: indexing a ParameterList costs more than
        # a small layer's arithmetic
        self._parameter_layers = list(zip(self.weights, self.biases))
        self._numpy_layers = [(w.numpy(), b.numpy()) for w, b in self.layers]
        bound = [1.0 / np.sqrt(fan_in) for fan_in in sizes[:-1]]
        with torch.no_grad():
            for run, generator in enumerate(generators):
                for layer, (weight, bias) in enumerate(self.layers):
                    weight[run].uniform_(-bound[layer], bound[layer], generator=generator)
                    bias[run].uniform_(-bound[layer], bound[layer], generator=generator)

    def layers_of(self, flat: torch.Tensor) -> list[tuple[torch.Tensor, torch.Tensor]]:
        """The (weight, bias) views of each layer in ``flat``, a tensor laid out as
        :attr:`flat` (its gradient, say)."""
        views, offset = [], 0
        for shape in self._shapes:
            size = math.prod(shape)
            views.append(flat[offset:offset + size].view(shape))
            offset += size
        return list(zip(views[0::2], views[1::2]))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        *hidden, (weight, bias) = self._parameter_layers
        h = obs
        for w, b in hidden:
            h = torch.relu(torch.baddbmm(b, h, w))
        return torch.baddbmm(bias, h, weight)  # linear output layer

    def hidden_activations(self, obs: torch.Tensor) -> list[torch.Tensor]:
        """The input and each hidden layer's output (R, B, width), without a gradient."""
        activations = [obs]
        for w, b in self.layers[:-1]:
            activations.append(torch.baddbmm(b, activations[-1], w).relu_())
        return activations

    def output(self, hidden: torch.Tensor) -> torch.Tensor:
        """Q(s, .) (R, B, n_actions) from the last hidden layer's output, without a gradient."""
        weight, bias = self.layers[-1]
        return torch.baddbmm(bias, hidden, weight)

    def q_values(self, obs: torch.Tensor) -> torch.Tensor:
        """Q(s, .) of observations (R, B, n_features), without a gradient."""
        return self.output(self.hidden_activations(obs)[-1])

    def greedy_actions(self, obs: np.ndarray) -> np.ndarray:
        """Each run's greedy action (eq. (24)) for its one observation, ``obs`` (R, n_features)
        float32, computed in NumPy on the parameters' storage."""
        h = obs[:, None, :]
        *hidden, (weight, bias) = self._numpy_layers
        for w, b in hidden:
            h = np.maximum(np.matmul(h, w) + b, 0.0)
        return (np.matmul(h, weight) + bias)[:, 0].argmax(axis=1)

    def sequential(self, run: int) -> nn.Sequential:
        """Run ``run``'s network as a plain ``nn.Sequential`` of ``nn.Linear`` and ``nn.ReLU``."""
        return sequential_network(run_state(self, run))


def run_state(network: StackedQNetwork, run: int) -> dict[str, torch.Tensor]:
    """A copy of run ``run``'s parameters (its slice of every stacked tensor)."""
    return {name: p[run].detach().clone() for name, p in network.state_dict().items()}


def sequential_network(state: dict[str, torch.Tensor]) -> nn.Sequential:
    """One run's network of Fig. 4, from its parameters ``state`` (:func:`run_state`), as a
    plain ``nn.Sequential`` of ``nn.Linear`` and ``nn.ReLU`` in evaluation mode."""
    layers: list[nn.Module] = []
    for layer in range(len(state) // 2):
        weight, bias = state[f"weights.{layer}"], state[f"biases.{layer}"]
        linear = nn.utils.skip_init(nn.Linear, weight.shape[0], weight.shape[1])
        with torch.no_grad():
            linear.weight.copy_(weight.T)
            linear.bias.copy_(bias[0])
        layers += [linear, nn.ReLU()]
    return nn.Sequential(*layers[:-1]).eval()


@contextlib.contextmanager
def torch_threads(n: int) -> Iterator[None]:
    """PyTorch's intra-op threads set to ``n`` inside the block (restored after)."""
    previous = torch.get_num_threads()
    torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(previous)
