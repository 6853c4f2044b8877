"""Q-learning with linear function approximation (paper section 3.3, eqs. (25)-(28), Algorithm 2).

One linear model per joint action on a feature map of the observation (eq. (25)),
``Q(s, a) = theta_a . x(s)``. Each step moves the model of the action taken one SGD step on
the loss of eq. (27) towards the TD target of eq. (26):

    Q+(s, a) = R(s')                                 if s' is the destination,
    Q+(s, a) = R(s') + gamma * max_a' Q(s', a')      otherwise,
    theta_a <- shrink(theta_a) + eta * (Q+(s, a) - theta_a . x(s)) * x(s)      (eq. (28)),

where ``shrink`` multiplies the weights past the bias by ``1 - eta * l2``. The feature map is
:mod:`~uavirl_edu.learners.basis`: ``basis="raw"`` is the paper's ``x(s) = [1, phi(s)]``
(36 x 6 numbers; with ``l2 > 0`` one step is exactly one ``partial_fit`` of scikit-learn's
``SGDRegressor(learning_rate="constant", eta0=eta, alpha=l2)``, the model the authors' code
keeps for every action, checked by the test suite), ``basis="onehot"`` one indicator per
distinct observation of the world (a table over what the UAV observes). What ``x`` is built
from is ``observation`` (:mod:`~uavirl_edu.sim.observations`): the features phi(s) of eq. (11)
(the paper's), or the Markov observation (phi(s), a one-hot of the cell and hops /
hop_limit), over which ``"onehot"`` is a table over the states (cell, hops, power) and
``"raw"`` is ``[1, observation]``; the reward stays w . phi(s') of eq. (12).

:meth:`QLearningLFA.fit_runs` trains R independent runs in lockstep on
:class:`~uavirl_edu.sim.mdp.FlatMDP` arrays with a leading runs axis (each run
restarts when its own episode ends, like a Gymnasium vector environment); ``fit`` is the case
R = 1. Each run draws its exploration from its own seeded Generator in blocks, so a run gives
the same bits in a batch as alone. The epsilon schedule is in
:mod:`~uavirl_edu.learners.exploration`, the file in :mod:`~uavirl_edu.learners.qlearning_file`.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator, clone
from sklearn.utils.validation import check_is_fitted

from .._internal.callbacks import callback_points
from .._internal.checks import is_number
from .._internal.constraints import ConstraintLike, Interval, Options, Relation
from ..sim.env import UAVEnv
from ..sim.observations import ObservationEncoding
from .basis import BASIS, basis_table, distinct_observations, fit_basis, has_bias, transform
from .exploration import draw_block, epsilon_schedule
from ..sim.mdp import FlatMDP, greedy_returns
from .qlearning_file import QLEARNING_FILE, load_qlearning, save_qlearning
from .runs import (EpisodeReports, FitRunsMixin, check_obs, check_run_weights, due_flights,
                   record_episodes)

__all__ = ["ALGORITHM_2", "AUTHORS_CODE", "exploration_draws", "QLearningLFA"]

_VERSION = QLEARNING_FILE.version
"""Version of the file layout written by :meth:`QLearningLFA.save`."""
_BLOCK_STEPS = 8192
"""Steps whose random numbers are drawn from the Generator in one call."""
ALGORITHM_2: dict[str, Any] = {"learning_rate": 0.001, "l2": 0.0, "epsilon_min": 0.1,
                               "max_episode_steps": "hop_limit", "truncation": "bootstrap",
                               "basis": "raw", "eval_every": None}
"""The paper's Algorithm 2 and Table 2 literally: ``QLearningLFA(**ALGORITHM_2)``."""
AUTHORS_CODE: dict[str, Any] = {"learning_rate": 0.01, "l2": 1e-4, "epsilon_min": 0.65,
                                "basis": "raw", "eval_every": None}
"""The authors' code (``inverserlSGD.py``, ``learner_lfa_ql_unlimited_dist``): 36
``SGDRegressor(learning_rate="constant")`` models (eta0 = 0.01, alpha = 1e-4), epsilon lowered
only to 0.65; their episodes also run past the hop limit (``max_episode_steps=None``)."""


def exploration_draws(rng: np.random.Generator, n_actions: int
                      ) -> Iterator[tuple[float, int]]:
    """Endless ``(u, random action)`` pairs, one per training step: the step explores when
    ``u < epsilon``. Drawn from ``rng`` in blocks of ``_BLOCK_STEPS`` (:func:`draw_block`:
    first the uniforms, then the actions), so the stream does not depend on how long the
    episodes are. Each run of :meth:`QLearningLFA.fit_runs` draws exactly this stream."""
    while True:
        uniforms, actions = draw_block(rng, n_actions, _BLOCK_STEPS)
        yield from zip(uniforms.tolist(), actions.tolist())


class QLearningLFA(FitRunsMixin, BaseEstimator):
    """Q-learning with linear function approximation, Algorithm 2 of the paper.

    Parameters
    ----------
    n_episodes : NUM_EPS, the training episodes (paper: 1e4).
    gamma : discount of the TD target (paper: 0.99).
    learning_rate : the SGD step size eta (alpha_S of eq. (28)).
    l2 : L2 penalty: each update first shrinks the updated model's weights past the bias by
        ``1 - learning_rate * l2``, as scikit-learn's ``SGDRegressor`` does.
    epsilon_min : floor of the epsilon-greedy exploration rate; see :func:`epsilon_schedule`.
    max_episode_steps : where a training episode is cut short of the destination:
        ``"hop_limit"`` (DIST_LIM of Algorithm 2), an integer, or None (never: the episode
        runs until the destination). Past the hop limit the hop feature keeps the feature
        table's last row (phi_hops = 1), since states never count more hops than the limit.
        The greedy policy is always evaluated with the hop limit (``rollout``).
    truncation : the TD target of the step that cuts an episode: ``"bootstrap"``
        (Q+ = R(s') + gamma max Q(s'), eq. (26) as written, only the destination is terminal)
        or ``"terminal"`` (Q+ = R(s')).
    basis : the feature map x of eq. (25): ``"raw"`` (``[1, phi]``, the paper's), ``"onehot"``
        (one indicator per distinct observation of the env's feature table), or a
        scikit-learn transformer (cloned, fitted on those distinct observations, ``x = [1,
        transform(phi)]``); see :mod:`~uavirl_edu.learners.basis`.
    eval_every : None returns the model of the last episode (the paper); k > 0 flies the
        greedy policy from the source after every k-th episode and after the last, and
        returns the model whose flight earned the most discounted reward w . phi.
    observation : what the basis reads (:mod:`~uavirl_edu.sim.observations`): ``"features"``
        (phi(s) of eq. (11), the paper's) or ``"markov"`` (phi(s), a one-hot of the cell and
        hops / hop_limit).
    random_state : seed of the exploration (None, an int or a Generator).

    Defaults, one line each (:data:`ALGORITHM_2` is the paper's literal Algorithm 2,
    :data:`AUTHORS_CODE` the authors' learner):

    - n_episodes = 1e4, gamma = 0.99, epsilon_min = 0.1: Table 2 and Algorithm 2.
    - max_episode_steps = "hop_limit": DIST_LIM of Algorithm 2.
    - truncation = "terminal": the hop count is part of the state, no reward follows the limit.
    - basis = "onehot", learning_rate = 1.0, l2 = 0: tabular Q-learning on the observations
      with the full step of a deterministic MDP (chapter 05 measures the alternatives).
      A dense basis needs a step below 2 / ||x||^2 (``basis="raw"`` diverges at 1.0: use
      :data:`ALGORITHM_2` or :data:`AUTHORS_CODE`, or e.g. ``learning_rate=0.01``).
    - eval_every = 20: the best of the greedy flights, as Stable-Baselines3's ``EvalCallback``
      keeps the best model.
    - observation = "features": the paper's input, eq. (11).

    Attributes
    ----------
    theta_ : (n_actions, n_columns) linear models, one row per joint action (n_columns = 6
        for ``"raw"``, the number of distinct observations for ``"onehot"``).
    episode_returns_ : accumulated (undiscounted) reward of each training episode (Fig. 7).
    episode_cells_, episode_powers_ : (n_episodes, max_steps + 1) int arrays, the cell and
        power index of every state of every training episode from the start, -1 after its
        end (for the training-phase metrics of Fig. 9); max_steps is the step limit (the hop
        limit by default) or, with ``max_episode_steps=None``, the longest episode.
    weights_ : the reward weights trained on.
    basis_ : the fitted feature map (a scikit-learn transformer); ``basis_observations_``:
        the distinct observations it was fitted on.
    observation_encoding_ : the :class:`~uavirl_edu.sim.observations.ObservationEncoding` the
        basis reads (its kind, and the cells and hop limit of the world it was trained on).
    """

    _parameter_constraints: ClassVar[Mapping[str, ConstraintLike]] = {
        **FitRunsMixin._parameter_constraints,
        "max_episode_steps": [Options(("hop_limit",)), None,
                              Interval(int, 1, None, closed="left")],
        "basis": BASIS,
    }
    _parameter_relations: ClassVar[tuple[Relation, ...]] = (
        Relation(("l2", "learning_rate"),
                 lambda l2, learning_rate: is_number(l2) and 0 <= l2 and learning_rate * l2 < 1,
                 "l2 = {l2!r} is invalid: expected a number >= 0 with learning_rate * l2 < 1 "
                 "(learning_rate = {learning_rate!r})"),
        Relation(("max_episode_steps", "epsilon_min"),
                 lambda steps, epsilon_min: steps is not None or epsilon_min > 0,
                 "max_episode_steps = None is invalid with epsilon_min = 0: a greedy loop would "
                 "never reach the destination (expected epsilon_min > 0 or a step limit)"),
    )

    def __init__(self, n_episodes: int = 10_000, gamma: float = 0.99,
                 learning_rate: float = 1.0, l2: float = 0.0, epsilon_min: float = 0.1,
                 max_episode_steps: int | str | None = "hop_limit",
                 truncation: str = "terminal", basis: str | Any = "onehot",
                 eval_every: int | None = 20, observation: str = "features",
                 random_state: int | np.random.Generator | None = None) -> None:
        self.n_episodes = n_episodes
        self.gamma = gamma
        self.learning_rate = learning_rate
        self.l2 = l2
        self.epsilon_min = epsilon_min
        self.max_episode_steps = max_episode_steps
        self.truncation = truncation
        self.basis = basis
        self.eval_every = eval_every
        self.observation = observation
        self.random_state = random_state

    @np.errstate(over="ignore", invalid="ignore")  # a diverging theta is reported below
    def fit_runs(self, env: UAVEnv, weights: ArrayLike, random_states: Sequence[Any], *,
                 callback: Callable[[int, NDArray[np.float64]], None] | None = None,
                 callback_every: int = 100) -> list["QLearningLFA"]:
        """R independent runs of Algorithm 2 in lockstep: run r trains on the reward
        ``weights[r] . phi`` with the exploration seed ``random_states[r]``.

        ``weights`` is (R, 5) and ``random_states`` a sequence of R seeds (int, None or a
        Generator). Every step moves all unfinished runs at once on the
        :class:`~uavirl_edu.sim.mdp.FlatMDP` arrays; a run starts its next episode
        as soon as its own ends and stops after ``n_episodes``, so run r gives bit for bit
        what it gives alone. Returns R fitted clones of this estimator, clone r with
        ``random_state = random_states[r]``. ``callback(episodes_done, returns_so_far)``, if
        given, is called when the fewest episodes done by any run reaches a multiple of
        ``callback_every`` and ``n_episodes``, with ``returns_so_far`` the (R, episodes_done)
        returns of those episodes. Raises ValueError naming the run when its theta diverges.
        """
        self._validate_params()
        reports = EpisodeReports(callback_points(self.n_episodes, callback, callback_every),
                                 callback)
        w_runs, seeds = check_run_weights(weights, random_states)
        n_runs = len(seeds)
        mdp = FlatMDP.from_env(env, w_runs[0])
        encoding = ObservationEncoding.of(env, self.observation)
        seen = encoding.table(env)  # what the basis reads in every state: phi(s), or Markov
        observations = distinct_observations(seen)
        fitted = fit_basis(self.basis, observations)
        table = basis_table(fitted, seen, self.basis)
        columns, values = table.columns, table.values
        reward = np.stack([mdp.phi @ w for w in w_runs])  # (R, n_states), one run at a time
        next_state, at_destination = mdp.next_state, mdp.at_destination
        hop_limit = env.tables.hop_limit
        limit = hop_limit if isinstance(self.max_episode_steps, str) else self.max_episode_steps
        cut_is_terminal = self.truncation == "terminal"
        gamma, rate, n_actions = float(self.gamma), float(self.learning_rate), mdp.n_actions
        shrink = 1.0 - rate * float(self.l2)
        epsilons = epsilon_schedule(self.n_episodes, self.epsilon_min)
        n_episodes = self.n_episodes
        # theta[r, column, a]: run r's eq. (25) models, one column per action; one spare row
        # past the model, where the padding of a sparse basis points (value 0, never read)
        theta = np.zeros((n_runs, table.n_columns + 1, n_actions))  # = the authors' warm start
        bias = int(has_bias(self.basis))
        rngs = [np.random.default_rng(seed) for seed in seeds]
        uniforms = np.zeros((n_runs, _BLOCK_STEPS))
        random_actions = np.zeros((n_runs, _BLOCK_STEPS), dtype=np.int64)
        width = (hop_limit if limit is None else limit) + 1
        visited = np.full((n_runs, n_episodes, width), -1, dtype=np.int64)
        visited[:, :, 0] = mdp.start
        returns = np.zeros((n_runs, n_episodes))
        state = np.full(n_runs, mdp.start, dtype=np.int64)
        episode = np.zeros(n_runs, dtype=np.int64)
        steps = np.zeros(n_runs, dtype=np.int64)
        total = np.zeros(n_runs)
        live = np.arange(n_runs)  # the runs with episodes left
        best_theta, best_return = theta.copy(), np.full(n_runs, -np.inf)
        t = 0
        while live.size:
            j = t % _BLOCK_STEPS
            if j == 0:  # every live run's next block: its exploration_draws stream
                for r in live.tolist():
                    uniforms[r], random_actions[r] = draw_block(rngs[r], n_actions, _BLOCK_STEPS)
            t += 1
            runs, s = live[:, None], state[live]
            cols, x = columns[s], values[s]  # x(s), its k stored entries
            q = (theta[runs, cols] * x[:, :, None]).sum(axis=1)  # eq. (25), (n, A)
            explore = uniforms[live, j] < epsilons[episode[live]]
            a = np.where(explore, random_actions[live, j], q.argmax(axis=1))
            s_next = next_state[s, a]
            r_next = reward[live, s_next]
            steps[live] += 1
            run_steps = steps[live]
            arrived = at_destination[s_next]
            cut = (run_steps == limit) & ~arrived
            final = arrived | (cut & cut_is_terminal)
            q_next = (theta[runs, columns[s_next]] * values[s_next][:, :, None]).sum(axis=1)
            target = np.where(final, r_next, r_next + gamma * q_next.max(axis=1))  # eq. (26)
            error = target - q[np.arange(live.size), a]  # eq. (27): the loss is error^2 / 2
            if shrink != 1.0:
                theta[live, bias:, a] *= shrink
            updated = theta[runs, cols, a[:, None]] + (rate * error)[:, None] * x
            theta[runs, cols, a[:, None]] = updated  # eq. (28)
            if not np.isfinite(updated).all():  # scikit-learn's SGDRegressor raises too
                bad = int(live[np.flatnonzero(~np.isfinite(updated).all(axis=1))[0]])
                raise ValueError(
                    f"QLearningLFA diverged in episode {int(episode[bad])} of run {bad} "
                    f"(random_state = {seeds[bad]!r}): theta is no longer finite with "
                    f"learning_rate = {self.learning_rate!r} and max_episode_steps = "
                    f"{self.max_episode_steps!r} (expected a smaller learning_rate or a step "
                    "limit)")
            total[live] += r_next
            if limit is None and run_steps.max() >= visited.shape[2]:
                grown = np.full((n_runs, n_episodes, 2 * visited.shape[2]), -1, np.int64)
                grown[:, :, :visited.shape[2]] = visited
                visited = grown
            visited[live, episode[live], run_steps] = s_next
            ended = arrived | cut
            state[live] = np.where(ended, mdp.start, s_next)
            if ended.any():
                done = live[ended]
                returns[done, episode[done]] = total[done]
                episode[done] += 1
                total[done], steps[done] = 0.0, 0
                due = due_flights(done, episode, self.eval_every, n_episodes)
                if due.size:  # keep each run's best greedy flight
                    flown = greedy_returns(
                        mdp, reward[due], lambda states: (
                            theta[due[:, None], columns[states]]
                            * values[states][:, :, None]).sum(axis=1).argmax(axis=1),
                        gamma, hop_limit)
                    better = due[flown > best_return[due]]
                    best_return[better] = flown[flown > best_return[due]]
                    best_theta[better] = theta[better]
                if (episode[done] == n_episodes).any():
                    live = np.flatnonzero(episode < n_episodes)
                reports.update(episode, returns)
        if self.eval_every is not None:
            theta = best_theta
        theta = theta[:, :-1].transpose(0, 2, 1)  # (R, n_actions, n_columns)
        if limit is None:
            visited = visited[:, :, :int((visited >= 0).sum(axis=2).max())]
        fits = []
        for r, seed in enumerate(seeds):
            run = clone(self).set_params(random_state=seed)
            run.theta_, run.episode_returns_, run.weights_ = theta[r].copy(), returns[r], w_runs[r]
            record_episodes(run, env, visited[r])
            run.basis_ = fitted  # fitted on the env's table, the same for every run
            run.basis_observations_ = observations
            run.observation_encoding_ = encoding
            fits.append(run)
        return fits

    # -- the greedy policy (eq. (24)) ------------------------------------------------------------
    def q_values(self, obs: ArrayLike) -> NDArray[np.float64]:
        """Q(s, .) of eq. (25) for one observation the basis reads (phi(s), or the Markov
        observation with ``observation="markov"``), (n_actions,), or a batch (n, n_actions)."""
        check_is_fitted(self, "theta_")
        encoding = self.observation_encoding_
        seen = check_obs(obs, encoding.size, what=encoding.kind)
        x = transform(self.basis_, seen.reshape(-1, encoding.size), self.basis)
        bias = int(has_bias(self.basis))
        q = np.asarray(x @ self.theta_[:, bias:].T) + (self.theta_[:, 0] if bias else 0.0)
        return q.reshape(seen.shape[:-1] + (self.theta_.shape[0],))

    def act(self, obs: NDArray[np.float32], info: dict[str, Any] | None = None) -> int:
        """The greedy joint action argmax_a Q(s, a) (eq. (24)). With ``observation="markov"``,
        ``obs`` is a :class:`~uavirl_edu.sim.observations.MarkovObservation`'s observation, or
        the features of a bare ``UAVEnv`` completed with ``info``'s cell and hops."""
        check_is_fitted(self, "theta_")
        return int(np.argmax(self.q_values(self.observation_encoding_.from_step(obs, info))))

    # -- files -------------------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> Path:
        """Write the fitted model to ``path`` (.npz, atomically, no pickle); returns the path.

        Layout (format version 5): ``format``, ``version``, ``params`` (JSON), ``theta``,
        ``episode_returns``, ``weights``, ``basis_observations``, ``n_cells``,
        ``hop_limit`` and ``sha256``, the
        :func:`~uavirl_edu._internal.loading.digest` of all the others."""
        check_is_fitted(self, "theta_")
        return save_qlearning(self, path)

    @classmethod
    def load(cls, path: str | os.PathLike) -> "QLearningLFA":
        """Read a model written by :meth:`save` (no pickle).

        A missing file raises ``FileNotFoundError``, a directory ``IsADirectoryError``; any
        other defect raises ``ValueError`` naming the file and the field: a truncated,
        corrupted or edited file (the checksum), another format version, parameters the
        estimator rejects, and every array's dtype, shape and finiteness. The basis is
        refitted on the stored distinct observations (deterministic)."""
        return load_qlearning(cls, path)
