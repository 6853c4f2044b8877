"""Deep Q-network learner of section 3.4 (Algorithm 3), in PyTorch on the CPU, for many runs.

The network of Fig. 4 maps the five features phi(s) of eq. (11) to the 36 joint action values
Q(s, .): 5 -> 30 -> 30 -> 36, ReLU hidden layers, a linear output. It is trained on minibatches
drawn from a replay memory against the TD target of eq. (26),
``Q+(s, a) = R + gamma * max_a' Q(s', a')`` (``Q+ = R`` when the episode ends), with the loss
of eq. (29) (or the Huber loss) and Adam.

Runs. :meth:`DQN.fit_runs` trains R independent runs in lockstep, each with its own seed and
its own reward weights w_r: :class:`StackedQNetwork` holds R networks as stacked weight
tensors (R, fan_in, fan_out), so one batched forward and one ``loss.backward()`` serve them all
and one ``optimizer.step()`` moves them all. The runs' losses are summed, so no run's
gradient depends on another's; each run draws every random number from its own generator.
:meth:`DQN.fit` is the batch of one.

The training step reads as in CleanRL's ``dqn.py``::

    with torch.no_grad():
        next_q = target_network(next_obs).max(dim=2).values
        td_target = rewards + gamma * next_q * (1 - dones)      # eq. (26)
    old_val = q_network(obs).gather(2, actions)
    loss = loss_fn(old_val, td_target)                            # eq. (29)
    optimizer.zero_grad(); loss.backward(); optimizer.step()
"""

from __future__ import annotations

import contextlib
import copy
import os
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator, clone
from sklearn.utils.validation import check_is_fitted
from torch import nn

from ..callbacks import TrainingCallback, callback_points
from ..env import N_MOVES, UAVEnv
from ..features import N_FEATURES
from ..atomic_files import atomic_write
from ..loading import FileCheck, check_params, digest, plain_params, short_repr
from .flat_mdp import FlatMDP, greedy_returns, resolve_weights
from .qlearning_lfa import TRUNCATIONS, epsilon_schedule

__all__ = ["DQN", "PAPER_DQN", "LOSSES", "StackedQNetwork", "ReplayMemory",
           "exploration_rates"]

_FILE_FORMAT = "uavirl_edu.DQN"
_FILE_VERSION = 2
_BLOCK_STEPS = 1024
"""Steps whose random numbers each run draws from its generator in one call."""
LOSSES = ("mse", "huber")
"""The regression losses: eq. (29)'s mean squared error, or Huber's (smooth L1)."""

PAPER_DQN: dict[str, Any] = {
    "learning_rate": 1e-3, "batch_size": 24, "buffer_size": 10_000, "hidden_sizes": (30, 30),
    "epsilon_min": 0.1, "exploration_fraction": None, "learning_starts": None,
    "train_frequency": 1, "target_update": None, "double_q": False, "loss": "mse",
    "truncation": "bootstrap", "eval_every": None,
}
"""Algorithm 3 with Table 2's values: ``DQN(**PAPER_DQN)`` or :meth:`DQN.paper`."""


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
        layers: list[nn.Module] = []
        for weight, bias in zip(self.weights, self.biases):
            linear = nn.Linear(weight.shape[1], weight.shape[2])
            with torch.no_grad():
                linear.weight.copy_(weight[run].T)
                linear.bias.copy_(bias[run, 0])
            layers += [linear, nn.ReLU()]
        return nn.Sequential(*layers[:-1]).eval()


class ReplayMemory:
    """The replay memories of Algorithm 3 for R runs: each run's last ``capacity``
    transitions ``(s, a, R(s'), s', done)`` in a ring, states stored by their index in the
    flat MDP (``phi[s]`` is looked up when a minibatch is drawn)."""

    def __init__(self, n_runs: int, capacity: int) -> None:
        self.capacity = capacity
        self.states = np.zeros((n_runs, capacity), dtype=np.int64)
        self.actions = np.zeros((n_runs, capacity), dtype=np.int64)
        self.rewards = np.zeros((n_runs, capacity), dtype=np.float32)
        self.next_states = np.zeros((n_runs, capacity), dtype=np.int64)
        self.dones = np.zeros((n_runs, capacity), dtype=np.float32)
        self.n_added = np.zeros(n_runs, dtype=np.int64)

    def add(self, runs: NDArray[np.int64], states: NDArray, actions: NDArray, rewards: NDArray,
            next_states: NDArray, dones: NDArray) -> None:
        """One transition for each run in ``runs`` (the oldest row is overwritten first)."""
        slot = self.n_added[runs] % self.capacity
        self.states[runs, slot], self.actions[runs, slot] = states, actions
        self.rewards[runs, slot], self.next_states[runs, slot] = rewards, next_states
        self.dones[runs, slot] = dones
        self.n_added[runs] += 1

    def sample(self, uniforms: NDArray[np.float64]) -> tuple[NDArray, ...]:
        """A minibatch per run, uniformly with replacement: ``uniforms`` (R, B) in [0, 1)
        pick rows ``floor(u * size)``. Returns ``(s, a, R, s', done)``, each (R, B)."""
        size = np.minimum(self.n_added, self.capacity)
        rows = (uniforms * size[:, None]).astype(np.int64)
        runs = np.arange(len(size))[:, None]
        return (self.states[runs, rows], self.actions[runs, rows], self.rewards[runs, rows],
                self.next_states[runs, rows], self.dones[runs, rows])


def exploration_rates(n_episodes: int, epsilon_min: float,
                      exploration_fraction: float | None) -> NDArray[np.float64]:
    """epsilon of every episode: Algorithm 3's schedule (:func:`epsilon_schedule`) when
    ``exploration_fraction`` is None, else a linear decay from 1 to ``epsilon_min`` over the
    first ``exploration_fraction * n_episodes`` episodes, then ``epsilon_min``."""
    if exploration_fraction is None:
        return epsilon_schedule(n_episodes, epsilon_min)
    span = max(exploration_fraction * n_episodes, 1.0)
    return np.maximum(1.0 - (1.0 - epsilon_min) * np.arange(n_episodes) / span, epsilon_min)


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
    """Deep Q-network policy learner (section 3.4, Algorithm 3), scikit-learn style.

    The defaults are the usual stabilisers of DQN around the paper's network; ``DQN.paper()``
    (:data:`PAPER_DQN`) is Algorithm 3 with Table 2's values.

    Parameters
    ----------
    n_episodes : NUM_EPS, training episodes (paper: 1e4).
    gamma : discount factor of eq. (26) (paper: 0.99).
    learning_rate : Adam step size (paper and default: alpha = 0.001).
    batch_size : minibatch size (paper and default: 24).
    buffer_size : replay memory length (paper and default: 1e4).
    hidden_sizes : hidden layer widths (paper and default: two layers of 30).
    epsilon_min : floor of the exploration rate (paper: 0.1; default 0.05, Stable-Baselines3's
        ``exploration_final_eps``).
    exploration_fraction : None for Algorithm 3's schedule (epsilon = 1 for NUM_EPS/10
        episodes, then down by 1/NUM_EPS per episode); a fraction f for a linear decay from 1
        to ``epsilon_min`` over the first f * NUM_EPS episodes (default 0.5;
        Stable-Baselines3's ``exploration_fraction`` counts steps).
    learning_starts : environment steps before the first gradient step, at most a tenth of
        the NUM_EPS * DIST_LIM steps of the budget; None is the paper's NUM_EPS/10 episodes
        at the hop limit (default 1000 steps).
    train_frequency : environment steps per gradient step (paper: 1; default 4, as in
        Stable-Baselines3 and Mnih et al. 2015).
    target_update : None or 0 bootstraps from the network being trained, as the paper does;
        k > 0 bootstraps from a target network copied every k gradient steps (Mnih et al.
        2015; default 250, i.e. every 1000 environment steps).
    double_q : pick the bootstrap action with the online network and value it with the
        target network (van Hasselt et al. 2016; default True; paper: False).
    loss : ``"mse"`` (eq. (29), the paper) or ``"huber"`` (default; Mnih et al. 2015's
        clipped error, Stable-Baselines3's default).
    truncation : the target of the step that reaches the hop limit short of the destination:
        ``"terminal"`` (default, ``Q+ = R``: the hop count is part of the state, phi_2 of
        eq. (11), so no reward follows the limit) or ``"bootstrap"`` (Algorithm 3 as written,
        where only the destination is terminal).
    eval_every : None returns the network of the last episode (the paper); k > 0 flies the
        greedy policy from the source after every k-th episode and after the last, and
        returns the network whose flight earned the most discounted reward w . phi
        (default 20; Stable-Baselines3's ``EvalCallback`` keeping the best model).
    random_state : seed (int), ``numpy.random.Generator`` or None.

    Attributes
    ----------
    q_network_ : the trained network of Fig. 4 (``torch.nn.Sequential``).
    weights_ : the weights w of the reward w . phi(s') it was trained for.
    episode_returns_ : accumulated reward of each training episode (Fig. 8).
    episode_losses_ : mean minibatch loss of each episode (NaN while no step trained).
    episode_cells_, episode_powers_ : (n_episodes, hop_limit + 1) cells and power indices of
        the states of every training episode, -1 after its end (Fig. 9).
    n_gradient_steps_ : number of Adam steps taken.
    best_episode_ : the episode after which the returned network was kept (the last one
        when ``eval_every`` is None).
    """

    def __init__(self, n_episodes: int = 10_000, gamma: float = 0.99,
                 learning_rate: float = 1e-3, batch_size: int = 24, buffer_size: int = 10_000,
                 hidden_sizes: tuple[int, ...] = (30, 30), epsilon_min: float = 0.05,
                 exploration_fraction: float | None = 0.5, learning_starts: int | None = 1000,
                 train_frequency: int = 4, target_update: int | None = 250,
                 double_q: bool = True, loss: str = "huber", truncation: str = "terminal",
                 eval_every: int | None = 20,
                 random_state: int | np.random.Generator | None = None) -> None:
        self.n_episodes = n_episodes
        self.gamma = gamma
        self.learning_rate = learning_rate
        self.batch_size = batch_size
        self.buffer_size = buffer_size
        self.hidden_sizes = hidden_sizes
        self.epsilon_min = epsilon_min
        self.exploration_fraction = exploration_fraction
        self.learning_starts = learning_starts
        self.train_frequency = train_frequency
        self.target_update = target_update
        self.double_q = double_q
        self.loss = loss
        self.truncation = truncation
        self.eval_every = eval_every
        self.random_state = random_state

    @classmethod
    def paper(cls, **params: Any) -> "DQN":
        """Algorithm 3 with Table 2's values (:data:`PAPER_DQN`); ``params`` override them."""
        return cls(**{**PAPER_DQN, **params})

    # -- validation --------------------------------------------------------------------------
    def _validate_params(self) -> None:
        _check_int("n_episodes", self.n_episodes, 1)
        _check_unit("gamma", self.gamma)
        rate = self.learning_rate
        if isinstance(rate, bool) or not (isinstance(rate, (int, float)) and rate > 0
                                          and np.isfinite(rate)):
            raise ValueError(f"learning_rate = {rate!r} is invalid: expected a finite number > 0")
        _check_int("batch_size", self.batch_size, 1)
        _check_int("buffer_size", self.buffer_size, 1)
        sizes = self.hidden_sizes
        if not (isinstance(sizes, tuple) and sizes and all(
                isinstance(s, int) and not isinstance(s, bool) and s > 0 for s in sizes)):
            raise ValueError(f"hidden_sizes = {sizes!r} is invalid: expected a non-empty "
                             "tuple of positive integers")
        _check_unit("epsilon_min", self.epsilon_min)
        fraction = self.exploration_fraction
        if fraction is not None and (isinstance(fraction, bool) or not (
                isinstance(fraction, (int, float)) and 0.0 < fraction <= 1.0)):
            raise ValueError(f"exploration_fraction = {fraction!r} is invalid: expected None "
                             "(Algorithm 3's schedule) or a number in (0, 1]")
        if self.learning_starts is not None:
            _check_int("learning_starts", self.learning_starts, 0)
        _check_int("train_frequency", self.train_frequency, 1)
        if self.target_update is not None:
            _check_int("target_update", self.target_update, 0)
        if not isinstance(self.double_q, (bool, np.bool_)):
            raise ValueError(f"double_q = {self.double_q!r} is invalid: expected True or False")
        if self.eval_every is not None:
            _check_int("eval_every", self.eval_every, 1)
        if self.loss not in LOSSES:
            raise ValueError(f"loss = {self.loss!r} is invalid: expected one of {list(LOSSES)}")
        if self.truncation not in TRUNCATIONS:
            raise ValueError(f"truncation = {self.truncation!r} is invalid: expected one of "
                             f"{list(TRUNCATIONS)}")

    # -- Algorithm 3 -------------------------------------------------------------------------
    def fit(self, env: UAVEnv, weights: ArrayLike | None = None, *,
            callback: TrainingCallback | None = None, callback_every: int = 100) -> "DQN":
        """Learn a greedy policy for the reward ``w . phi(s')`` (None: ``env.weights``).

        ``callback(episodes_done, returns_so_far)``, if given, is called after every
        ``callback_every`` episodes and after the last (the live training view); it does not
        change the training. This is :meth:`fit_runs` with one run."""
        w = resolve_weights(env, weights)
        run_callback = None if callback is None else (
            lambda done, returns: callback(done, returns[0]))
        (fitted,) = self.fit_runs(env, w[None, :], [self.random_state], callback=run_callback,
                                  callback_every=callback_every)
        self.__dict__.update({k: v for k, v in fitted.__dict__.items() if k.endswith("_")})
        return self

    def fit_runs(self, env: UAVEnv, weights: ArrayLike,
                 random_states: Sequence[int | np.random.Generator | None], *,
                 callback: TrainingCallback | None = None,
                 callback_every: int = 100) -> list["DQN"]:
        """Train one run per row of ``weights`` (R, 5) in lockstep, run r seeded by
        ``random_states[r]``; returns R fitted clones of this learner.

        ``callback(episodes_done, returns)`` gets the episodes that every run has finished
        and their returns, an (R, episodes_done) array."""
        self._validate_params()
        w = np.atleast_2d(np.asarray(weights, dtype=float))
        if w.ndim != 2 or w.shape[0] == 0:
            raise ValueError(f"weights of shape {np.shape(weights)} is invalid: expected "
                             "(n_runs, 5) reward weights, one row per run")
        w = np.stack([resolve_weights(env, row) for row in w])
        if len(random_states) != w.shape[0]:
            raise ValueError(f"random_states has {len(random_states)} entries: expected one "
                             f"per run, {w.shape[0]}")
        reports = callback_points(self.n_episodes, callback, callback_every)
        rngs = [np.random.default_rng(seed) for seed in random_states]
        generators = [torch.Generator().manual_seed(int(rng.integers(2**63))) for rng in rngs]
        with _torch_threads(1):
            state = self._train(env, w, rngs, generators, callback, reports)
        return [self._fitted_run(run, env, w[run], random_states[run], state)
                for run in range(w.shape[0])]

    def _train(self, env: UAVEnv, w: NDArray[np.float64], rngs: list[np.random.Generator],
               generators: list[torch.Generator], callback: TrainingCallback | None,
               reports: frozenset[int]) -> dict[str, Any]:
        n_runs, n_episodes, hop_limit = w.shape[0], self.n_episodes, env.tables.hop_limit
        mdp = FlatMDP.from_env(env, w[0])
        phi = torch.from_numpy(mdp.phi.astype(np.float32))  # phi(s) of every state s
        reward = (mdp.phi @ w.T).T.astype(np.float32)  # [run, s]: w_r . phi(s)
        # where Q+ = R: the end of every episode, or (bootstrap) the destination only
        no_bootstrap = mdp.done if self.truncation == "terminal" else mdp.at_destination
        n_actions, runs = mdp.n_actions, np.arange(n_runs)

        q_network = StackedQNetwork(phi.shape[1], self.hidden_sizes, n_actions, generators)
        use_target = bool(self.target_update)
        target_network = copy.deepcopy(q_network)  # frozen between copies (if use_target)
        optimizer = torch.optim.Adam(q_network.parameters(), lr=self.learning_rate, fused=True)
        loss_fn = F.mse_loss if self.loss == "mse" else F.smooth_l1_loss
        memory = ReplayMemory(n_runs, self.buffer_size)
        epsilon = exploration_rates(n_episodes, self.epsilon_min, self.exploration_fraction)
        paper_start = n_episodes // 10 * hop_limit  # NUM_EPS/10 episodes at the hop limit
        learning_starts = (paper_start if self.learning_starts is None
                           else min(self.learning_starts, n_episodes * hop_limit // 10))

        returns = np.zeros((n_runs, n_episodes))
        losses = np.full((n_runs, n_episodes), np.nan)
        visited = np.full((n_runs, n_episodes, hop_limit + 1), -1, dtype=np.int64)
        final: list[dict[str, torch.Tensor] | None] = [None] * n_runs
        best_return = np.full(n_runs, -np.inf)
        best_episode = np.zeros(n_runs, dtype=np.int64)
        n_updates = np.zeros(n_runs, dtype=np.int64)  # gradient steps in the current episode
        updates_of_run = np.zeros(n_runs, dtype=np.int64)
        s = np.full(n_runs, mdp.start)  # Reset UAV()
        episode = np.zeros(n_runs, dtype=np.int64)
        step_in_episode = np.zeros(n_runs, dtype=np.int64)
        loss_sum = np.zeros(n_runs)
        visited[:, 0, 0] = mdp.start
        active = np.ones(n_runs, dtype=bool)
        reported, gradient_steps = 0, 0

        for t in range(n_episodes * hop_limit):  # global step: every run steps once
            if t % _BLOCK_STEPS == 0:  # each run's random numbers, in blocks
                draws = [(rng.random(_BLOCK_STEPS), rng.integers(n_actions, size=_BLOCK_STEPS),
                          rng.random((_BLOCK_STEPS, self.batch_size))) for rng in rngs]
                explore_u, random_a, batch_u = (np.stack(d) for d in zip(*draws))
            k = t % _BLOCK_STEPS
            live = runs[active]
            # epsilon-greedy action of every live run
            with torch.no_grad():
                greedy = q_network(phi[s][:, None, :])[:, 0].argmax(dim=1).numpy()
            explore = explore_u[:, k] < epsilon[np.minimum(episode, n_episodes - 1)]
            a = np.where(explore, random_a[:, k], greedy)
            s_next = mdp.next_state[s, a]
            r = reward[runs, s_next]
            memory.add(live, s[live], a[live], r[live], s_next[live],
                       no_bootstrap[s_next[live]].astype(np.float32))
            step_in_episode[live] += 1
            visited[live, episode[live], step_in_episode[live]] = s_next[live]
            returns[live, episode[live]] += r[live]

            if t >= learning_starts and (t + 1) % self.train_frequency == 0:
                loss_sum[live] += self._gradient_step(q_network, target_network, optimizer,
                                                      loss_fn, memory, batch_u[:, k], phi)[live]
                n_updates[live] += 1
                updates_of_run[live] += 1
                gradient_steps += 1
                if use_target and gradient_steps % self.target_update == 0:
                    target_network.load_state_dict(q_network.state_dict())

            ended = live[mdp.done[s_next[live]]]
            s = np.where(active, s_next, s)
            for run in ended:  # episode over: reset, or the run is done
                e = episode[run]
                if n_updates[run]:
                    losses[run, e] = loss_sum[run] / n_updates[run]
                loss_sum[run] = n_updates[run] = 0
                episode[run] += 1
                step_in_episode[run] = 0
                s[run] = mdp.start
                if episode[run] < n_episodes:
                    visited[run, episode[run], 0] = mdp.start
                else:
                    active[run] = False
                    if self.eval_every is None:
                        final[run], best_episode[run] = _run_state(q_network, run), e
            due = [run for run in ended if self.eval_every is not None and (
                episode[run] % self.eval_every == 0 or episode[run] == n_episodes)]
            if due:  # fly the greedy policies; keep each run's best network so far
                with torch.no_grad():
                    flown = greedy_returns(mdp, reward, lambda states: q_network(
                        phi[states][:, None, :])[:, 0].argmax(dim=1).numpy(), self.gamma,
                        hop_limit)
                for run in due:
                    if flown[run] > best_return[run]:
                        best_return[run], best_episode[run] = flown[run], episode[run] - 1
                        final[run] = _run_state(q_network, run)
            done_all = int(episode.min())
            if done_all > reported:
                for point in sorted(p for p in reports if reported < p <= done_all):
                    callback(point, returns[:, :point].copy())
                reported = done_all
            if not active.any():
                break
        return {"q_network": q_network, "final": final, "returns": returns, "losses": losses,
                "visited": visited, "gradient_steps": updates_of_run,
                "best_episode": best_episode}

    def _gradient_step(self, q_network: StackedQNetwork, target_network: StackedQNetwork,
                       optimizer: torch.optim.Optimizer, loss_fn: Any, memory: ReplayMemory,
                       uniforms: NDArray[np.float64], phi: torch.Tensor) -> NDArray[np.float64]:
        """One Adam step on every run's minibatch loss (eq. (29)); returns each run's loss."""
        s, a, r, s_next, done = (torch.from_numpy(x) for x in memory.sample(uniforms))
        obs, next_obs = phi[s], phi[s_next]  # (R, B, n_features)
        bootstrap_net = target_network if self.target_update else q_network
        with torch.no_grad():
            if self.double_q:
                best = q_network(next_obs).argmax(dim=2, keepdim=True)
                next_q = bootstrap_net(next_obs).gather(2, best)[..., 0]
            else:
                next_q = bootstrap_net(next_obs).max(dim=2).values
            td_target = r + self.gamma * next_q * (1.0 - done)  # Q+(s, a) of eq. (26)
        old_val = q_network(obs).gather(2, a[..., None])[..., 0]
        run_losses = loss_fn(old_val, td_target, reduction="none").mean(dim=1)
        optimizer.zero_grad()
        run_losses.sum().backward()  # each run's gradient is its own loss's
        optimizer.step()
        return run_losses.detach().numpy().astype(float)

    def _fitted_run(self, run: int, env: UAVEnv, w: NDArray[np.float64],
                    random_state: Any, state: dict[str, Any]) -> "DQN":
        model = clone(self).set_params(random_state=random_state)
        network: StackedQNetwork = state["q_network"]
        with torch.no_grad():
            single = StackedQNetwork(network.weights[0].shape[1], self.hidden_sizes,
                                     network.weights[-1].shape[2], [torch.Generator()])
            single.load_state_dict({name: value[None] for name, value in
                                    state["final"][run].items()})
        model.q_network_ = single.sequential(0)
        model.weights_ = w
        model.episode_returns_ = state["returns"][run]
        model.episode_losses_ = state["losses"][run]
        visited = state["visited"][run]
        cells, _, powers = np.unravel_index(np.maximum(visited, 0),
                                            env.tables.features.values.shape[:3])
        model.episode_cells_ = np.where(visited >= 0, cells, -1)
        model.episode_powers_ = np.where(visited >= 0, powers, -1)
        model.n_gradient_steps_ = int(state["gradient_steps"][run])
        model.best_episode_ = int(state["best_episode"][run])
        return model

    # -- the learned policy ------------------------------------------------------------------
    def q_values(self, obs: ArrayLike) -> NDArray[np.float32]:
        """Q(s, .) of one observation (shape (36,)) or of many (shape (n, 36))."""
        self._check_fitted()
        x = np.asarray(obs, dtype=np.float32)
        n_features = self.q_network_[0].in_features
        if x.shape[-1:] != (n_features,) or x.ndim > 2:
            raise ValueError(f"obs of shape {x.shape} is invalid: expected ({n_features},) or "
                             f"(n, {n_features}) features")
        if not np.isfinite(x).all():
            raise ValueError("obs is invalid: expected finite features, got NaN or inf")
        with torch.no_grad():
            return self.q_network_(torch.from_numpy(x)).numpy()

    def act(self, obs: ArrayLike, info: dict[str, Any] | None = None) -> int:
        """The greedy action argmax_a Q(phi(s), a) of eq. (24)."""
        return int(self.q_values(obs).argmax())

    def _check_fitted(self) -> None:
        check_is_fitted(self, "q_network_", msg="this DQN is not fitted yet: call fit(env) or "
                        "DQN.load(path)")

    # -- files -------------------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> Path:
        """Write the parameters and the trained network with ``torch.save`` (atomically);
        returns the path.

        The payload (format version 2): ``format``, ``version``, ``params``, ``state_dict``
        (the ``nn.Sequential``'s float32 tensors), ``reward_weights``, ``episode_returns``,
        ``episode_losses``, ``n_gradient_steps``, ``best_episode`` and ``sha256``, the
        :func:`~uavirl_edu.loading.digest` of all the others."""
        self._check_fitted()
        state = {name: t.detach().clone() for name, t in self.q_network_.state_dict().items()}
        payload: dict[str, Any] = {
            "format": _FILE_FORMAT, "version": _FILE_VERSION,
            "params": plain_params(self.get_params()),
            "state_dict": state,
            "reward_weights": torch.from_numpy(np.array(self.weights_, dtype=float)),
            "episode_returns": torch.from_numpy(np.array(self.episode_returns_, dtype=float)),
            "episode_losses": torch.from_numpy(np.array(self.episode_losses_, dtype=float)),
            "n_gradient_steps": int(self.n_gradient_steps_),
            "best_episode": int(self.best_episode_),
        }
        payload["sha256"] = digest(_as_arrays(FileCheck(path, "DQN"), payload))
        return atomic_write(path, lambda handle: torch.save(payload, handle))

    @classmethod
    def load(cls, path: str | os.PathLike) -> "DQN":
        """Read a file written by :meth:`save`, with ``torch.load(weights_only=True)``.

        A missing file raises ``FileNotFoundError``, a directory ``IsADirectoryError``; any
        other defect raises ``ValueError`` naming the file and the field: a truncated,
        corrupted or edited file (the zip's CRCs, then the checksum), another format version,
        parameters :class:`DQN` rejects, a network whose tensors are not the float32, finite
        layers of ``hidden_sizes``, and every other field's type, dtype, shape and range."""
        check = FileCheck(path, "DQN")
        check.existing_file()
        check.archive()
        try:
            payload = torch.load(check.path, map_location="cpu", weights_only=True)
        except Exception as exc:  # a bad pickle opcode, a forbidden global, a bad record, ...
            raise check.error(f"it is not a readable DQN file, truncated or damaged ({exc})"
                              ) from exc
        if not isinstance(payload, dict):
            raise check.error(f"holds a {type(payload).__name__}: not a DQN file (expected a "
                              f"dict of format {_FILE_FORMAT!r})")
        fmt, version = payload.get("format"), payload.get("version")
        if not (isinstance(fmt, str) and fmt == _FILE_FORMAT):
            raise check.error(f"= {short_repr(fmt)}: not a DQN file (expected "
                              f"{_FILE_FORMAT!r})", "format")
        if not (type(version) is int and version == _FILE_VERSION):
            raise check.error(f"says DQN file version {short_repr(version)}, which is not "
                              f"supported (expected {_FILE_VERSION})", "version")
        check.members(payload, _FILE_FIELDS, noun="fields")
        fields = _as_arrays(check, payload)
        check.checksum(fields)
        model = check_params(check, cls, payload["params"], DQN._validate_params)
        n_episodes = model.n_episodes
        net = _network(check, fields["state_dict"], model.hidden_sizes)
        model.weights_ = check.array("reward_weights", fields["reward_weights"], float,
                                            (N_FEATURES,))
        model.episode_returns_ = check.array("episode_returns", fields["episode_returns"],
                                             float, (n_episodes,))
        model.episode_losses_ = check.array("episode_losses", fields["episode_losses"], float,
                                            (n_episodes,), nan=True, low=0.0)
        model.n_gradient_steps_ = check.integer("n_gradient_steps", payload["n_gradient_steps"],
                                                low=0)
        model.best_episode_ = check.integer("best_episode", payload["best_episode"], low=0,
                                            high=n_episodes - 1)
        model.q_network_ = net
        return model


_FILE_FIELDS = ("format", "version", "params", "state_dict", "reward_weights",
                "episode_returns", "episode_losses", "n_gradient_steps", "best_episode",
                "sha256")
"""The entries of a DQN file's payload."""
_TENSOR_FIELDS = ("reward_weights", "episode_returns", "episode_losses")


def _as_arrays(check: FileCheck, payload: dict[str, Any]) -> dict[str, Any]:
    """The payload with its tensors (``state_dict``'s and the arrays') as NumPy arrays;
    ValueError naming the field when one is not a tensor NumPy can hold."""
    fields = dict(payload)
    state = payload.get("state_dict")
    if not (isinstance(state, dict) and state and all(isinstance(k, str) for k in state)):
        raise check.error(f"is a {type(state).__name__}, expected a non-empty dict of named "
                          "tensors", "state_dict")
    fields["state_dict"] = {name: _tensor_array(check, f"state_dict[{name}]", value)
                            for name, value in state.items()}
    for name in _TENSOR_FIELDS:
        fields[name] = _tensor_array(check, name, payload.get(name))
    return fields


def _tensor_array(check: FileCheck, name: str, value: object) -> NDArray[Any]:
    """A plain CPU tensor's values as a NumPy array (sharing its memory)."""
    if not isinstance(value, torch.Tensor):
        raise check.error(f"is a {type(value).__name__}, expected a tensor", name)
    try:
        return value.detach().resolve_conj().resolve_neg().numpy()
    except (TypeError, RuntimeError) as error:  # bfloat16, sparse, quantized, meta, ...
        raise check.error(f"is a {value.dtype} {value.layout} tensor NumPy cannot hold "
                          f"({error})", name) from error


def _network(check: FileCheck, state: dict[str, NDArray[Any]],
             hidden_sizes: tuple[int, ...]) -> nn.Sequential:
    """The ``nn.Sequential`` of Fig. 4 holding ``state``: Linear layers 5 -> hidden_sizes ->
    n_actions (a positive multiple of 6) with ReLUs between, float32 finite tensors."""
    n_layers = len(hidden_sizes) + 1
    names = [f"{2 * layer}.{part}" for layer in range(n_layers) for part in ("weight", "bias")]
    check.members(state, names, noun="tensors", field="state_dict")
    out = state[names[-2]]
    n_actions = out.shape[0] if out.ndim == 2 else 0
    if not (n_actions and n_actions % N_MOVES == 0):
        raise check.error(f"has shape {out.shape}, expected (n_actions, {hidden_sizes[-1]}) "
                          f"with n_actions a positive multiple of {N_MOVES}",
                          f"state_dict[{names[-2]}]")
    sizes = (N_FEATURES, *hidden_sizes, n_actions)
    layers: list[nn.Module] = []
    for layer, (fan_in, fan_out) in enumerate(zip(sizes[:-1], sizes[1:])):
        linear = nn.Linear(fan_in, fan_out)
        with torch.no_grad():
            for part, shape in (("weight", (fan_out, fan_in)), ("bias", (fan_out,))):
                name = f"{2 * layer}.{part}"
                values = check.array(f"state_dict[{name}]", state[name], np.float32, shape)
                getattr(linear, part).copy_(torch.from_numpy(values))
        layers += [linear, nn.ReLU()]
    return nn.Sequential(*layers[:-1]).eval()


def _run_state(network: StackedQNetwork, run: int) -> dict[str, torch.Tensor]:
    """A copy of run ``run``'s parameters (its slice of every stacked tensor)."""
    return {name: p[run].detach().clone() for name, p in network.state_dict().items()}
