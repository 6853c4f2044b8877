"""Q-learning with linear function approximation (paper section 3.2, eq. 20-26, Algorithm 2).

One linear model per joint action on the features with a bias (eq. 22),
``Q(s, a) = theta_a . [1, phi(s)]``, 36 x 6 numbers in all. Each step moves the model of the
action taken one SGD step (eq. 26) towards the TD target of eq. (24):

    Q+(s, a) = R(s')                                 if s' is the destination,
    Q+(s, a) = R(s') + gamma * max_a' Q(s', a')      otherwise,
    theta_a <- shrink(theta_a) + eta * (Q+(s, a) - theta_a . x(s)) * x(s),   x(s) = [1, phi(s)],

where ``shrink`` multiplies the feature weights (not the bias) by ``1 - eta * l2``. With
``l2 > 0`` this is exactly one ``partial_fit`` of scikit-learn's
``SGDRegressor(learning_rate="constant", eta0=eta, alpha=l2)``, the model the authors' code
keeps for every action (the test suite checks it against scikit-learn).

The authors' version keeps 36 scikit-learn regressors and spends most of its time in their
per-call overhead (about 58 steps/s); here the model is one (36, 6) array and the episodes run
on :class:`~uavirl_edu.learners.flat_mdp.FlatMDP` arrays, with the random numbers drawn in
blocks from the seeded Generator.
"""

from __future__ import annotations

import json
import os
import zipfile
from collections.abc import Iterator
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator
from sklearn.utils.validation import check_is_fitted

from .._callback import TrainingCallback, callback_points
from ..env import UAVEnv
from ..features import N_FEATURES
from ..io import atomic_write
from .flat_mdp import FlatMDP, resolve_weights

__all__ = ["ALGORITHM_2", "TRUNCATIONS", "epsilon_schedule", "exploration_draws", "QLearningLFA"]

_FORMAT = "uavirl_edu.QLearningLFA"
_VERSION = 2
_BLOCK_STEPS = 8192
"""Steps whose random numbers are drawn from the Generator in one call."""
TRUNCATIONS = ("bootstrap", "terminal")
"""TD targets of a step that cuts an episode short of the destination."""
ALGORITHM_2: dict[str, Any] = {"learning_rate": 0.001, "l2": 0.0, "epsilon_min": 0.1,
                               "max_episode_steps": "hop_limit", "truncation": "bootstrap"}
"""The paper's Algorithm 2 and Table 2 literally: ``QLearningLFA(**ALGORITHM_2)``."""


def exploration_draws(rng: np.random.Generator, n_actions: int
                      ) -> Iterator[tuple[float, int]]:
    """Endless ``(u, random action)`` pairs, one per training step: the step explores when
    ``u < epsilon``. Drawn from ``rng`` in blocks of ``_BLOCK_STEPS`` (first the uniforms,
    then the actions), so the stream does not depend on how long the episodes are."""
    while True:
        uniforms = rng.random(_BLOCK_STEPS).tolist()
        actions = rng.integers(n_actions, size=_BLOCK_STEPS).tolist()
        yield from zip(uniforms, actions)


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
    learning_rate : the SGD step size eta (alpha_S of eq. 26).
    l2 : L2 penalty: each update first shrinks the updated model's feature weights (not its
        bias) by ``1 - learning_rate * l2``, as scikit-learn's ``SGDRegressor`` does.
    epsilon_min : floor of the epsilon-greedy exploration rate; see :func:`epsilon_schedule`.
    max_episode_steps : where a training episode is cut short of the destination:
        ``"hop_limit"`` (DIST_LIM of Algorithm 2), an integer, or None (never: the episode
        runs until the destination). Past the hop limit the hop feature keeps the feature
        table's last row (phi_hops = 1), since states never count more hops than the limit.
        The greedy policy is always evaluated with the hop limit (``rollout``).
    truncation : the TD target of the step that cuts an episode: ``"bootstrap"``
        (Q+ = R(s') + gamma max Q(s'), eq. 24 as written, only the destination is terminal)
        or ``"terminal"`` (Q+ = R(s')).
    random_state : seed of the exploration (None, an int or a Generator).

    The defaults follow the authors' code except at the hop limit. Every model there is
    ``SGDRegressor(learning_rate="constant")`` (their ``inverserlSGD.py``), i.e. a constant
    step eta0 = 0.01 and an L2 penalty alpha = 1e-4 (Table 2's "alpha 0.001" reads as either;
    the paper's value stays available as ``learning_rate=0.001``), and the learner their IRL
    loop calls (``learner_lfa_ql_unlimited_dist``) lowers epsilon only to 0.65. Their warm
    start (one ``partial_fit`` per model on the source's features with target 0) leaves the
    zero weights at zero, so theta starts at zero. That learner also trains without the hop
    limit; here episodes stop at the hop limit and the step that reaches it is terminal,
    because the hop count is part of the state: no reward follows the limit.

    Chosen by measurement (apprenticeship learning, max-margin, default world and expert,
    1e4 episodes per iteration, at most 10 iterations, seeds 0-4, then 5-9 as a check): the
    paper's literal Algorithm 2 (:data:`ALGORITHM_2`) gets D < 0.1 for 0 (then 1) of 5 seeds
    and no returned policy reaches the destination; these defaults get D < 0.1 for 4 (then 3),
    a returned policy that reaches the destination for 3 (then 0), both for 2 (then 0).
    Training without the hop limit makes theta diverge whenever w rewards hovering, already
    for the loop's first w; bootstrapping at the hop limit gave D < 0.1 for 0 of 5 with every
    step size, penalty and floor tried. No setting tried meets the issue's target (both for 4
    of 5 seeds); the closest, these defaults with feature expectations discounted by 0.999 as
    in the authors' code (``ApprenticeshipLearning(gamma=0.999)``), did on seeds 0-4 but for 1
    of seeds 5-9. The price of the 0.65 floor: alone, on the expert's own reward, these
    defaults reach the destination for 0 of 5 seeds, ``ALGORITHM_2`` with
    ``learning_rate=0.01`` for 5 of 5. On the rewards that the loop visits with an exact
    planner, the greedy policy's median regret is 0.16 to 0.56 for every setting tried, above
    epsilon_IRL = 0.1: a linear Q on these five features cannot tell where the UAV is
    (notebook 05).

    Attributes
    ----------
    theta_ : (n_actions, 1 + n_features) linear models, one row per joint action.
    episode_returns_ : accumulated (undiscounted) reward of each training episode (Fig. 6).
    episode_cells_, episode_powers_ : (n_episodes, max_steps + 1) int arrays, the cell and
        power index of every state of every training episode from the start, -1 after its
        end (for the training-phase metrics of Fig. 8); max_steps is the step limit (the hop
        limit by default) or, with ``max_episode_steps=None``, the longest episode.
    weights_ : the reward weights trained on.
    """

    def __init__(self, n_episodes: int = 10_000, gamma: float = 0.99,
                 learning_rate: float = 0.01, l2: float = 1e-4, epsilon_min: float = 0.65,
                 max_episode_steps: int | str | None = "hop_limit",
                 truncation: str = "terminal",
                 random_state: int | np.random.Generator | None = None) -> None:
        self.n_episodes = n_episodes
        self.gamma = gamma
        self.learning_rate = learning_rate
        self.l2 = l2
        self.epsilon_min = epsilon_min
        self.max_episode_steps = max_episode_steps
        self.truncation = truncation
        self.random_state = random_state

    def _check_params(self) -> None:
        if not (isinstance(self.gamma, (int, float)) and 0.0 <= self.gamma <= 1.0):
            raise ValueError(f"gamma = {self.gamma!r} is invalid: expected a number in [0, 1]")
        if not (isinstance(self.learning_rate, (int, float)) and np.isfinite(self.learning_rate)
                and self.learning_rate > 0):
            raise ValueError(f"learning_rate = {self.learning_rate!r} is invalid: expected a "
                             "finite number > 0")
        if not (isinstance(self.l2, (int, float)) and 0.0 <= self.l2
                and self.learning_rate * self.l2 < 1.0):
            raise ValueError(f"l2 = {self.l2!r} is invalid: expected a number >= 0 with "
                             f"learning_rate * l2 < 1 (learning_rate = {self.learning_rate!r})")
        epsilon_schedule(self.n_episodes, self.epsilon_min)  # validates both
        steps = self.max_episode_steps
        if not (steps is None or (isinstance(steps, str) and steps == "hop_limit")
                or (isinstance(steps, (int, np.integer)) and not isinstance(steps, bool)
                    and steps >= 1)):
            raise ValueError(f"max_episode_steps = {steps!r} is invalid: expected 'hop_limit', "
                             "None or an integer >= 1")
        if steps is None and self.epsilon_min == 0:
            raise ValueError("max_episode_steps = None is invalid with epsilon_min = 0: a "
                             "greedy loop would never reach the destination (expected "
                             "epsilon_min > 0 or a step limit)")
        if self.truncation not in TRUNCATIONS:
            raise ValueError(f"truncation = {self.truncation!r} is invalid: expected one of "
                             f"{list(TRUNCATIONS)}")

    @np.errstate(over="ignore", invalid="ignore")  # a diverging theta is reported below
    def fit(self, env: UAVEnv, weights: ArrayLike | None = None, *,
            callback: TrainingCallback | None = None,
            callback_every: int = 100) -> "QLearningLFA":
        """Algorithm 2 on ``env`` with the reward ``weights . phi`` (None: ``env.weights``).

        ``callback(episodes_done, returns_so_far)``, if given, is called after every
        ``callback_every`` episodes and after the last (the live training view); it does not
        change the training. Raises ValueError when theta diverges (stops being finite)."""
        self._check_params()
        reports = callback_points(self.n_episodes, callback, callback_every)
        w = resolve_weights(env, weights)
        mdp = FlatMDP.from_env(env, w)
        x_table = np.hstack([np.ones((mdp.phi.shape[0], 1)), mdp.phi])  # [1, phi(s)] per state
        # plain Python containers: indexing them is much cheaper than indexing numpy scalars;
        # ndarray.dot is cheaper than the @ operator on these tiny arrays
        next_state, reward = mdp.next_state.tolist(), mdp.reward.tolist()
        at_destination = mdp.at_destination.tolist()
        hop_limit = env.tables.hop_limit
        limit = hop_limit if isinstance(self.max_episode_steps, str) else self.max_episode_steps
        cut_is_terminal = self.truncation == "terminal"
        gamma, rate, n_actions = float(self.gamma), float(self.learning_rate), mdp.n_actions
        shrink = 1.0 - rate * float(self.l2)
        theta = np.zeros((n_actions, x_table.shape[1]))  # = the authors' warm start
        epsilons = epsilon_schedule(self.n_episodes, self.epsilon_min).tolist()
        returns = np.zeros(self.n_episodes)
        paths: list[list[int]] = []
        draws = exploration_draws(np.random.default_rng(self.random_state), n_actions)
        for episode in range(self.n_episodes):
            epsilon, s, total, steps = epsilons[episode], mdp.start, 0.0, 0
            path = [s]
            while True:  # while distance < DIST_LIM and not done
                u, random_action = next(draws)
                x = x_table[s]
                a = random_action if u < epsilon else int(theta.dot(x).argmax())
                s_next = next_state[s][a]
                r = reward[s_next]
                steps += 1
                cut = steps == limit and not at_destination[s_next]
                if at_destination[s_next] or (cut and cut_is_terminal):
                    target = r  # eq. (24) at the destination (and at a terminal cut)
                else:
                    target = r + gamma * float(theta.dot(x_table[s_next]).max())
                error = target - float(x.dot(theta[a]))
                if shrink != 1.0:
                    theta[a, 1:] *= shrink
                theta[a] += (rate * error) * x  # eq. (26)
                total += r
                path.append(s_next)
                if at_destination[s_next] or cut:
                    break
                s = s_next
            returns[episode] = total
            paths.append(path)
            if not np.isfinite(theta).all():  # scikit-learn's SGDRegressor raises here too
                raise ValueError(f"QLearningLFA diverged in episode {episode}: theta is no "
                                 f"longer finite with learning_rate = {self.learning_rate!r} "
                                 f"and max_episode_steps = {self.max_episode_steps!r} "
                                 "(expected a smaller learning_rate or a step limit)")
            if episode + 1 in reports:
                callback(episode + 1, returns[:episode + 1].copy())
        self.theta_, self.episode_returns_, self.weights_ = theta, returns, w
        width = max(map(len, paths)) if limit is None else limit + 1
        visited = np.full((self.n_episodes, width), -1, dtype=np.int64)
        for episode, path in enumerate(paths):
            visited[episode, :len(path)] = path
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
