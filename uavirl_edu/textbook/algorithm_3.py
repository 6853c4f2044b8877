"""Algorithm 3, the deep Q-network of section 3.4, as textbook code: one run, top to bottom.

It reads beside the paper's pseudo-code, numbered as printed; lines 2 and 4 ("...") are
Algorithm 2's (reset the UAV; act epsilon-greedily, fly, compute the reward)::

     1  while episode < NUM_EPS                    11          Q+(s, a) = R(s)
     2      ...                                    12        else
     3      while distance < DIST_LIM & not DONE   13          Q+(s, a) = R(s) + gamma max Q(s',.)
     4          ...                                14        y_train = batch[Q+(s, a)]
     5          collect features, actions, reward  15      model_DQN.fit(x_train, y_train)
     6          if episode > NUM_EPS/10            16    distance += 1
     7            batch = random.sample(replay, B) 17  if epsilon > 0.1 & episode > NUM_EPS/10
     8            for all data in batch            18    epsilon -= 1/NUM_EPS
     9              x_train = batch[features]      19  episode += 1
    10              if new location = DESTINATION  20  return DQN Model

Lines 7-15 are one training step, as in CleanRL's ``dqn.py``. A target network (copied every
``target_update`` gradient steps; 0: none, as in Algorithm 3) and Double DQN are parameters.
The engine :class:`uavirl_edu.learners.dqn.DQN` is tested against this file at R = 1.
"""

from __future__ import annotations

import copy
import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch
import torch.nn.functional as F
from numpy.typing import ArrayLike, NDArray
from torch import nn

from ..sim.env import UAVEnv
from ..sim.observations import MarkovObservation
from .arguments import check_dqn_arguments

__all__ = ["ReplayMemory", "q_network", "training_step", "GreedyDQN", "dqn"]


class ReplayMemory:
    """The last ``capacity`` transitions ``(phi(s), a, R, phi(s'), done)`` in a ring (line 5)."""

    def __init__(self, capacity: int, n_features: int) -> None:
        self.obs = np.zeros((capacity, n_features), np.float32)
        self.next_obs = np.zeros((capacity, n_features), np.float32)
        self.actions, self.rewards = np.zeros(capacity, np.int64), np.zeros(capacity, np.float32)
        self.dones, self.n_added = np.zeros(capacity, np.float32), 0

    def __repr__(self) -> str:  # a notebook shows it without a memory address
        return f"ReplayMemory(capacity={self.actions.size}, n_added={self.n_added})"

    def add(self, obs: ArrayLike, action: int, reward: float, next_obs: ArrayLike,
            done: bool) -> None:
        row = self.n_added % self.actions.size  # once full, the oldest row goes first
        self.obs[row], self.actions[row], self.rewards[row] = obs, action, reward
        self.next_obs[row], self.dones[row] = next_obs, done
        self.n_added += 1

    def sample(self, rng: np.random.Generator, batch_size: int) -> tuple[torch.Tensor, ...]:
        """Line 7: ``batch_size`` rows drawn uniformly, as tensors (with replacement, where
        the paper's ``random.sample`` draws without: the rows of a minibatch are independent)."""
        rows = rng.integers(min(self.n_added, self.actions.size), size=batch_size)
        return tuple(torch.from_numpy(column[rows]) for column in
                     (self.obs, self.actions, self.rewards, self.next_obs, self.dones))


def q_network(n_features: int = 5, hidden_sizes: tuple[int, ...] = (30, 30),
              n_actions: int = 36, generator: torch.Generator | None = None) -> nn.Sequential:
    """The network of Fig. 4 (ReLU hidden layers, linear output Q(s, .)), drawn from
    ``generator`` by ``nn.Linear``'s rule U(+-1/sqrt(fan_in)), W as (fan_in, fan_out)."""
    sizes, layers = (n_features, *hidden_sizes, n_actions), []
    for fan_in, fan_out in zip(sizes[:-1], sizes[1:]):
        linear, bound = nn.utils.skip_init(nn.Linear, fan_in, fan_out), 1 / np.sqrt(fan_in)
        with torch.no_grad():
            linear.weight.copy_(torch.empty(fan_in, fan_out).uniform_(-bound, bound,
                                                                      generator=generator).T)
            linear.bias.uniform_(-bound, bound, generator=generator)
        layers += [linear, nn.ReLU()]
    return nn.Sequential(*layers[:-1])


def training_step(memory: ReplayMemory, rng: np.random.Generator, q_network: nn.Module,
                  target_network: nn.Module, optimizer: torch.optim.Optimizer,
                  batch_size: int, gamma: float, double_q: bool = False) -> float:
    """Lines 7-15: one Adam step on a minibatch's loss (eq. (29)); returns the loss."""
    obs, actions, rewards, next_obs, dones = memory.sample(rng, batch_size)  # line 7
    with torch.no_grad():  # lines 10-13, eq. (26): Q+ = R where done, else bootstrap
        picker = q_network if double_q else target_network  # Double DQN: online picks a'
        best = picker(next_obs).argmax(dim=1, keepdim=True)
        next_q = target_network(next_obs).gather(1, best).squeeze(1)  # max_a' Q_target(s', a')
        td_target = rewards + gamma * next_q * (1.0 - dones)
    old_val = q_network(obs).gather(1, actions[:, None]).squeeze(1)  # Q(s, a), line 9
    loss = F.mse_loss(old_val, td_target)  # eq. (29)
    optimizer.zero_grad()  # line 15: model_DQN.fit
    loss.backward()
    optimizer.step()
    return float(loss.detach())


@dataclass(frozen=True, eq=False)
class GreedyDQN:
    """Line 20: the greedy network (eq. (24)), its weights, returns (Fig. 8), what it read."""

    q_network: nn.Sequential
    weights_: NDArray[np.float64]
    episode_returns: NDArray[np.float64]
    observation: str = "features"

    def q_values(self, obs: ArrayLike) -> NDArray[np.float32]:
        with torch.no_grad():
            return self.q_network(torch.as_tensor(np.asarray(obs, dtype=np.float32))).numpy()

    def act(self, obs: ArrayLike, info: dict | None = None) -> int:
        return int(self.q_values(obs).argmax())


def dqn(env: UAVEnv, *, n_episodes: int = 1000, gamma: float = 0.99,
        learning_rate: float = 1e-3, batch_size: int = 24, buffer_size: int = 10_000,
        hidden_sizes: tuple[int, ...] = (30, 30), epsilon_min: float = 0.1,
        learning_starts: int | None = None, train_frequency: int = 1, target_update: int = 0,
        double_q: bool = False, random_state: int | np.random.Generator | None = None,
        step: Callable[..., float] | None = None) -> GreedyDQN:
    """Algorithm 3 on ``env``'s reward, one run seeded by ``random_state``; ``learning_starts``
    in environment steps (None: NUM_EPS/10 episodes at the hop limit); ``step(memory, rng,
    q_network, target_network, optimizer, batch_size, gamma)`` replaces :func:`training_step`;
    the network reads what ``env`` returns (``MarkovObservation(env)``: the cell too)."""
    check_dqn_arguments(n_episodes=n_episodes, batch_size=batch_size, buffer_size=buffer_size,
                        learning_starts=learning_starts, train_frequency=train_frequency,
                        target_update=target_update, hidden_sizes=hidden_sizes, gamma=gamma,
                        epsilon_min=epsilon_min, learning_rate=learning_rate)
    uav_env = env.unwrapped  # the weights and the hop limit, under any observation wrapper
    if uav_env.weights is None:
        raise ValueError("env.weights = None is invalid: expected weights, env.set_weights(w)")
    step = step or functools.partial(training_step, double_q=double_q)
    rng = np.random.default_rng(random_state)  # exploration and minibatches
    generator = torch.Generator().manual_seed(int(rng.integers(2**63)))  # initial weights
    n_features, n_actions = env.observation_space.shape[0], int(env.action_space.n)
    network = q_network(n_features, hidden_sizes, n_actions, generator)
    target_network = copy.deepcopy(network) if target_update else network
    optimizer = torch.optim.Adam(network.parameters(), lr=learning_rate)
    memory = ReplayMemory(buffer_size, n_features)
    starts = n_episodes // 10 * uav_env.config.hop_limit if learning_starts is None else \
        learning_starts
    epsilon, global_step, gradient_steps, returns = 1.0, 0, 0, np.zeros(n_episodes)
    for episode in range(n_episodes):  # line 1
        (obs, _), done = env.reset(), False  # line 2: Reset UAV()
        while not done:  # line 3: the environment truncates at DIST_LIM
            if rng.random() < epsilon:  # line 4: epsilon-greedy, as in Algorithm 2
                action = int(rng.integers(n_actions))
            else:
                with torch.no_grad():
                    action = int(network(torch.from_numpy(obs)[None]).argmax())
            next_obs, reward, terminated, truncated, _ = env.step(action)
            memory.add(obs, action, reward, next_obs, terminated)  # line 5; line 10: done
            returns[episode] += reward
            obs, done = next_obs, terminated or truncated
            # line 6 counts episodes (NUM_EPS/10 of them); here, the steps of as many flights
            # to the hop limit, so that learning_starts can be set in steps, as in CleanRL
            if global_step >= starts and (global_step + 1) % train_frequency == 0:
                step(memory, rng, network, target_network, optimizer, batch_size, gamma)
                gradient_steps += 1
                if target_update and gradient_steps % target_update == 0:
                    target_network.load_state_dict(network.state_dict())
            global_step += 1  # line 16: distance += 1
        if epsilon > epsilon_min and episode > n_episodes / 10:  # lines 17-18
            epsilon -= 1 / n_episodes
    reads = "markov" if isinstance(env, MarkovObservation) else "features"
    return GreedyDQN(network.eval(), np.array(uav_env.weights, float), returns, reads)  # line 20
