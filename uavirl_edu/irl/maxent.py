"""Maximum causal entropy IRL, exact and tabular, on the UAV's finite-horizon MDP.

**What it is.** A second way, beside apprenticeship learning (:mod:`uavirl_edu.irl`), to
recover reward weights w from the expert's demonstrations: among all stochastic policies whose
feature expectation matches the expert's, pick the one of maximum causal entropy. That policy
is the *soft-optimal* policy of a linear reward, so fitting it is a search over w: ascend the
concave dual objective by the moment-matching gradient ``mu_E - mu_pi``. Here the MDP is small
and deterministic (25 cells x 9 hop counts x 6 powers, 36 joint actions), so every quantity is
computed exactly on the flat MDP of :class:`~uavirl_edu.sim.mdp.FlatMDP`: no sampling.

**Where it touches the paper.** The features phi are those of eq. (11) (the environment's
observation), the reward of a step is ``r(s') = w . phi(s')`` of eq. (12) for the state reached,
the soft values discount it by gamma as the return of eq. (14) does, and ``mu_E`` is the
feature expectation of eq. (15), ``(1/N) sum_j sum_t gamma^t phi(s_{t+1}^j)``
(:func:`~uavirl_edu.irl.apprenticeship.feature_expectation`). The policy's ``mu_pi`` is the same
sum in expectation, computed by a forward pass of state-visitation probabilities from the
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

The two passes are in :mod:`~uavirl_edu.irl.soft_values`, the checks of the demonstrations in
:mod:`~uavirl_edu.irl.demonstration_states`; this module holds the loop. States are those of
:class:`~uavirl_edu.sim.mdp.FlatMDP`,
``s = (cell * (hop_limit + 1) + hops) * n_powers + power``; the MDP is ``env.tables`` at fit
time (a frozen layout when UEs move).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator
from sklearn.utils.validation import check_is_fitted
from tqdm.auto import tqdm

from .._internal.checks import check_discount
from .._internal.constraints import (BOOLEAN, CheckedBy, ConstraintLike, Interval, Predicate,
                                     ValidatedParams)
from .demonstration_states import demonstration_states, mean_log_likelihood
from ..sim.env import UAVEnv
from ..sim.features import check_weights
from .apprenticeship import feature_expectation
from .soft_values import (HopLayers, MaxEntPolicy, check_env,
                          soft_backward, soft_forward)
from ..sim.trajectories import Trajectory


__all__ = ["log_likelihood", "MaxEntIteration", "MaxEntIRL"]

_ADAM_BETAS = (0.9, 0.999)
_ADAM_EPS = 1e-8


def log_likelihood(weights: ArrayLike, demonstrations: Sequence[Trajectory], env: UAVEnv,
                   gamma: float = 0.99) -> float:
    """The causal log-likelihood of the demonstrations' actions under the soft-optimal policy
    of ``weights``: ``(1/N) sum_j sum_t log pi_w(a_t^j | s_t^j)`` (mean over the N
    demonstrations, so that its gradient for gamma = 1 is ``mu_E - mu_pi``)."""
    model = HopLayers.from_env(check_env(env))
    demos = demonstration_states(demonstrations, env, model)
    values = soft_backward(model, check_weights(weights), check_discount(gamma))
    return mean_log_likelihood(values, demos)


def _has_finite_norm(w: NDArray[np.float64]) -> bool:
    """Whether ||w||_2 is a finite float (the sum of the squares does not overflow)."""
    with np.errstate(over="ignore", invalid="ignore"):
        return bool(np.isfinite(np.linalg.norm(w)))


@dataclass(frozen=True)
class MaxEntIteration:
    """One iteration: the weights w evaluated, ``distance = ||mu_E - mu_pi||_2`` and the mean
    causal ``log_likelihood`` of the demonstrations under that w's soft policy."""

    iteration: int
    weights: NDArray[np.float64]
    distance: float
    log_likelihood: float


# -- the estimator ------------------------------------------------------------------------
class MaxEntIRL(ValidatedParams, BaseEstimator):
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

    _parameter_constraints: ClassVar[Mapping[str, ConstraintLike]] = {
        "gamma": CheckedBy(check_discount),
        "learning_rate": Interval(float, 0, None, closed="neither", finite=True),
        "max_iter": Interval(int, 1, None, closed="left"),
        "tol": Interval(float, 0, None, closed="left", finite=True),
        "l2": Interval(float, 0, None, closed="left", finite=True),
        "random_state": [None, Interval(int, 0, None, closed="left"), Predicate(
            lambda seed: isinstance(seed, np.random.Generator), "a numpy.random.Generator")],
        "progress": BOOLEAN,
    }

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

    def fit(self, demonstrations: Sequence[Trajectory], env: UAVEnv) -> "MaxEntIRL":
        """Fit w to the expert's ``demonstrations`` recorded in ``env``; returns self."""
        self._validate_params()
        model = HopLayers.from_env(check_env(env))
        demos = demonstration_states(demonstrations, env, model)
        gamma, lr, l2 = float(self.gamma), float(self.learning_rate), float(self.l2)
        mu_e = feature_expectation(demonstrations, gamma, form="reached")  # as the soft
        # values' expectation counts them: the states reached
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
                    values = soft_backward(model, w, gamma)  # backward: soft value iteration
                    mu = soft_forward(model, values.pi, start, gamma)  # forward: features
                diverged = not _has_finite_norm(w)
            except FloatingPointError:
                diverged = True
            if diverged:
                raise ValueError(f"learning_rate = {self.learning_rate!r} is invalid: the "
                                 f"weights diverged at iteration {it} (w = {w.tolist()}, the "
                                 "soft values overflow); expected a smaller step size")
            gap = mu_e - mu
            distance = float(np.linalg.norm(gap))
            history.append(MaxEntIteration(it, w.copy(), distance,
                                           mean_log_likelihood(values, demos)))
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
