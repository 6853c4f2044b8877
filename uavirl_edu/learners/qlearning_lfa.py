"""Q-learning with linear function approximation (paper section 3.2, eq. 20-26, Algorithm 2).

One linear model per joint action on the features with a bias (eq. 22),
``Q(s, a) = theta_a . [1, phi(s)]``, 36 x 6 numbers in all. Each step moves the model of the
action taken one SGD step (eq. 26) towards the TD target of eq. (24):

    Q+(s, a) = R(s')                                 if s' is the destination,
    Q+(s, a) = R(s') + gamma * max_a' Q(s', a')      otherwise,
    theta_a <- theta_a + alpha * (Q+(s, a) - theta_a . x(s)) * x(s),   x(s) = [1, phi(s)].

The authors' version keeps 36 scikit-learn regressors and spends most of its time in their
per-call overhead (about 58 steps/s); here the model is one (36, 6) array and the episodes run
on :class:`~uavirl_edu.learners.flat_mdp.FlatMDP` arrays, with the random numbers drawn in
blocks from the seeded Generator.
"""

from __future__ import annotations

import json
import os
import zipfile
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator
from sklearn.utils.validation import check_is_fitted

from ..env import UAVEnv
from ..features import N_FEATURES
from ..io import atomic_write
from .flat_mdp import FlatMDP, resolve_weights

__all__ = ["epsilon_schedule", "QLearningLFA"]

_FORMAT = "uavirl_edu.QLearningLFA"
_VERSION = 1
_BLOCK_EPISODES = 1024
"""Episodes whose random numbers are drawn from the Generator in one call."""


def epsilon_schedule(n_episodes: int, epsilon_min: float = 0.1) -> NDArray[np.float64]:
    """The exploration rate of every episode, as Algorithm 2 updates it.

    epsilon starts at 1; after each episode ``e > n_episodes / 10`` it drops by
    ``1 / n_episodes`` while above ``epsilon_min``. (With the paper's 1e4 episodes it reaches
    0.1002 in the last episode.)
    """
    if not (isinstance(n_episodes, (int, np.integer)) and n_episodes >= 1):
        raise ValueError(f"n_episodes = {n_episodes!r} is invalid: expected an integer >= 1")
    if not 0.0 <= epsilon_min <= 1.0:
        raise ValueError(f"epsilon_min = {epsilon_min!r} is invalid: expected a number in "
                         "[0, 1]")
    episodes = np.arange(n_episodes)
    decays = np.maximum(episodes - 1 - n_episodes // 10, 0)  # episodes j < e with j > N/10
    return np.maximum(1.0 - decays / n_episodes, epsilon_min)


class QLearningLFA(BaseEstimator):
    """Q-learning with linear function approximation, Algorithm 2 of the paper.

    Parameters
    ----------
    n_episodes : NUM_EPS, the training episodes (paper: 1e4).
    gamma : discount of the TD target (paper: 0.99).
    alpha : SGD step size alpha_S of eq. (26) (paper: 0.001).
    epsilon_min : floor of the epsilon-greedy exploration rate (paper: 0.1); see
        :func:`epsilon_schedule`.
    random_state : seed of the exploration (None, an int or a Generator).

    Attributes
    ----------
    theta_ : (n_actions, 1 + n_features) linear models, one row per joint action.
    episode_returns_ : accumulated (undiscounted) reward of each training episode (Fig. 6).
    episode_cells_, episode_powers_ : (n_episodes, hop_limit + 1) int arrays, the cell and
        power index of every state of every training episode from the start, -1 after its
        end (for the training-phase metrics of Fig. 8).
    weights_ : the reward weights trained on.
    """

    def __init__(self, n_episodes: int = 10_000, gamma: float = 0.99, alpha: float = 0.001,
                 epsilon_min: float = 0.1,
                 random_state: int | np.random.Generator | None = None) -> None:
        self.n_episodes = n_episodes
        self.gamma = gamma
        self.alpha = alpha
        self.epsilon_min = epsilon_min
        self.random_state = random_state

    def _check_params(self) -> None:
        if not (isinstance(self.gamma, (int, float)) and 0.0 <= self.gamma <= 1.0):
            raise ValueError(f"gamma = {self.gamma!r} is invalid: expected a number in [0, 1]")
        if not (isinstance(self.alpha, (int, float)) and np.isfinite(self.alpha)
                and self.alpha > 0):
            raise ValueError(f"alpha = {self.alpha!r} is invalid: expected a finite number > 0")
        epsilon_schedule(self.n_episodes, self.epsilon_min)  # validates both

    def fit(self, env: UAVEnv, weights: ArrayLike | None = None) -> "QLearningLFA":
        """Algorithm 2 on ``env`` with the reward ``weights . phi`` (None: ``env.weights``)."""
        self._check_params()
        w = resolve_weights(env, weights)
        mdp = FlatMDP.from_env(env, w)
        x_table = np.hstack([np.ones((mdp.phi.shape[0], 1)), mdp.phi])  # [1, phi(s)] per state
        # plain Python containers: indexing them is much cheaper than indexing numpy scalars
        next_state, reward = mdp.next_state.tolist(), mdp.reward.tolist()
        at_destination, done = mdp.at_destination.tolist(), mdp.done.tolist()
        hop_limit = env.tables.hop_limit
        gamma, alpha, n_actions = float(self.gamma), float(self.alpha), mdp.n_actions
        theta = np.zeros((n_actions, x_table.shape[1]))
        epsilons = epsilon_schedule(self.n_episodes, self.epsilon_min).tolist()
        returns = np.zeros(self.n_episodes)
        visited = np.full((self.n_episodes, hop_limit + 1), -1, dtype=np.int64)
        rng = np.random.default_rng(self.random_state)
        for block in range(0, self.n_episodes, _BLOCK_EPISODES):
            size = min(_BLOCK_EPISODES, self.n_episodes - block)
            explore_draws = rng.random((size, hop_limit)).tolist()
            random_actions = rng.integers(n_actions, size=(size, hop_limit)).tolist()
            for k in range(size):
                episode = block + k
                epsilon, s, total = epsilons[episode], mdp.start, 0.0
                path = [s]
                for step in range(hop_limit):  # while distance < DIST_LIM and not done
                    x = x_table[s]
                    if explore_draws[k][step] < epsilon:
                        a = random_actions[k][step]
                    else:
                        a = int(np.argmax(theta @ x))
                    s_next = next_state[s][a]
                    r = reward[s_next]
                    if at_destination[s_next]:
                        target = r  # eq. (24) at the destination
                    else:
                        target = r + gamma * float(np.max(theta @ x_table[s_next]))
                    theta[a] += alpha * (target - float(theta[a] @ x)) * x  # eq. (26)
                    total += r
                    path.append(s_next)
                    if done[s_next]:
                        break
                    s = s_next
                returns[episode] = total
                visited[episode, :len(path)] = path
        self.theta_, self.episode_returns_, self.weights_ = theta, returns, w
        cells, _, powers = np.unravel_index(np.maximum(visited, 0),
                                            env.tables.features.values.shape[:3])
        self.episode_cells_ = np.where(visited >= 0, cells, -1)
        self.episode_powers_ = np.where(visited >= 0, powers, -1)
        return self

    # -- the greedy policy (eq. 21) ------------------------------------------------------------
    def q_values(self, obs: ArrayLike) -> NDArray[np.float64]:
        """Q(s, .) of eq. (22) for one feature vector (n_actions,) or a batch (n, n_actions)."""
        check_is_fitted(self, "theta_")
        phi = np.asarray(obs, dtype=float)
        if phi.shape[-1:] != (self.theta_.shape[1] - 1,):
            raise ValueError(f"obs of shape {phi.shape} is invalid: expected "
                             f"{self.theta_.shape[1] - 1} features in the last axis")
        return phi @ self.theta_[:, 1:].T + self.theta_[:, 0]

    def act(self, obs: NDArray[np.float32], info: dict[str, Any] | None = None) -> int:
        """The greedy joint action argmax_a Q(s, a) (eq. 21); reads only ``obs``."""
        return int(np.argmax(self.q_values(obs)))

    # -- files -------------------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> None:
        """Write the fitted model to ``path`` (.npz, atomically, no pickle)."""
        check_is_fitted(self, "theta_")
        params = self.get_params()
        if not isinstance(params["random_state"], (int, type(None))):
            params["random_state"] = None  # a Generator is not stored
        atomic_write(path, lambda handle: np.savez(
            handle, format=np.array(_FORMAT), version=np.array(_VERSION),
            params=np.array(json.dumps(params)), theta=self.theta_,
            episode_returns=self.episode_returns_, weights=self.weights_))

    @classmethod
    def load(cls, path: str | os.PathLike) -> "QLearningLFA":
        """Read a model written by :meth:`save`; a bad file raises ValueError naming it."""
        try:
            with np.load(path, allow_pickle=False) as data:
                fmt, version = str(data["format"]), int(data["version"])
                if fmt != _FORMAT:
                    raise ValueError(f"holds {fmt!r}, not a QLearningLFA model")
                if version != _VERSION:
                    raise ValueError(f"has format version {version}, expected {_VERSION}")
                model = cls(**json.loads(str(data["params"])))
                theta = np.array(data["theta"], dtype=float)
                returns = np.array(data["episode_returns"], dtype=float)
                weights = np.array(data["weights"], dtype=float)
        except FileNotFoundError:
            raise
        except (OSError, ValueError, KeyError, TypeError, EOFError, zipfile.BadZipFile,
                json.JSONDecodeError) as err:
            raise ValueError(f"{os.fspath(path)!r} is not a valid QLearningLFA file: {err}"
                             ) from err
        if theta.ndim != 2 or theta.shape[1] != 1 + N_FEATURES or weights.shape != (N_FEATURES,):
            raise ValueError(f"{os.fspath(path)!r} is not a valid QLearningLFA file: theta has "
                             f"shape {theta.shape}, expected (n_actions, {1 + N_FEATURES})")
        model.theta_, model.episode_returns_, model.weights_ = theta, returns, weights
        return model
