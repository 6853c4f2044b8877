"""Deep Q-network learner of section 3.4 (Algorithm 3), in PyTorch on the CPU, for many runs.

The network of Fig. 4 maps the five features phi(s) of eq. (11) to the 36 joint action values
Q(s, .): 5 -> 30 -> 30 -> 36, ReLU hidden layers, a linear output (``observation="markov"``:
31 -> 30 -> 30 -> 36, :mod:`~uavirl_edu.sim.observations`). It is trained on minibatches
drawn from a replay memory against the TD target of eq. (26),
``Q+(s, a) = R + gamma * max_a' Q(s', a')`` (``Q+ = R`` when the episode ends), with the loss
of eq. (29) (or the Huber loss) and Adam.

Runs. :meth:`DQN.fit_runs` trains R independent runs in lockstep, each with its own seed and
its own reward weights w_r: :class:`StackedQNetwork` holds R networks as stacked weight
tensors (R, fan_in, fan_out) in one flat tensor, so that one batched forward pass serves them
all and one Adam step moves them all. No run's gradient depends on another's, and each run
draws every random number from its own generator: a run gives the same bits in a batch of any
size as alone. :meth:`DQN.fit` is the batch of one.

This module holds Algorithm 3's loop and the learned policy. The network of Fig. 4 is in
:mod:`~uavirl_edu.learners.networks`, the training step (lines 7-15) with its backward pass
written out in :mod:`~uavirl_edu.learners.training_step`, the replay memory in
:mod:`~uavirl_edu.learners.replay`, the per-episode record in
:mod:`~uavirl_edu.learners.episode_log`, the epsilon schedules and each run's random numbers in
:mod:`~uavirl_edu.learners.exploration`, ``fit`` and the parameters shared with Q-learning in
:mod:`~uavirl_edu.learners.runs`, the file in :mod:`~uavirl_edu.learners.dqn_file`. The
training step reads, as a specification, as in CleanRL's ``dqn.py``
(:meth:`DQN.td_targets`, :meth:`DQN.minibatch_losses`; the tests hold the training step of
:mod:`~uavirl_edu.learners.training_step` to it)::

    with torch.no_grad():
        next_q = target_network(next_obs).max(dim=2).values
        td_target = rewards + gamma * next_q * (1 - dones)      # eq. (26)
    old_val = q_network(obs).gather(2, actions)
    loss = loss_fn(old_val, td_target)                            # eq. (29)
    optimizer.zero_grad(); loss.backward(); optimizer.step()
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import torch
import torch.nn.functional as F
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator, clone
from sklearn.utils.validation import check_is_fitted

from .._internal.callbacks import TrainingCallback, callback_points
from .._internal.constraints import BOOLEAN, AnyOf, ConstraintLike, Interval, Options, Predicate
from ..sim.env import UAVEnv
from ..sim.observations import ObservationEncoding
from . import dqn_file
from .dqn_file import load_dqn, save_dqn
from .exploration import draw_block, exploration_rates
from ..sim.mdp import FlatMDP, greedy_returns
from .networks import StackedQNetwork, run_state, sequential_network, torch_threads
from .episode_log import EpisodeLog
from .replay import ReplayMemory
from .training_step import TrainingStep, regression_losses
from .runs import EpisodeReports, FitRunsMixin, check_obs, check_run_weights, record_episodes

__all__ = ["DQN", "PAPER_DQN", "LOSSES"]

_BLOCK_STEPS = 1024
"""Steps whose random numbers each run draws from its generator in one call."""
LOSSES = ("mse", "huber")
"""The regression losses: eq. (29)'s mean squared error, or Huber's (smooth L1)."""
_as_arrays = dqn_file._as_arrays
"""A DQN file's payload with its tensors as NumPy arrays (:mod:`~uavirl_edu.learners.dqn_file`)."""

PAPER_DQN: dict[str, Any] = {
    "learning_rate": 1e-3, "batch_size": 24, "buffer_size": 10_000, "hidden_sizes": (30, 30),
    "epsilon_min": 0.1, "exploration_fraction": None, "learning_starts": None,
    "train_frequency": 1, "target_update": None, "double_q": False, "loss": "mse",
    "truncation": "bootstrap", "eval_every": None,
}
"""Algorithm 3 with Table 2's values: ``DQN(**PAPER_DQN)`` or :meth:`DQN.paper`."""


def _is_layer_widths(sizes: object) -> bool:
    """Whether ``sizes`` is a non-empty tuple of Python integers > 0 (the hidden widths)."""
    return isinstance(sizes, tuple) and bool(sizes) and all(
        isinstance(s, int) and not isinstance(s, bool) and s > 0 for s in sizes)


class DQN(FitRunsMixin, BaseEstimator):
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
    observation : what the network reads (:mod:`~uavirl_edu.sim.observations`): ``"features"``
        (default, the paper: phi(s) of eq. (11)) or ``"markov"`` (phi(s), a one-hot of the
        cell and hops / hop_limit); the reward stays w . phi(s') of eq. (12).
    random_state : seed (int), ``numpy.random.Generator`` or None.

    Attributes
    ----------
    q_network_ : the trained network of Fig. 4 (``torch.nn.Sequential``).
    observation_encoding_ : the :class:`~uavirl_edu.sim.observations.ObservationEncoding` read.
    weights_ : the weights w of the reward w . phi(s') it was trained for.
    episode_returns_ : accumulated reward of each training episode (Fig. 8).
    episode_losses_ : mean minibatch loss of each episode (NaN while no step trained).
    episode_cells_, episode_powers_ : (n_episodes, hop_limit + 1) cells and power indices of
        the states of every training episode, -1 after its end (Fig. 9).
    n_gradient_steps_ : number of Adam steps taken.
    best_episode_ : the episode after which the returned network was kept (the last one
        when ``eval_every`` is None).
    """

    _parameter_constraints: ClassVar[Mapping[str, ConstraintLike]] = {
        **FitRunsMixin._parameter_constraints,
        "batch_size": Interval(int, 1, None, closed="left"),
        "buffer_size": Interval(int, 1, None, closed="left"),
        "hidden_sizes": Predicate(_is_layer_widths, "a non-empty tuple of positive integers"),
        "exploration_fraction": AnyOf(None, Interval(float, 0, 1, closed="right"), description=(
            "None (Algorithm 3's schedule) or a number in (0, 1]")),
        "learning_starts": AnyOf(None, Interval(int, 0, None, closed="left"),
                                 description="an integer >= 0"),
        "train_frequency": Interval(int, 1, None, closed="left"),
        "target_update": AnyOf(None, Interval(int, 0, None, closed="left"),
                               description="an integer >= 0"),
        "double_q": BOOLEAN,
        "loss": Options(LOSSES),
    }

    def __init__(self, n_episodes: int = 10_000, gamma: float = 0.99,
                 learning_rate: float = 1e-3, batch_size: int = 24, buffer_size: int = 10_000,
                 hidden_sizes: tuple[int, ...] = (30, 30), epsilon_min: float = 0.05,
                 exploration_fraction: float | None = 0.5, learning_starts: int | None = 1000,
                 train_frequency: int = 4, target_update: int | None = 250,
                 double_q: bool = True, loss: str = "huber", truncation: str = "terminal",
                 eval_every: int | None = 20, observation: str = "features",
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
        self.observation = observation
        self.random_state = random_state

    @classmethod
    def paper(cls, **params: Any) -> "DQN":
        """Algorithm 3 with Table 2's values (:data:`PAPER_DQN`); ``params`` override them."""
        return cls(**{**PAPER_DQN, **params})

    # -- Algorithm 3 -------------------------------------------------------------------------
    def fit_runs(self, env: UAVEnv, weights: ArrayLike,
                 random_states: Sequence[int | np.random.Generator | None], *,
                 callback: TrainingCallback | None = None,
                 callback_every: int = 100) -> list["DQN"]:
        """Train one run per row of ``weights`` (R, 5) in lockstep, run r seeded by
        ``random_states[r]``; returns R fitted clones of this learner.

        ``callback(episodes_done, returns)`` gets the episodes that every run has finished
        and their returns, an (R, episodes_done) array."""
        self._validate_params()
        w, seeds = check_run_weights(weights, random_states)
        reports = EpisodeReports(callback_points(self.n_episodes, callback, callback_every),
                                 callback)
        rngs = [np.random.default_rng(seed) for seed in seeds]
        generators = [torch.Generator().manual_seed(int(rng.integers(2**63))) for rng in rngs]
        with torch_threads(1):
            state = self._train(env, w, rngs, generators, reports)
        return [self._fitted_run(run, env, w[run], seeds[run], state)
                for run in range(w.shape[0])]

    def _train(self, env: UAVEnv, w: NDArray[np.float64], rngs: list[np.random.Generator],
               generators: list[torch.Generator], reports: EpisodeReports) -> dict[str, Any]:
        """Algorithm 3 for every run at once, one global step at a time."""
        n_runs, n_episodes, hop_limit = w.shape[0], self.n_episodes, env.tables.hop_limit
        mdp = FlatMDP.from_env(env, w[0])
        encoding = ObservationEncoding.of(env, self.observation)
        obs = torch.from_numpy(encoding.table(env).astype(np.float32))  # what s shows the net
        reward = (mdp.phi @ w.T).T.astype(np.float32)  # [run, s]: w_r . phi(s)
        # where Q+ = R: the end of every episode, or (bootstrap) the destination only
        no_bootstrap = (mdp.done if self.truncation == "terminal"
                        else mdp.at_destination).astype(np.float32)
        n_actions = mdp.n_actions

        q_network = StackedQNetwork(obs.shape[1], self.hidden_sizes, n_actions, generators)
        training_step = TrainingStep(q_network, obs, gamma=self.gamma, loss=self.loss,
                                     learning_rate=self.learning_rate,
                                     target_update=self.target_update, double_q=self.double_q)
        memory = ReplayMemory(n_runs, self.buffer_size, mdp.next_state, reward, no_bootstrap)
        epsilon = exploration_rates(n_episodes, self.epsilon_min, self.exploration_fraction)
        paper_start = n_episodes // 10 * hop_limit  # NUM_EPS/10 episodes at the hop limit
        learning_starts = (paper_start if self.learning_starts is None
                           else min(self.learning_starts, n_episodes * hop_limit // 10))
        log = EpisodeLog(n_runs, n_episodes, hop_limit, mdp.start, mdp.done, reward)
        obs_array = obs.numpy()
        greedy = lambda states: q_network.greedy_actions(obs_array[states])  # noqa: E731

        final: list[dict[str, torch.Tensor] | None] = [None] * n_runs
        best_return = np.full(n_runs, -np.inf)
        best_episode = np.zeros(n_runs, dtype=np.int64)
        s = np.full(n_runs, mdp.start)  # Reset UAV()
        episode = np.zeros(n_runs, dtype=np.int64)  # episodes finished (a finished run steps on)
        explore_rate = epsilon[episode]
        reached = np.zeros((_BLOCK_STEPS, n_runs), dtype=np.int64)  # this block's steps
        td_errors = np.zeros((_BLOCK_STEPS, n_runs, self.batch_size), dtype=np.float32)
        trained = np.zeros(_BLOCK_STEPS, dtype=bool)
        gradient_steps = 0

        def write_block(n_steps: int) -> None:
            losses = regression_losses(td_errors[:n_steps], self.loss)  # (n_steps, R)
            log.write(reached[:n_steps].T, np.broadcast_to(trained[:n_steps], (n_runs, n_steps)),
                      losses.T)
            reports.update(np.minimum(log.episode, n_episodes), log.returns)

        for t in range(n_episodes * hop_limit):  # global step: every run steps once
            k = t % _BLOCK_STEPS
            if k == 0:  # each run's random numbers, in blocks; the last block recorded
                if t:
                    write_block(_BLOCK_STEPS)
                draws = [draw_block(rng, n_actions, _BLOCK_STEPS, self.batch_size)
                         for rng in rngs]
                explore_u, random_a, batch_u = (np.stack(d, axis=1) for d in zip(*draws))
                trained[:] = False
            # epsilon-greedy action of every run
            a = np.where(explore_u[k] < explore_rate, random_a[k], greedy(s))
            memory.add(s, a)
            s_next = mdp.next_state[s, a]
            reached[k] = s_next

            if t >= learning_starts and (t + 1) % self.train_frequency == 0:
                td_errors[k] = training_step(memory.sample(batch_u[k]))
                trained[k] = True
                gradient_steps += 1
                if training_step.use_target and gradient_steps % self.target_update == 0:
                    training_step.copy_target()

            ended = mdp.done[s_next]
            s = np.where(ended, mdp.start, s_next)
            if not ended.any():
                continue
            episode += ended  # episode over: reset, or the run is done
            explore_rate = epsilon[np.minimum(episode, n_episodes - 1)]
            last = ended & (episode == n_episodes)
            if self.eval_every is None:
                for run in np.flatnonzero(last):
                    final[run], best_episode[run] = run_state(q_network, run), n_episodes - 1
            else:  # fly the greedy policies; keep each run's best network so far
                due = np.flatnonzero(ended & (episode <= n_episodes) & (
                    (episode % self.eval_every == 0) | last))
                if due.size:
                    flown = greedy_returns(mdp, reward, greedy, self.gamma, hop_limit)
                    for run in due[flown[due] > best_return[due]]:
                        best_return[run], best_episode[run] = flown[run], episode[run] - 1
                        final[run] = run_state(q_network, run)
            if episode.min() >= n_episodes:
                break
        write_block(k + 1)
        return {"final": final, "returns": log.returns, "losses": log.losses,
                "encoding": encoding, "visited": log.visited,
                "gradient_steps": log.gradient_steps, "best_episode": best_episode}

    def td_targets(self, q_network: StackedQNetwork, target_network: StackedQNetwork,
                   rewards: torch.Tensor, next_obs: torch.Tensor,
                   dones: torch.Tensor) -> torch.Tensor:
        """The TD targets Q+(s, a) of eq. (26), (R, B), of the minibatch with rewards,
        next observations phi(s') and ``dones`` (1 where Q+ = R): ``R + gamma * (1 - done) *
        Q_b(s', a')`` with Q_b the target network when ``target_update`` (else the network
        being trained) and a' its argmax, or the online network's argmax with ``double_q``."""
        bootstrap_net = target_network if self.target_update else q_network
        with torch.no_grad():
            if self.double_q:
                best = q_network(next_obs).argmax(dim=2, keepdim=True)
                next_q = bootstrap_net(next_obs).gather(2, best)[..., 0]
            else:
                next_q = bootstrap_net(next_obs).max(dim=2).values
            return rewards + self.gamma * next_q * (1.0 - dones)

    def minibatch_losses(self, q_network: StackedQNetwork, target_network: StackedQNetwork,
                         batch: Sequence[torch.Tensor], observations: torch.Tensor
                         ) -> tuple[torch.Tensor, torch.Tensor]:
        """The TD targets (R, B) of eq. (26) and each run's minibatch loss (R,), eq. (29) or
        Huber's, for ``batch = (s, a, R, s', done)`` (flat states, each (R, B)) and the
        ``observations`` of every state. The losses keep their graph (for ``backward``)."""
        s, a, r, s_next, done = batch
        obs, next_obs = observations[s], observations[s_next]  # (R, B, observation size)
        td_target = self.td_targets(q_network, target_network, r, next_obs, done)
        old_val = q_network(obs).gather(2, a[..., None])[..., 0]
        loss_fn = F.mse_loss if self.loss == "mse" else F.smooth_l1_loss
        return td_target, loss_fn(old_val, td_target, reduction="none").mean(dim=1)

    def _fitted_run(self, run: int, env: UAVEnv, w: NDArray[np.float64],
                    random_state: Any, state: dict[str, Any]) -> "DQN":
        model = clone(self).set_params(random_state=random_state)
        model.q_network_ = sequential_network(state["final"][run])
        model.observation_encoding_ = state["encoding"]
        model.weights_ = w
        model.episode_returns_ = state["returns"][run]
        model.episode_losses_ = state["losses"][run]
        record_episodes(model, env, state["visited"][run])
        model.n_gradient_steps_ = int(state["gradient_steps"][run])
        model.best_episode_ = int(state["best_episode"][run])
        return model

    # -- the learned policy ------------------------------------------------------------------
    def q_values(self, obs: ArrayLike) -> NDArray[np.float32]:
        """Q(s, .) of one observation the network reads (shape (36,)) or of many (n, 36)."""
        self._check_fitted()
        x = check_obs(obs, self.q_network_[0].in_features, np.float32,
                      what=self.observation_encoding_.kind)
        with torch.no_grad():
            return self.q_network_(torch.from_numpy(x)).numpy()

    def act(self, obs: ArrayLike, info: dict[str, Any] | None = None) -> int:
        """The greedy action argmax_a Q(s, a) of eq. (24); a Markov learner also takes the
        features of a bare ``UAVEnv`` with its ``info`` (``ObservationEncoding.from_step``)."""
        self._check_fitted()
        return int(self.q_values(self.observation_encoding_.from_step(obs, info)).argmax())

    def _check_fitted(self) -> None:
        check_is_fitted(self, "q_network_", msg="this DQN is not fitted yet: call fit(env) or "
                        "DQN.load(path)")

    # -- files -------------------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> Path:
        """Write the parameters and the trained network with ``torch.save`` (atomically, the
        layout :data:`~uavirl_edu.learners.dqn_file.DQN_FILE`, signed by ``sha256``); returns
        the path."""
        self._check_fitted()
        return save_dqn(self, path)

    @classmethod
    def load(cls, path: str | os.PathLike) -> "DQN":
        """Read a file written by :meth:`save`, with ``torch.load(weights_only=True)``.

        A missing file raises ``FileNotFoundError``, a directory ``IsADirectoryError``; any
        other defect (truncated, corrupted or edited bytes, another format version, rejected
        parameters, a tensor of the wrong dtype, shape or range) raises ``ValueError`` naming
        the file and the field."""
        return load_dqn(cls, path)
