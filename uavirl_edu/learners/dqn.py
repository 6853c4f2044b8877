"""Deep Q-network learner of section 3.3 (Algorithm 3), in PyTorch on the CPU.

The network of Fig. 9 maps the five features phi(s) of eq. (10) to the 36 joint action values
Q(s, .): 5 -> 30 -> 30 -> 36, ReLU hidden layers, a linear output. It is trained on minibatches
drawn from a replay memory with the mean squared error of eq. (28) against the target of
eq. (25), ``Q+(s, a) = R + gamma * max_a' Q(s', a')`` (``Q+ = R`` when the episode ends), by
Adam. Exploration follows the epsilon-greedy schedule of Algorithm 2.

Speed. With 24 samples and 30 units a step's arithmetic is trivial and its cost is per-call
overhead (one single-sample torch forward costs tens of microseconds, numpy a few), so every
call is counted: the episodes run on :class:`~uavirl_edu.learners.flat_mdp.FlatMDP` arrays
(the semantics of ``UAVEnv.step``), the exploration draws are made for all episodes at once,
the replay memory is a preallocated numpy ring, the greedy action and the bootstrap values
``max_a' Q(s', a')`` come from a numpy forward pass over the very memory of the torch
parameters, the gradient of eq. (28) is backpropagated by hand in torch (half the calls of
autograd, equal to it; tested) and ``torch.optim.Adam`` updates all weights, held in one flat
tensor, in one fused call.

Determinism. Every draw comes from the learner's ``random_state``: the initial weights from a
seeded ``torch.Generator``, exploration and minibatches from a ``numpy.random.Generator``.
``fit`` runs torch on one thread (and restores the previous setting afterwards), so the same
seed gives the same weights bit for bit.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import torch
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator
from torch import nn

from .._callback import TrainingCallback, callback_points
from ..env import UAVEnv
from ..io import atomic_write
from .flat_mdp import FlatMDP, resolve_weights
from .qlearning_lfa import TRUNCATIONS, epsilon_schedule

__all__ = ["DQN", "ReplayBuffer", "QNetwork", "numpy_q_values"]

_FILE_FORMAT = "uavirl_edu.DQN"
_FILE_VERSION = 1


class QNetwork(nn.Sequential):
    """The network of Fig. 9: features -> hidden ReLU layers -> one linear output per action.

    The weights are drawn from ``generator`` with PyTorch's default ``nn.Linear`` rule,
    U(-1/sqrt(fan_in), 1/sqrt(fan_in)) for weights and biases, never from the global seed.
    All parameters are views into one flat tensor :attr:`theta` (and their gradients into
    ``theta.grad``), so that Adam updates the whole network in one fused call.
    """

    def __init__(self, n_features: int, hidden_sizes: tuple[int, ...], n_actions: int,
                 generator: torch.Generator | None = None) -> None:
        sizes = (n_features, *hidden_sizes, n_actions)
        layers: list[nn.Module] = []
        for fan_in, fan_out in zip(sizes[:-1], sizes[1:]):
            layers += [nn.utils.skip_init(nn.Linear, fan_in, fan_out), nn.ReLU()]
        super().__init__(*layers[:-1])  # linear output layer
        self.linear_layers: list[nn.Linear] = layers[::2]
        n_params = sum(p.numel() for p in self.parameters())
        self.theta = torch.empty(n_params)
        self.theta.grad = torch.zeros(n_params)
        offset = 0
        for p in self.parameters():
            size = p.numel()
            p.data = self.theta[offset:offset + size].view_as(p)
            p.grad = self.theta.grad[offset:offset + size].view_as(p)
            offset += size
        with torch.no_grad():
            for layer in self.linear_layers:
                bound = 1.0 / np.sqrt(layer.in_features)
                layer.weight.uniform_(-bound, bound, generator=generator)
                layer.bias.uniform_(-bound, bound, generator=generator)

    def numpy_params(self) -> list[NDArray[np.float32]]:
        """The parameters as numpy arrays that share memory with the torch tensors.

        Adam updates the tensors in place, so these views always hold the current weights.
        """
        return [p.detach().numpy() for p in self.parameters()]

    @torch.no_grad()
    def mse_backward(self, obs: torch.Tensor, actions: torch.Tensor,
                     targets: torch.Tensor) -> float:
        """Backpropagate the MSE of eq. (28) by hand into ``p.grad``; return the loss.

        ``loss = mean_i (Q(s_i, a_i) - Q+_i)^2`` over the minibatch. The result equals
        ``loss.backward()`` of autograd (tested) at half its cost: with 24 samples and 30
        units, torch's per-call overhead, not arithmetic, is what a step costs.
        """
        layers = self.linear_layers
        inputs, pre = [obs], []  # h_{l-1} and z_l = h_{l-1} W_l^T + b_l of every layer
        for i, layer in enumerate(layers):
            pre.append(torch.addmm(layer.bias, inputs[-1], layer.weight.T))
            if i < len(layers) - 1:
                inputs.append(pre[-1].clamp_min(0.0))  # ReLU
        n = actions.shape[0]
        rows = torch.arange(n)
        error = pre[-1][rows, actions] - targets  # Q(s, a) - Q+(s, a)
        grad_z = torch.zeros_like(pre[-1])
        grad_z[rows, actions] = error * (2.0 / n)  # dMSE / dQ: only the actions taken
        for i in reversed(range(len(layers))):
            torch.mm(grad_z.T, inputs[i], out=layers[i].weight.grad)
            torch.sum(grad_z, 0, out=layers[i].bias.grad)
            if i:
                grad_z = (grad_z @ layers[i].weight).mul_(pre[i - 1] > 0)  # through the ReLU
        return float(error @ error) / n


def numpy_q_values(params: list[NDArray[np.float32]], obs: NDArray[np.float32]) -> NDArray:
    """Forward pass of a :class:`QNetwork` in numpy: ``Q(obs, .)`` for one or many rows."""
    h = obs
    for i in range(0, len(params) - 2, 2):
        h = np.maximum(h @ params[i].T + params[i + 1], 0.0)
    return h @ params[-2].T + params[-1]


class ReplayBuffer:
    """The replay memory of Algorithm 3: the last ``capacity`` transitions in a numpy ring.

    Each transition (phi(s), a, R, phi(s'), done) is one float32 row (``done``: the target
    does not bootstrap from s'), so a minibatch is one gather; the oldest row is overwritten
    first ("a buffer length is considered for the replay memory to keep the data fresh").
    """

    def __init__(self, capacity: int, n_features: int) -> None:
        self.capacity, self.n_features = capacity, n_features
        self.rows = np.zeros((capacity, 2 * n_features + 3), dtype=np.float32)
        self.n_added = 0

    def __len__(self) -> int:
        return min(self.n_added, self.capacity)

    def add(self, obs: NDArray, action: int, reward: float, next_obs: NDArray,
            done: bool) -> None:
        f, row = self.n_features, self.rows[self.n_added % self.capacity]
        row[:f], row[f], row[f + 1], row[f + 2:-1], row[-1] = obs, action, reward, next_obs, done
        self.n_added += 1

    def sample(self, batch_size: int, rng: np.random.Generator) -> tuple[NDArray, ...]:
        """``random.sample(replay, BATCH_SIZE)``: distinct transitions, uniformly at random.

        Returns ``(obs, actions, rewards, next_obs, dones)``.
        """
        idx = rng.choice(len(self), size=min(batch_size, len(self)), replace=False)
        batch, f = self.rows[idx], self.n_features
        return (batch[:, :f], batch[:, f].astype(np.int64), batch[:, f + 1],
                batch[:, f + 2:-1], batch[:, -1])


@contextlib.contextmanager
def _torch_threads(n: int) -> Iterator[None]:
    previous = torch.get_num_threads()
    torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(previous)


def _check_int(name: str, value: object, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} = {value!r} is invalid: expected an integer >= {minimum}")


def _check_unit(name: str, value: object) -> None:
    if isinstance(value, bool) or not (isinstance(value, (int, float)) and 0.0 <= value <= 1.0):
        raise ValueError(f"{name} = {value!r} is invalid: expected a number in [0, 1]")


class DQN(BaseEstimator):
    """Deep Q-network policy learner (section 3.3, Algorithm 3), scikit-learn style.

    Parameters
    ----------
    n_episodes : NUM_EPS, training episodes (paper: 1e4).
    gamma : discount factor of eq. (25) (paper: 0.99).
    learning_rate : Adam step size (paper: alpha = 0.001).
    batch_size : minibatch size (paper: 24).
    buffer_size : replay memory length (paper: 1e4).
    hidden_sizes : hidden layer widths (paper: two layers of 30).
    epsilon_min : floor of the exploration rate (paper: 0.1).
    target_update : None or 0 bootstraps from the network being trained, as the paper does;
        an integer k > 0 bootstraps from a target network copied from it every k gradient
        steps (the usual fix of Mnih et al. 2015).
    truncation : the target of the step that reaches the hop limit short of the destination:
        ``"terminal"`` (default, ``Q+ = R``) or ``"bootstrap"`` (Algorithm 3 as written, where
        only the destination is terminal). The hop count is part of the state (phi_2 of
        eq. 10), so nothing follows the limit: ``"terminal"`` solves the finite-horizon
        problem of the exact planner, while ``"bootstrap"`` bootstraps from states that no
        transition leaves, whose values are never trained. ``target_update=None`` with
        ``truncation="bootstrap"`` is the paper's Algorithm 3 exactly.
    random_state : seed (int), ``numpy.random.Generator`` or None.

    Attributes
    ----------
    q_network_ : the trained :class:`QNetwork` (``torch.nn.Sequential``).
    reward_weights_ : the weights w of the reward w . phi(s') it was trained for.
    episode_returns_ : accumulated reward of each training episode (Fig. 7).
    episode_losses_ : mean minibatch loss of each episode (NaN before training starts).
    n_gradient_steps_ : number of Adam steps taken.
    """

    def __init__(self, n_episodes: int = 10_000, gamma: float = 0.99,
                 learning_rate: float = 1e-3, batch_size: int = 24, buffer_size: int = 10_000,
                 hidden_sizes: tuple[int, ...] = (30, 30), epsilon_min: float = 0.1,
                 target_update: int | None = None, truncation: str = "terminal",
                 random_state: int | np.random.Generator | None = None) -> None:
        self.n_episodes = n_episodes
        self.gamma = gamma
        self.learning_rate = learning_rate
        self.batch_size = batch_size
        self.buffer_size = buffer_size
        self.hidden_sizes = hidden_sizes
        self.epsilon_min = epsilon_min
        self.target_update = target_update
        self.truncation = truncation
        self.random_state = random_state

    # -- validation --------------------------------------------------------------------------
    def _validate_params(self) -> None:
        _check_int("n_episodes", self.n_episodes, 1)
        _check_unit("gamma", self.gamma)
        if not (isinstance(self.learning_rate, (int, float)) and self.learning_rate > 0
                and np.isfinite(self.learning_rate)):
            raise ValueError(f"learning_rate = {self.learning_rate!r} is invalid: expected a "
                             "finite number > 0")
        _check_int("batch_size", self.batch_size, 1)
        _check_int("buffer_size", self.buffer_size, 1)
        sizes = self.hidden_sizes
        if not (isinstance(sizes, tuple) and sizes and all(
                isinstance(s, int) and not isinstance(s, bool) and s > 0 for s in sizes)):
            raise ValueError(f"hidden_sizes = {sizes!r} is invalid: expected a non-empty "
                             "tuple of positive integers")
        _check_unit("epsilon_min", self.epsilon_min)
        if self.target_update is not None:
            _check_int("target_update", self.target_update, 0)
        if self.truncation not in TRUNCATIONS:
            raise ValueError(f"truncation = {self.truncation!r} is invalid: expected one of "
                             f"{list(TRUNCATIONS)}")

    # -- Algorithm 3 -------------------------------------------------------------------------
    def fit(self, env: UAVEnv, weights: ArrayLike | None = None, *,
            callback: TrainingCallback | None = None, callback_every: int = 100) -> "DQN":
        """Learn a greedy policy for the reward ``w . phi(s')`` (None: ``env.weights``).

        ``callback(episodes_done, returns_so_far)``, if given, is called after every
        ``callback_every`` episodes and after the last (the live training view); it does not
        change the training."""
        self._validate_params()
        reports = callback_points(self.n_episodes, callback, callback_every)
        w = resolve_weights(env, weights)
        rng = np.random.default_rng(self.random_state)
        generator = torch.Generator().manual_seed(int(rng.integers(2**63)))
        with _torch_threads(1):
            self._train(env, w, rng, generator, callback, reports)
        return self

    def _train(self, env: UAVEnv, w: NDArray[np.float64], rng: np.random.Generator,
               generator: torch.Generator, callback: TrainingCallback | None,
               reports: frozenset[int]) -> None:
        mdp = FlatMDP.from_env(env, w)
        phi = mdp.phi.astype(np.float32)  # phi(s) of every state s
        # plain Python containers: indexing them is much cheaper than indexing numpy scalars
        next_state, reward, done = mdp.next_state.tolist(), mdp.reward.tolist(), mdp.done.tolist()
        # where Q+ = R: the end of every episode, or (bootstrap) the destination only
        no_bootstrap = (mdp.done if self.truncation == "terminal" else mdp.at_destination).tolist()
        n_actions, hop_limit = mdp.n_actions, env.tables.hop_limit

        q_net = QNetwork(phi.shape[1], self.hidden_sizes, n_actions, generator)
        q_params = q_net.numpy_params()
        theta = q_net.theta.numpy()
        use_target = bool(self.target_update)
        target_theta = theta.copy() if use_target else theta  # the frozen copy, or itself
        target_params = _views_like(q_params, target_theta)
        optimizer = torch.optim.Adam([q_net.theta], lr=self.learning_rate, fused=True)
        replay = ReplayBuffer(self.buffer_size, phi.shape[1])

        n_episodes, warmup = self.n_episodes, self.n_episodes // 10
        epsilon = epsilon_schedule(n_episodes, self.epsilon_min)
        explore = (rng.random((n_episodes, hop_limit)) < epsilon[:, None]).tolist()
        random_actions = rng.integers(n_actions, size=(n_episodes, hop_limit)).tolist()
        returns = np.zeros(n_episodes)
        losses = np.full(n_episodes, np.nan)
        visited = np.full((n_episodes, hop_limit + 1), -1, dtype=np.int64)
        n_steps = 0

        for episode in range(n_episodes):
            s, path, total, loss = mdp.start, [mdp.start], 0.0, 0.0  # Reset UAV()
            for step in range(hop_limit):  # while distance < DIST_LIM and not DONE
                if explore[episode][step]:
                    a = random_actions[episode][step]
                else:
                    a = int(numpy_q_values(q_params, phi[s]).argmax())
                s_next = next_state[s][a]
                replay.add(phi[s], a, reward[s_next], phi[s_next], no_bootstrap[s_next])
                total += reward[s_next]
                path.append(s_next)
                if episode >= warmup:  # train on a random minibatch every step
                    loss += self._gradient_step(q_net, optimizer, replay, target_params, rng)
                    n_steps += 1
                    if use_target and n_steps % self.target_update == 0:
                        np.copyto(target_theta, theta)
                if done[s_next]:
                    break
                s = s_next
            returns[episode] = total
            visited[episode, :len(path)] = path
            if episode >= warmup:
                losses[episode] = loss / (len(path) - 1)
            if episode + 1 in reports:
                callback(episode + 1, returns[:episode + 1].copy())

        q_net.eval()
        self.q_network_ = q_net
        self.reward_weights_ = w
        self.episode_returns_ = returns
        self.episode_losses_ = losses
        cells, _, powers = np.unravel_index(np.maximum(visited, 0),
                                            env.tables.features.values.shape[:3])
        self.episode_cells_ = np.where(visited >= 0, cells, -1)
        self.episode_powers_ = np.where(visited >= 0, powers, -1)
        self.n_gradient_steps_ = n_steps
        self._params = q_params

    def _gradient_step(self, q_net: QNetwork, optimizer: torch.optim.Optimizer,
                       replay: ReplayBuffer, target_params: list[NDArray[np.float32]],
                       rng: np.random.Generator) -> float:
        """One Adam step on the MSE of eq. (28) over a minibatch; returns the loss."""
        obs, actions, rewards, next_obs, dones = replay.sample(self.batch_size, rng)
        next_q = numpy_q_values(target_params, next_obs).max(axis=1)
        targets = rewards + self.gamma * (1.0 - dones) * next_q  # Q+(s, a) of eq. (25)
        loss = q_net.mse_backward(torch.from_numpy(obs), torch.from_numpy(actions),
                                  torch.from_numpy(targets))
        optimizer.step()
        return loss

    # -- the learned policy ------------------------------------------------------------------
    def q_values(self, obs: ArrayLike) -> NDArray[np.float32]:
        """Q(s, .) of one observation (shape (36,)) or of many (shape (n, 36))."""
        self._check_fitted()
        return numpy_q_values(self._params, np.asarray(obs, dtype=np.float32))

    def act(self, obs: ArrayLike, info: dict[str, Any] | None = None) -> int:
        """The greedy action argmax_a Q(phi(s), a) of eq. (21)."""
        return int(self.q_values(obs).argmax())

    def _check_fitted(self) -> None:
        if not hasattr(self, "q_network_"):
            raise RuntimeError("this DQN is not fitted yet: call fit(env) or DQN.load(path)")

    # -- files -------------------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> Path:
        """Write the parameters and the trained network with ``torch.save`` (atomically)."""
        self._check_fitted()
        params = self.get_params()
        seed = params["random_state"]
        params["random_state"] = int(seed) if isinstance(seed, (int, np.integer)) else None
        # (a Generator is not a plain value: it is stored as None)
        state = {name: t.detach().clone() for name, t in self.q_network_.state_dict().items()}
        payload = {
            "format": _FILE_FORMAT, "version": _FILE_VERSION, "params": params,
            "state_dict": state,
            "reward_weights": torch.from_numpy(self.reward_weights_.copy()),
            "episode_returns": torch.from_numpy(self.episode_returns_.copy()),
            "episode_losses": torch.from_numpy(self.episode_losses_.copy()),
            "n_gradient_steps": int(self.n_gradient_steps_),
        }
        payload["sha256"] = _digest(payload)
        return atomic_write(path, lambda handle: torch.save(payload, handle))

    @classmethod
    def load(cls, path: str | os.PathLike) -> "DQN":
        """Read a file written by :meth:`save`; a damaged file raises ``ValueError``."""
        try:
            payload = torch.load(Path(path), map_location="cpu", weights_only=True)
        except FileNotFoundError:
            raise
        except Exception as exc:  # truncated zip, bad pickle opcode, forbidden global, ...
            raise ValueError(f"{path}: not a readable DQN file, truncated or damaged "
                             f"({exc})") from exc
        if not (isinstance(payload, dict) and payload.get("format") == _FILE_FORMAT):
            raise ValueError(f"{path}: not a DQN file (expected format {_FILE_FORMAT!r})")
        if payload.get("version") != _FILE_VERSION:
            raise ValueError(f"{path}: DQN file version {payload.get('version')!r} is not "
                             f"supported (expected {_FILE_VERSION})")
        if payload.get("sha256") != _digest(payload):
            raise ValueError(f"{path}: DQN file is damaged or was edited (checksum mismatch)")
        try:
            model = cls(**payload["params"])
            model._validate_params()
            state = payload["state_dict"]
            n_features = state["0.weight"].shape[1]
            n_actions = state[f"{2 * len(model.hidden_sizes)}.weight"].shape[0]
            net = QNetwork(n_features, model.hidden_sizes, n_actions)
            net.load_state_dict(state)
        except (KeyError, TypeError, ValueError, RuntimeError, IndexError) as exc:
            raise ValueError(f"{path}: inconsistent DQN file ({exc})") from exc
        net.eval()
        model.q_network_ = net
        model._params = net.numpy_params()
        model.reward_weights_ = payload["reward_weights"].numpy()
        model.episode_returns_ = payload["episode_returns"].numpy()
        model.episode_losses_ = payload["episode_losses"].numpy()
        model.n_gradient_steps_ = payload["n_gradient_steps"]
        return model


def _views_like(params: list[NDArray], flat: NDArray) -> list[NDArray]:
    """Split ``flat`` into views shaped like ``params`` (in the same order)."""
    bounds = np.cumsum([0] + [p.size for p in params])
    return [flat[a:b].reshape(p.shape) for a, b, p in zip(bounds[:-1], bounds[1:], params)]


def _digest(payload: dict[str, Any]) -> str:
    """SHA-256 of everything in a DQN file but the digest itself."""
    h = hashlib.sha256()
    for key in sorted(k for k in payload if k != "sha256"):
        value = payload[key]
        h.update(key.encode())
        if isinstance(value, dict) and key == "state_dict":
            for name in sorted(value):
                h.update(name.encode())
                h.update(value[name].numpy().tobytes())
        elif isinstance(value, torch.Tensor):
            h.update(value.numpy().tobytes())
        else:
            h.update(repr(value).encode())
    return h.hexdigest()
