"""Apprenticeship learning via IRL (paper sections 3.1-3.2, eqs. (15)-(22), Algorithm 1).

The expert's behaviour is summarised by its feature expectation mu_E (eq. (15)). Each iteration
picks reward weights w that separate mu_E from the feature expectations of the policies learned
so far, trains a learner on the reward w . phi, and measures the hyper distance
D = |w . (mu_E - mu_i)|; the loop stops when D < epsilon_IRL.

Two ways to pick w (Abbeel and Ng, 2004), lines 7-8 of Algorithm 1, are in
:mod:`~uavirl_edu.irl.weights` (their names are importable from here too):

- ``"max-margin"``: the SVM problem of eq. (17) as the QP of eqs. (19a)-(19c), solved with
  cvxopt in the standard form of eqs. (20a)-(22): P = 2 I, q = 0, G = [-mu_E; mu_1; ...;
  mu_n], h = -1;
- ``"projection"``: the projection method, which needs no QP solver.

The loop, for each run (:meth:`ApprenticeshipLearning.fit_runs` trains many at once)::

    mu_E <- eq. (15) of the demonstrations (``mu_form``)
    mu_0 <- eq. (15) of a random policy's flight
    for i = 1 .. max_iter:
        w_i <- max-margin QP or projection on (mu_E; mu_0 .. mu_{i-1})      (lines 7-8)
        pi_i <- the learner trained on the reward w_i . phi                  (line 9)
        mu_i <- eq. (15) of pi_i's greedy flight from the source
        D_i = |w_i . (mu_E - mu_i)|;  stop when D_i < epsilon_IRL
    return pi_i, w_i, mu_i of the iteration that stopped the loop (or of the last iteration)

What is returned is ``return_policy``:

- ``"stopping"`` (the default): Algorithm 1 as written, the iteration whose D broke the loop
  (the last iteration when none did within ``max_iter``);
- ``"closest"``: the iteration whose mu_i is closest to mu_E in the L2 norm;
- ``"mixture"``: Abbeel and Ng's mixture of pi_1 .. pi_n, the point of their convex hull
  closest to mu_E (:mod:`~uavirl_edu.irl.mixture`), flown as a stochastic policy that draws
  one member per episode.

All three are recorded on every fit (``stopping_iteration_``, ``closest_iteration_``,
``mixture_coefficients_``), whichever is returned. D_i is small when pi_i earns as much of the
*current* reward w_i as the expert does, which does not imply that pi_i flies like the expert.

The learner plugs in through the learner contract: a scikit-learn estimator with
``fit(env, weights) -> self`` and a greedy ``act(obs, info)`` (``QLearningLFA``, ``DQN`` or the
exact planner ``OptimalExpert`` as "perfect RL").
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray
from sklearn.base import BaseEstimator, clone
from sklearn.utils.validation import check_is_fitted
from tqdm.auto import tqdm

from ..sim.policies import RandomPolicy
from .._internal.callbacks import check_callback
from .._internal.constraints import (ConstraintLike, Interval, Options, Predicate,
                                     ValidatedParams, check_value)
from ..sim.env import UAVEnv
from .mixture import MixturePolicy, mixture_coefficients
from .weights import (METHODS, choose_weights, projection_points)
from ..learners.runs import adopt_fitted
from ..sim.policies import Learner, fit_each
from ..regret import Regret, regret
from ..sim.trajectories import Trajectory, rollout

__all__ = ["MU_FORMS", "RETURN_POLICIES", "IRLCallback", "feature_expectation", "IRLIteration",
           "ApprenticeshipLearning"]

logger = logging.getLogger(__name__)

MU_FORMS = ("paper", "reached")
"""The two readings of eq. (15) (:func:`feature_expectation`): as printed, from phi(s_0), or
over the states reached, as in the authors' code."""

RETURN_POLICIES = ("stopping", "closest", "mixture")
"""What :class:`ApprenticeshipLearning` returns: Algorithm 1's stopping iteration, the
iteration closest to mu_E, or Abbeel and Ng's mixture."""

_MU_FORM = Options(MU_FORMS)
"""A reading of eq. (15), the ``form`` of :func:`feature_expectation`."""
_DISCOUNT = Interval(float, 0, 1, closed="right", description="a discount in (0, 1]")
"""The gamma of eq. (15)."""

IRLCallback = Callable[[int, int, NDArray[np.float64]], None]
"""``callback(iteration, episodes_done, returns_so_far)`` of :meth:`ApprenticeshipLearning.fit`."""


# -- eq. (15): feature expectations ---------------------------------------------------------
def feature_expectation(trajectories: Sequence[Trajectory], gamma: float = 0.99,
                        form: str = "paper") -> NDArray[np.float64]:
    """Eq. (15), the feature expectation of ``trajectories`` (each of T steps, states
    s_0 .. s_T), in one of :data:`MU_FORMS`:

    - ``"paper"``: eq. (15) as printed, mu = (1/N) sum_j sum_{t=0}^{T_j} gamma^t phi(s_t^j),
      the start state's features included;
    - ``"reached"``: mu = (1/N) sum_j sum_{t=0}^{T_j - 1} gamma^t phi(s_{t+1}^j), the states
      *reached*, as in the authors' code; they are the ones the reward w . phi(s') of eq. (12)
      is paid on, so w . mu is the discounted return of eq. (14).

    The two are related by mu_paper = phi(s_0) + gamma * mu_reached for each trajectory.
    """
    check_value("form", form, _MU_FORM)
    check_value("gamma", gamma, _DISCOUNT)
    trajs = list(trajectories)
    if not trajs:
        raise ValueError("trajectories = [] is invalid: expected at least one Trajectory")
    if not all(isinstance(t, Trajectory) for t in trajs):
        kinds = sorted({type(t).__name__ for t in trajs})
        raise ValueError(f"trajectories holds {kinds}: expected Trajectory objects only")
    widths = {t.obs.shape[1] for t in trajs}
    if len(widths) != 1:
        raise ValueError(f"trajectories have different numbers of features {sorted(widths)}: "
                         "expected all trajectories from the same environment")
    total = np.zeros(widths.pop())
    for traj in trajs:
        summed = traj.obs if form == "paper" else traj.obs[1:]
        total += gamma ** np.arange(len(summed)) @ summed
    return total / len(trajs)


def _check_demonstrations(demonstrations: Sequence[Trajectory], env: UAVEnv) -> None:
    """ValueError unless ``env`` is a UAVEnv and the demonstrations have its number of
    features."""
    if not isinstance(env, UAVEnv):
        raise ValueError(f"env = {env!r} is invalid: expected a UAVEnv")
    n_features = env.observation_space.shape[0]
    widths = {t.obs.shape[1] for t in demonstrations if isinstance(t, Trajectory)}
    if widths - {n_features}:
        raise ValueError(f"demonstrations have {sorted(widths)} features: expected "
                         f"{n_features}, those of env")


# -- Algorithm 1 ----------------------------------------------------------------------------
@dataclass(frozen=True)
class IRLIteration:
    """One iteration of Algorithm 1.

    ``weights``: the unit-norm w_i; ``mu``: mu(pi_i) of the greedy rollout from the source;
    ``hyper_distance``: D = |w_i . (mu_E - mu_i)|; ``distance``: ||mu_E - mu_i||_2;
    ``episode_returns``: the learner's accumulated reward per training episode (Fig. 7);
    ``policy``: the fitted learner; ``trajectory``: its greedy rollout; ``n_dropped``: the
    oldest learner rows the max-margin QP had to drop to be feasible (0 for projection);
    ``regret``: the learner's regret on its own reward w_i against the exact optimum
    (:func:`~uavirl_edu.regret.regret`), how well the inner RL step did.
    """

    iteration: int
    weights: NDArray[np.float64]
    mu: NDArray[np.float64]
    hyper_distance: float
    distance: float
    episode_returns: NDArray[np.float64]
    policy: Any
    trajectory: Trajectory
    n_dropped: int
    regret: Regret


class ApprenticeshipLearning(ValidatedParams, BaseEstimator):
    """Apprenticeship learning via IRL, Algorithm 1 of the paper.

    Parameters
    ----------
    learner : a learner following the learner contract (``fit(env, weights) -> self``,
        greedy ``act(obs, info)``, ``episode_returns_``; ``fit_runs(env, weights,
        random_states)`` trains many runs at once where the learner has it). It is cloned
        every iteration, with ``random_state`` set to a seed derived from ``random_state``
        when it has that parameter.
    method : ``"max-margin"`` (eqs. (19a)-(19c) with cvxopt) or ``"projection"``.
    epsilon : epsilon_IRL, the loop stops once D < epsilon (paper: 0.1).
    max_iter : the most learner iterations (paper: 10).
    gamma : the discount of the feature expectations (eq. (15)).
    mu_form : ``"paper"`` (eq. (15) as printed, from phi(s_0)) or ``"reached"`` (the states
        reached, as in the authors' code); see :func:`feature_expectation`.
    return_policy : ``"stopping"`` (Algorithm 1's return), ``"closest"`` or ``"mixture"``
        (see :data:`RETURN_POLICIES` and the module docstring).
    random_state : seed of the initial random policy, of the learners and of the mixture's
        draws.
    progress : show a tqdm progress bar.

    Attributes
    ----------
    mu_expert_ : mu_E of the demonstrations (eq. (15)).
    mu_learners_ : (n_iter_ + 1, k) the random policy's mu followed by each mu_i.
    history_ : list of :class:`IRLIteration`, one per iteration.
    stopping_iteration_ : index into ``history_`` of the iteration that stopped the loop, or
        of the last iteration when none did; ``stop_reason_`` says which, in words.
    closest_iteration_ : index of the iteration closest to the expert in ||mu_E - mu_i||_2.
    mixture_coefficients_ : (n_iter_,) Abbeel and Ng's lambda over pi_1 .. pi_n.
    returned_iteration_ : ``stopping_iteration_`` or ``closest_iteration_`` by
        ``return_policy`` (``stopping_iteration_`` for ``"mixture"``); ``weights_`` is its w_i.
    policy_, mu_ : the returned policy and its feature expectation (for ``"mixture"``, a
        :class:`~uavirl_edu.irl.mixture.MixturePolicy` and ``lambda @ mu_1..n``).
    n_iter_, converged_ : iterations run, and whether the loop stopped before ``max_iter``
        ran out (D < epsilon, or with the projection method mu_E reached by a mixture).
    """

    _parameter_constraints: ClassVar[Mapping[str, ConstraintLike]] = {
        "method": Options(METHODS),
        "mu_form": _MU_FORM,
        "return_policy": Options(RETURN_POLICIES),
        "epsilon": Interval(float, 0, None, closed="neither"),
        "max_iter": Interval(int, 1, None, closed="left"),
        "learner": Predicate(lambda learner: isinstance(learner, Learner), "a scikit-learn "
                             "style learner with fit(env, weights) and act(obs, info)"),
        "gamma": _DISCOUNT,
    }

    def __init__(self, learner: Any, method: str = "max-margin", epsilon: float = 0.1,
                 max_iter: int = 10, gamma: float = 0.99, mu_form: str = "paper",
                 return_policy: str = "stopping",
                 random_state: int | np.random.Generator | None = None,
                 progress: bool = True) -> None:
        self.learner = learner
        self.method = method
        self.epsilon = epsilon
        self.max_iter = max_iter
        self.gamma = gamma
        self.mu_form = mu_form
        self.return_policy = return_policy
        self.random_state = random_state
        self.progress = progress

    def fit(self, demonstrations: Sequence[Trajectory], env: UAVEnv, *,
            callback: IRLCallback | None = None,
            callback_every: int = 100) -> "ApprenticeshipLearning":
        """Run Algorithm 1 on the expert's ``demonstrations`` in ``env``; returns self.

        ``callback(iteration, episodes_done, returns_so_far)``, if given, is passed on to the
        learner of every iteration (1, 2, ...) whose ``fit`` takes a ``callback`` (QLearningLFA,
        DQN; not the exact planner), called every ``callback_every`` training episodes.
        This is :meth:`fit_runs` with one run."""
        run_callback = None if callback is None else (
            lambda iteration, done, returns: callback(iteration, done, returns[0]))
        (fitted,) = self.fit_runs(demonstrations, env, [self.random_state],
                                  callback=run_callback, callback_every=callback_every)
        adopt_fitted(self, fitted)
        return self

    def fit_runs(self, demonstrations: Sequence[Trajectory], env: UAVEnv,
                 random_states: Sequence[int | np.random.Generator | None], *,
                 callback: IRLCallback | None = None,
                 callback_every: int = 100) -> list["ApprenticeshipLearning"]:
        """Algorithm 1 for one run per entry of ``random_states``, all at once: each run has
        its own QP, its own w and its own stopping; in every iteration the runs still going
        train as one batch (``learner.fit_runs``). Returns one fitted clone per run; run r
        equals ``clone(self).set_params(random_state=random_states[r]).fit(...)``.

        ``callback(iteration, episodes_done, returns)`` gets the returns of the runs still
        going as an (n_going, episodes_done) array."""
        self._validate_params()
        _check_demonstrations(demonstrations, env)
        check_callback(callback, callback_every)
        if len(random_states) == 0:
            raise ValueError("random_states = [] is invalid: expected one seed per run")
        mu_e = feature_expectation(demonstrations, self.gamma, self.mu_form)
        n_runs = len(random_states)
        seeds = [np.random.default_rng(seed).integers(2**31 - 1, size=self.max_iter + 1)
                 for seed in random_states]
        mus: list[list[NDArray[np.float64]]] = []
        for run in range(n_runs):  # line 2: mu_0 of a random policy
            random_policy = RandomPolicy(env, random_state=int(seeds[run][0]))
            mus.append([feature_expectation([rollout(env, random_policy,
                                                     seed=int(seeds[run][0]))], self.gamma,
                                            self.mu_form)])
        history: list[list[IRLIteration]] = [[] for _ in range(n_runs)]
        converged = [False] * n_runs
        reasons = [f"no iteration had D < {self.epsilon:g} within max_iter = {self.max_iter}: "
                   "the last iteration"] * n_runs
        going = list(range(n_runs))
        bar = tqdm(range(1, self.max_iter + 1), desc=f"IRL ({self.method}, {n_runs} runs)",
                   unit="iteration", disable=not self.progress)
        for i in bar:
            if self.method == "projection":
                for run in [r for r in going if history[r] and np.allclose(
                        projection_points(mu_e, mus[r])[-1], mu_e, rtol=0.0, atol=1e-12)]:
                    converged[run] = True  # a mixture of the policies found matches mu_E
                    reasons[run] = (f"the projection of mu_E onto the policies found is mu_E "
                                    f"itself after iteration {len(history[run])}: the last "
                                    "iteration")
                    going.remove(run)
            if not going:
                break
            chosen = [choose_weights(self.method, mu_e, mus[run]) for run in going]
            weights = np.array([w for w, _ in chosen])
            report = callback
            if self.progress:  # the bar shows the episodes each learner has trained
                def show(iteration: int, done: int, returns: NDArray[np.float64],
                         n_going: int = len(going)) -> None:
                    bar.set_postfix_str(f"iteration {iteration}: {done} episodes, "
                                        f"{n_going} runs going")
                    if callback is not None:
                        callback(iteration, done, returns)
                report = show
            policies = self._fit_learners(env, weights, [int(seeds[r][i]) for r in going], i,
                                          report, callback_every)
            for run, (w, n_dropped), policy in zip(list(going), chosen, policies):
                traj = rollout(env, policy, seed=int(seeds[run][i]))
                mu_i = feature_expectation([traj], self.gamma, self.mu_form)
                mus[run].append(mu_i)
                gap = mu_e - mu_i
                record = IRLIteration(i, w, mu_i, float(abs(w @ gap)),
                                      float(np.linalg.norm(gap)),
                                      np.asarray(policy.episode_returns_, dtype=float), policy,
                                      traj, n_dropped, regret(policy, env, w, self.gamma))
                history[run].append(record)
                if record.hyper_distance < self.epsilon:
                    converged[run] = True
                    reasons[run] = (f"D = {record.hyper_distance:.4g} < {self.epsilon:g} at "
                                    f"iteration {i}")
                    going.remove(run)
            closest = min(h[-1].hyper_distance for h in history)
            bar.set_postfix(going=len(going), D=f"{closest:.4f}")
        bar.close()
        drops = [sum(record.n_dropped for record in run_history) for run_history in history]
        if any(drops):
            logger.warning("max-margin QP infeasible: %d oldest learner rows dropped over %d "
                           "of %d runs to keep it feasible (IRLIteration.n_dropped)",
                           sum(drops), sum(d > 0 for d in drops), n_runs)
        fitted = []
        for run in range(n_runs):
            model = clone(self).set_params(random_state=random_states[run])
            model.mu_expert_ = mu_e
            model.mu_learners_ = np.array(mus[run])
            model.history_ = history[run]
            model.n_iter_ = len(history[run])
            model.converged_ = converged[run]
            model.stop_reason_ = reasons[run]
            self._choose_returned(model, mu_e, int(seeds[run][0]))
            fitted.append(model)
        return fitted

    def _choose_returned(self, model: "ApprenticeshipLearning", mu_e: NDArray[np.float64],
                         seed: int) -> None:
        """Set the fitted ``model``'s three candidate returns and the returned policy."""
        history = model.history_
        model.stopping_iteration_ = len(history) - 1  # the loop ends on the stopping iteration
        model.closest_iteration_ = int(np.argmin([r.distance for r in history]))
        model.mixture_coefficients_ = mixture_coefficients(mu_e, [r.mu for r in history])
        model.returned_iteration_ = (model.closest_iteration_
                                     if self.return_policy == "closest"
                                     else model.stopping_iteration_)
        returned = history[model.returned_iteration_]
        model.weights_ = returned.weights
        if self.return_policy == "mixture":
            model.policy_ = MixturePolicy([r.policy for r in history],
                                          model.mixture_coefficients_, random_state=seed)
            model.mu_ = model.mixture_coefficients_ @ np.array([r.mu for r in history])
        else:
            model.policy_, model.mu_ = returned.policy, returned.mu

    def _fit_learners(self, env: UAVEnv, weights: NDArray[np.float64], seeds: list[int],
                      iteration: int, callback: IRLCallback | None,
                      callback_every: int) -> list[Any]:
        """Line 9 of Algorithm 1 for every run still going: fresh clones of the learner
        trained on the rewards w_r . phi (reporting to ``callback`` as iteration
        ``iteration`` if the learner can)."""
        report = None if callback is None else (
            lambda done, returns: callback(iteration, done, returns))
        return fit_each(clone(self.learner), env, weights, seeds, callback=report,
                        callback_every=callback_every)

    @property
    def hyper_distances_(self) -> NDArray[np.float64]:
        """D of every iteration (the curve of Fig. 6)."""
        check_is_fitted(self, "history_")
        return np.array([r.hyper_distance for r in self.history_])

    def act(self, obs: NDArray[np.float32], info: dict[str, Any]) -> int:
        """The greedy action of the returned policy ``policy_``."""
        check_is_fitted(self, "policy_")
        return int(self.policy_.act(obs, info))
