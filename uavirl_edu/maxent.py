"""Maximum causal entropy IRL, exact and tabular, on the UAV's finite-horizon MDP.

**What it is.** A second way, beside apprenticeship learning (:mod:`uavirl_edu.irl`), to
recover reward weights w from the expert's demonstrations: among all stochastic policies whose
feature expectation matches the expert's, pick the one of maximum causal entropy. That policy
is the *soft-optimal* policy of a linear reward, so fitting it is a search over w: ascend the
concave dual objective by the moment-matching gradient ``mu_E - mu_pi``. Here the MDP is small
and deterministic (25 cells x 9 hop counts x 6 powers, 36 joint actions), so every quantity is
computed exactly on the flat MDP of :class:`~uavirl_edu.learners.flat_mdp.FlatMDP`: no sampling.

**Where it touches the paper.** The features phi are those of eq. (11) (the environment's
observation), the reward of a step is ``r(s') = w . phi(s')`` of eq. (12) for the state reached,
the soft values discount it by gamma as the return of eq. (14) does, and ``mu_E`` is the
feature expectation of eq. (15), ``(1/N) sum_j sum_t gamma^t phi(s_{t+1}^j)``
(:func:`~uavirl_edu.irl.feature_expectation`). The policy's ``mu_pi`` is the same sum in
expectation, computed by a forward pass of state-visitation probabilities from the
demonstrations' start states (the source cell for :func:`~uavirl_edu.expert.demonstrate`).

**The algorithm's source.** Ziebart, Bagnell and Dey, "Modeling interaction via the principle
of maximum causal entropy", ICML 2010, and Ziebart's thesis (CMU, 2010), in the tabular form of
the ``imitation`` library's ``imitation.algorithms.mce_irl``::

    mu_E <- eq. (15) of the demonstrations;  w <- a random unit vector (random_state)
    repeat for iteration = 1 .. max_iter:
        # soft value iteration, backward over the hop layers h = H-1 .. 0 (V = 0 if terminal)
        Q(s, a) = r(s') + gamma * (1 - done(s')) * V(s'),     s' = next_state[s, a]
        V(s)    = logsumexp_a Q(s, a);   pi(a | s) = exp(Q(s, a) - V(s))
        # forward pass: D_0 = the start distribution; flows stop at terminal states
        mu_pi   = sum_t gamma^t sum_{s, a} D_t(s) pi(a | s) phi(s'),   D_{t+1} = that flow
        if ||mu_E - mu_pi|| < tol: stop (converged)
        w <- Adam step along  mu_E - mu_pi - l2 * w

**The objective and its gradient.** ``mu_E - mu_pi`` is the exact gradient of the concave
``g(w) = w . mu_E - E_{s_0}[V_w(s_0)] - l2/2 ||w||^2`` for any gamma, because
``dV(s)/dw = sum_a pi(a|s) (phi(s') + gamma dV(s')/dw)`` unrolls to the policy's discounted
feature expectation. For gamma = 1 and demonstrations that follow the environment's
deterministic moves, ``g`` (with ``l2 = 0``) *is* the mean causal log-likelihood
``(1/N) sum_j sum_t log pi_w(a_t^j | s_t^j)`` of :func:`log_likelihood` (the sum telescopes to
``w . Phi(path) - V(s_0)``), so the step ascends the demonstrations' likelihood exactly; for
gamma < 1 it ascends the discounted variant ``g`` and the likelihood is only recorded
(``history_``). When the expert's path is the unique best one for some w (as for
:class:`~uavirl_edu.expert.OptimalExpert`'s), ``mu_E`` is a vertex of the set of reachable
feature expectations and is matched only as ``||w|| -> inf``: the gap shrinks steadily, the
norm of ``weights_`` grows, and ``unit_weights_`` is the direction to read.

States are those of :class:`~uavirl_edu.learners.flat_mdp.FlatMDP`,
``s = (cell * (hop_limit + 1) + hops) * n_powers + power``; the MDP is ``env.tables`` at fit
time (a frozen layout when UEs move).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator
from sklearn.utils.validation import check_is_fitted
from tqdm.auto import tqdm

from .checks import is_integer, is_number
from .env import UAVEnv
from .features import check_weights
from .irl import feature_expectation
from .learners.flat_mdp import FlatMDP
from .trajectories import Trajectory


__all__ = ["SoftValues", "soft_value_iteration", "expected_feature_expectation",
           "log_likelihood", "MaxEntPolicy", "MaxEntIteration", "MaxEntIRL"]

_ADAM_BETAS = (0.9, 0.999)
_ADAM_EPS = 1e-8
_OBS_RTOL, _OBS_ATOL = 1e-5, 1e-6
"""How closely a demonstration's obs must match the env's feature table (obs are float32)."""


# -- the model: the flat MDP cut into hop layers ------------------------------------------
@dataclass(frozen=True)
class _Model:
    """``env.tables`` as a :class:`FlatMDP` and its live states by hop count."""

    mdp: FlatMDP
    layers: tuple[NDArray[np.int64], ...]  # layers[h]: non-terminal states with h hops
    shape: tuple[int, int, int]  # (n_cells, hop_limit + 1, n_powers)

    @classmethod
    def from_env(cls, env: UAVEnv) -> "_Model":
        mdp = FlatMDP.from_env(env, np.zeros(env.observation_space.shape[0]))
        shape = env.tables.features.values.shape[:3]
        _, hops, _ = np.unravel_index(np.arange(mdp.phi.shape[0]), shape)
        layers = tuple(np.flatnonzero((hops == h) & ~mdp.done)
                       for h in range(env.tables.hop_limit))
        return cls(mdp, layers, shape)

    def index(self, cell: Any, hops: Any, power: Any) -> Any:
        return np.ravel_multi_index((cell, hops, power), self.shape)


@dataclass(frozen=True)
class SoftValues:
    """Soft value iteration's result on the flat states: ``q`` (n_states, n_actions), ``v``
    (n_states,), ``log_pi = q - v`` and ``pi = exp(log_pi)``. Terminal states have ``v = 0``,
    ``q = 0`` and the uniform policy (never used: no action is taken there)."""

    q: NDArray[np.float64]
    v: NDArray[np.float64]
    log_pi: NDArray[np.float64]
    pi: NDArray[np.float64]


def _soft_values(model: _Model, weights: NDArray[np.float64], gamma: float) -> SoftValues:
    mdp = model.mdp
    reward = mdp.phi @ weights
    q = np.zeros(mdp.next_state.shape)
    v = np.zeros(mdp.phi.shape[0])  # stays 0 in terminal states
    log_pi = np.full(q.shape, -np.log(q.shape[1]))  # uniform in terminal states
    pi = np.full(q.shape, 1.0 / q.shape[1])
    for live in reversed(model.layers):  # h = H-1 .. 0: layer h reads only layer h+1
        nxt = mdp.next_state[live]
        q_h = reward[nxt] + gamma * np.where(mdp.done[nxt], 0.0, v[nxt])
        top = q_h.max(axis=1, keepdims=True)  # logsumexp, shifted by the max to stay finite
        z = np.exp(q_h - top)
        total = z.sum(axis=1, keepdims=True)
        q[live], v[live] = q_h, (top + np.log(total))[:, 0]
        log_pi[live], pi[live] = q_h - v[live, None], z / total
    return SoftValues(q, v, log_pi, pi)


def _forward(model: _Model, pi: NDArray[np.float64], start: NDArray[np.float64],
             gamma: float) -> NDArray[np.float64]:
    mdp = model.mdp
    n_states = mdp.phi.shape[0]
    visits, mu = start, np.zeros(mdp.phi.shape[1])
    for t, live in enumerate(model.layers):  # D_t lives on layer t
        flow = visits[live, None] * pi[live]
        reached = np.bincount(mdp.next_state[live].ravel(), weights=flow.ravel(),
                              minlength=n_states)
        mu += gamma ** t * (reached @ mdp.phi)
        visits = np.where(mdp.done, 0.0, reached)  # terminal states absorb the flow
    return mu


def soft_value_iteration(env: UAVEnv, weights: ArrayLike, gamma: float = 0.99) -> SoftValues:
    """Soft (log-sum-exp) backward induction on ``env``'s flat MDP with reward
    ``weights . phi(s')`` (eq. (12)); for gamma = 1, ``v[s]`` is the log of the sum over every
    action sequence from ``s`` to the episode's end of ``exp(return)``."""
    return _soft_values(_Model.from_env(_check_env(env)), check_weights(weights),
                        _check_gamma(gamma))


def expected_feature_expectation(env: UAVEnv, action_probabilities: ArrayLike,
                                 gamma: float = 0.99) -> NDArray[np.float64]:
    """Eq. (15) in expectation for the stochastic policy ``action_probabilities``
    (n_states, n_actions) flown from the source: ``E[sum_t gamma^t phi(s_{t+1})]``, exact."""
    model = _Model.from_env(_check_env(env))
    pi = np.asarray(action_probabilities, dtype=float)
    if pi.shape != model.mdp.next_state.shape or not np.all(np.isfinite(pi)) or np.any(pi < 0):
        raise ValueError(f"action_probabilities of shape {pi.shape} is invalid: expected "
                         f"finite probabilities >= 0 of shape {model.mdp.next_state.shape}")
    start = np.zeros(pi.shape[0])
    start[model.mdp.start] = 1.0
    return _forward(model, pi, start, _check_gamma(gamma))


# -- argument checks ----------------------------------------------------------------------
def _check_env(env: object) -> UAVEnv:
    if not isinstance(env, UAVEnv):
        raise ValueError(f"env = {env!r} is invalid: expected a UAVEnv")
    return env


def _check_gamma(gamma: object) -> float:
    if not (is_number(gamma) and 0.0 < float(gamma) <= 1.0):
        raise ValueError(f"gamma = {gamma!r} is invalid: expected a discount with "
                         "0 < gamma <= 1 (Table 2: 0.99)")
    return float(gamma)


@dataclass(frozen=True)
class _Demos:
    """The demonstrations as flat states: every (s_t, a_t) pair and each start state."""

    states: NDArray[np.int64]
    actions: NDArray[np.int64]
    starts: NDArray[np.int64]


def _check_demonstrations(demonstrations: object, env: UAVEnv, model: _Model) -> _Demos:
    """Every demonstration must be a complete episode of ``env``: infos with the true state,
    obs equal to the env's features there, zero hops at the start, one hop and the action's
    power per step, no action after the end and an end at the last state. The cell reached is
    the action's, or one of its neighbours (a wind gust of
    :func:`~uavirl_edu.expert.demonstrate`)."""
    if not isinstance(demonstrations, Sequence) or isinstance(demonstrations, (str, bytes)):
        raise ValueError(f"demonstrations = {demonstrations!r} is invalid: expected a list of "
                         "Trajectory objects")
    if len(demonstrations) == 0:
        raise ValueError("demonstrations = [] is invalid: expected at least one Trajectory")
    tables, mdp = env.tables, model.mdp
    n_cells, n_hops, n_powers = model.shape
    values = tables.features.values
    states, actions, starts = [], [], []
    for j, traj in enumerate(demonstrations):
        name = f"demonstrations[{j}]"
        if not isinstance(traj, Trajectory):
            raise ValueError(f"{name} = {type(traj).__name__} is invalid: expected a "
                             "Trajectory")
        if traj.obs.shape[1] != values.shape[-1]:
            raise ValueError(f"{name} has {traj.obs.shape[1]} features: expected "
                             f"{values.shape[-1]}, those of env")
        if len(traj.infos) != traj.obs.shape[0] or not all(
                {"cell", "hops", "power_index"} <= set(info) for info in traj.infos):
            raise ValueError(f"{name} has no infos with 'cell', 'hops' and 'power_index' for "
                             "every state: expected a trajectory recorded from a UAVEnv "
                             "(rollout or demonstrate)")
        cell, hops, power = (np.array([info[key] for info in traj.infos])
                             for key in ("cell", "hops", "power_index"))
        for key, column, size in (("cell", cell, n_cells), ("hops", hops, n_hops),
                                  ("power_index", power, n_powers)):
            if column.dtype.kind not in "iu" or column.min() < 0 or column.max() >= size:
                raise ValueError(f"{name} has infos[...][{key!r}] = {column.tolist()}: "
                                 f"expected integers in 0..{size - 1}, those of env")
        if traj.acts.size and traj.acts.max() >= mdp.n_actions:
            raise ValueError(f"{name}.acts = {traj.acts.tolist()} is invalid: expected actions "
                             f"in 0..{mdp.n_actions - 1}, those of env")
        if not np.allclose(traj.obs, values[cell, hops, power], rtol=_OBS_RTOL, atol=_OBS_ATOL):
            raise ValueError(f"{name}.obs is not env's features phi(s) of eq. (11) at the "
                             "states in its infos: expected a trajectory recorded from this "
                             "env (same config, same UE layout)")
        moved = tables.next_cell[cell[:-1], traj.acts]  # where each action leads
        gusts = env.world.grid.neighbour_table[moved]  # or one gust further (demonstrate)
        reachable = (cell[1:] == moved) | np.any(gusts == cell[1:, None], axis=1)
        if not np.all(reachable):
            step = int(np.flatnonzero(~reachable)[0])
            raise ValueError(f"{name} moves from cell {int(cell[step])} to cell "
                             f"{int(cell[step + 1])} with action {int(traj.acts[step])}: "
                             f"expected the action's cell {int(moved[step])} or, after a gust, "
                             "one of its neighbours (no policy of env can fly it)")
        flat = model.index(cell, hops, power)
        if (hops[0] != 0 or np.any(np.diff(hops) != 1)
                or np.any(power[1:] != tables.power_of_action[traj.acts])):
            raise ValueError(f"{name} has hops {hops.tolist()} and powers {power.tolist()}: "
                             "expected zero hops at the start, then one hop and the action's "
                             "power per step, as env.step gives")
        if np.any(mdp.done[flat[:-1]]) or not mdp.done[flat[-1]]:
            raise ValueError(f"{name} is not one complete episode: expected its last state, "
                             "and only that one, to be terminal (destination or hop limit)")
        states.append(flat[:-1])
        actions.append(traj.acts)
        starts.append(flat[0])
    return _Demos(np.concatenate(states).astype(np.int64),
                  np.concatenate(actions).astype(np.int64), np.array(starts, dtype=np.int64))


def _mean_log_likelihood(values: SoftValues, demos: _Demos) -> float:
    return float(values.log_pi[demos.states, demos.actions].sum() / demos.starts.size)


def log_likelihood(weights: ArrayLike, demonstrations: Sequence[Trajectory], env: UAVEnv,
                   gamma: float = 0.99) -> float:
    """The causal log-likelihood of the demonstrations' actions under the soft-optimal policy
    of ``weights``: ``(1/N) sum_j sum_t log pi_w(a_t^j | s_t^j)`` (mean over the N
    demonstrations, so that its gradient for gamma = 1 is ``mu_E - mu_pi``)."""
    model = _Model.from_env(_check_env(env))
    demos = _check_demonstrations(demonstrations, env, model)
    return _mean_log_likelihood(_soft_values(model, check_weights(weights), _check_gamma(gamma)),
                                demos)


# -- the fitted policy --------------------------------------------------------------------
@dataclass(frozen=True)
class MaxEntPolicy:
    """The most likely action of the MaxEnt policy, i.e. greedy on the soft Q.

    ``q[cell, hops, power, action]`` is the soft Q of :class:`SoftValues` on the state grid;
    ties go to the lowest action id. Follows the package's policy contract ``act(obs, info)``,
    reading the true state ``info["cell"]``, ``info["hops"]`` and ``info["power_index"]``.
    """

    q: NDArray[np.float64]
    done: NDArray[np.bool_]  # [cell, hops, power]

    def action(self, cell: int, hops: int, power_index: int) -> int:
        """The greedy action in state ``(cell, hops, power_index)``."""
        for key, value, size in (("cell", cell, self.q.shape[0]), ("hops", hops, self.q.shape[1]),
                                 ("power_index", power_index, self.q.shape[2])):
            if not (is_integer(value) and 0 <= value < size):
                raise ValueError(f"{key} = {value!r} is invalid: expected an integer in "
                                 f"0..{size - 1}")
        if self.done[cell, hops, power_index]:
            raise ValueError(f"state (cell, hops, power_index) = ({cell}, {hops}, "
                             f"{power_index}) is terminal: the episode is over there")
        return int(np.argmax(self.q[cell, hops, power_index]))

    def act(self, obs: NDArray[np.float32], info: dict[str, Any]) -> int:
        return self.action(int(info["cell"]), int(info["hops"]), int(info["power_index"]))


@dataclass(frozen=True)
class MaxEntIteration:
    """One iteration: the weights w evaluated, ``distance = ||mu_E - mu_pi||_2`` and the mean
    causal ``log_likelihood`` of the demonstrations under that w's soft policy."""

    iteration: int
    weights: NDArray[np.float64]
    distance: float
    log_likelihood: float


# -- the estimator ------------------------------------------------------------------------
class MaxEntIRL(BaseEstimator):
    """Maximum causal entropy IRL (Ziebart et al. 2010), exact on the flat MDP.

    The update is Adam on ``mu_E - mu_pi - l2 * w``, because the gradient shrinks as the fit
    improves (mu_E is matched only as ||w|| -> inf) and Adam's normalised steps keep w moving
    where plain gradient ascent's steps shrink with the gap.

    Parameters
    ----------
    gamma : the discount of eq. (14) and (15), 0 < gamma <= 1 (default 0.99, Table 2).
    learning_rate : Adam's step size, > 0.
    max_iter : the most iterations (soft value iterations and forward passes), >= 1.
    tol : stop once ``||mu_E - mu_pi||_2 < tol`` (>= 0; 0 runs all ``max_iter``). With
        ``l2 > 0`` the optimum has ``mu_E - mu_pi = l2 * w``, which need not be below tol.
    l2 : ridge ``l2 / 2 * ||w||^2`` subtracted from the objective, >= 0 (default 0).
    random_state : None, an integer >= 0 or a numpy Generator; seeds the initial w, a
        uniformly random unit vector (nothing else is random).
    progress : show a tqdm progress bar.

    Attributes
    ----------
    weights_ : the recovered w (its norm grows while the gap shrinks, see the module);
        ``unit_weights_`` is ``weights_ / ||weights_||``.
    mu_expert_ : mu_E of eq. (15) of the demonstrations.
    mu_ : the final soft policy's exact expected feature expectation (same convention).
    action_probabilities_ : (n_states, n_actions) the final soft policy on the flat states
        (uniform in terminal states).
    soft_q_, soft_v_ : its soft Q and V.
    policy_ : :class:`MaxEntPolicy`, greedy on ``soft_q_``.
    history_ : list of :class:`MaxEntIteration`, one per iteration.
    n_iter_, converged_ : the iterations run, and whether ``||mu_E - mu_|| < tol``.
    """

    def __init__(self, gamma: float = 0.99, learning_rate: float = 2.0, max_iter: int = 1000,
                 tol: float = 1e-2, l2: float = 0.0,
                 random_state: int | np.random.Generator | None = None,
                 progress: bool = False) -> None:
        self.gamma = gamma
        self.learning_rate = learning_rate
        self.max_iter = max_iter
        self.tol = tol
        self.l2 = l2
        self.random_state = random_state
        self.progress = progress

    def _check_params(self) -> None:
        _check_gamma(self.gamma)
        if not (is_number(self.learning_rate) and np.isfinite(self.learning_rate)
                and self.learning_rate > 0):
            raise ValueError(f"learning_rate = {self.learning_rate!r} is invalid: expected a "
                             "finite number > 0")
        if not (is_integer(self.max_iter) and self.max_iter >= 1):
            raise ValueError(f"max_iter = {self.max_iter!r} is invalid: expected an integer "
                             ">= 1")
        for name in ("tol", "l2"):
            value = getattr(self, name)
            if not (is_number(value) and np.isfinite(value) and value >= 0):
                raise ValueError(f"{name} = {value!r} is invalid: expected a finite number >= 0")
        seed = self.random_state
        if not (seed is None or isinstance(seed, np.random.Generator)
                or (is_integer(seed) and seed >= 0)):
            raise ValueError(f"random_state = {seed!r} is invalid: expected None, an integer "
                             ">= 0 or a numpy.random.Generator")
        if not isinstance(self.progress, (bool, np.bool_)):
            raise ValueError(f"progress = {self.progress!r} is invalid: expected True or False")

    def fit(self, demonstrations: Sequence[Trajectory], env: UAVEnv) -> "MaxEntIRL":
        """Fit w to the expert's ``demonstrations`` recorded in ``env``; returns self."""
        self._check_params()
        model = _Model.from_env(_check_env(env))
        demos = _check_demonstrations(demonstrations, env, model)
        gamma, lr, l2 = float(self.gamma), float(self.learning_rate), float(self.l2)
        mu_e = feature_expectation(demonstrations, gamma)
        start = np.bincount(demos.starts, minlength=model.mdp.phi.shape[0]) / demos.starts.size
        w = np.random.default_rng(self.random_state).normal(size=mu_e.size)
        w /= np.linalg.norm(w)
        m, v = np.zeros_like(w), np.zeros_like(w)  # Adam's moments
        history: list[MaxEntIteration] = []
        converged = False
        bar = tqdm(range(1, int(self.max_iter) + 1), desc="MaxEnt IRL", unit="iteration",
                   disable=not self.progress)
        for it in bar:
            try:
                with np.errstate(over="raise", invalid="raise"):
                    values = _soft_values(model, w, gamma)  # backward: soft value iteration
                    mu = _forward(model, values.pi, start, gamma)  # forward: expected features
                    np.linalg.norm(w)
            except FloatingPointError:
                raise ValueError(f"learning_rate = {self.learning_rate!r} is invalid: the "
                                 f"weights diverged at iteration {it} (w = {w.tolist()}, the "
                                 "soft values overflow); expected a smaller step size") from None
            gap = mu_e - mu
            distance = float(np.linalg.norm(gap))
            history.append(MaxEntIteration(it, w.copy(), distance,
                                           _mean_log_likelihood(values, demos)))
            bar.set_postfix(distance=f"{distance:.2e}")
            if distance < self.tol:
                converged = True
                break
            if it == self.max_iter:
                break  # keep w, mu and the policy of the same iteration
            grad = gap - l2 * w  # dg/dw: the causal log-likelihood's gradient for gamma = 1
            m = _ADAM_BETAS[0] * m + (1 - _ADAM_BETAS[0]) * grad
            v = _ADAM_BETAS[1] * v + (1 - _ADAM_BETAS[1]) * grad ** 2
            m_hat = m / (1 - _ADAM_BETAS[0] ** it)
            v_hat = v / (1 - _ADAM_BETAS[1] ** it)
            w = w + lr * m_hat / (np.sqrt(v_hat) + _ADAM_EPS)
        bar.close()
        self.mu_expert_ = mu_e
        self.weights_ = w
        norm = float(np.linalg.norm(w))
        self.unit_weights_ = w / norm if norm > 0 else w.copy()
        self.mu_ = mu
        self.soft_q_, self.soft_v_ = values.q, values.v
        self.action_probabilities_ = values.pi
        self.policy_ = MaxEntPolicy(values.q.reshape(*model.shape, -1),
                                    model.mdp.done.reshape(model.shape))
        self.history_ = history
        self.n_iter_ = len(history)
        self.converged_ = converged
        return self

    @property
    def distances_(self) -> NDArray[np.float64]:
        """``||mu_E - mu_pi||_2`` of every iteration."""
        check_is_fitted(self, "history_")
        return np.array([r.distance for r in self.history_])

    def act(self, obs: NDArray[np.float32], info: dict[str, Any]) -> int:
        """The greedy action of ``policy_`` (so ``rollout(env, maxent)`` works)."""
        check_is_fitted(self, "policy_")
        return self.policy_.act(obs, info)
