"""The Q-network of Fig. 4 for R runs at once, as stacked weight tensors (section 3.4).

5 features phi(s) of eq. (11) -> 30 -> 30 -> 36 joint action values Q(s, .), ReLU hidden
layers and a linear output layer; the input is the Markov observation instead (31 numbers in
the default world, :mod:`~uavirl_edu.sim.observations`) when the DQN reads that.
:class:`StackedQNetwork` holds one such network per run, so one batched forward pass and one
``loss.backward()`` serve every run of Algorithm 3.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Sequence

import numpy as np
import torch
from torch import nn

__all__ = ["StackedQNetwork", "run_state", "sequential_network", "torch_threads"]


class StackedQNetwork(nn.Module):
    """R copies of the network of Fig. 4, one per run, as stacked weight tensors.

    ``weights[l]`` has shape (R, fan_in, fan_out) and ``biases[l]`` (R, 1, fan_out); the
    forward pass maps observations (R, B, n_features) to action values (R, B, n_actions)
    with one ``torch.baddbmm`` per layer. Run r's weights are drawn from ``generators[r]``
    with PyTorch's ``nn.Linear`` rule, U(-1/sqrt(fan_in), 1/sqrt(fan_in)).
    """

    def __init__(self, n_features: int, hidden_sizes: tuple[int, ...], n_actions: int,
                 generators: Sequence[torch.Generator]) -> None:
        super().__init__()
        sizes = (n_features, *hidden_sizes, n_actions)
        n_runs = len(generators)
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for fan_in, fan_out in zip(sizes[:-1], sizes[1:]):
            self.weights.append(nn.Parameter(torch.empty(n_runs, fan_in, fan_out)))
            self.biases.append(nn.Parameter(torch.empty(n_runs, 1, fan_out)))
        # the (weight, bias) pairs as a plain list: indexing a ParameterList costs more than
        # a small layer's arithmetic
        self._layers = list(zip(self.weights, self.biases))
        bound = [1.0 / np.sqrt(fan_in) for fan_in in sizes[:-1]]
        with torch.no_grad():
            for run, generator in enumerate(generators):
                for layer, (weight, bias) in enumerate(zip(self.weights, self.biases)):
                    weight[run].uniform_(-bound[layer], bound[layer], generator=generator)
                    bias[run].uniform_(-bound[layer], bound[layer], generator=generator)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        *hidden, (weight, bias) = self._layers
        h = obs
        for w, b in hidden:
            h = torch.relu(torch.baddbmm(b, h, w))
        return torch.baddbmm(bias, h, weight)  # linear output layer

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
        linear = nn.Linear(weight.shape[0], weight.shape[1])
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
