"""Lines 7-8 of Algorithm 1: the reward weights w of the next iteration (sections 3.1-3.2).

Two ways to pick w that separate the expert's feature expectation mu_E from the learners'
mu_1 ... mu_n (Abbeel and Ng, 2004):

- ``"max-margin"``: the SVM problem of eq. (17) as the QP of eqs. (19a)-(19c), solved with
  cvxopt in the standard form of eqs. (20a)-(22): P = 2 I, q = 0, G = [-mu_E; mu_1; ...;
  mu_n], h = -1 (:func:`svm_qp`, :func:`solve_max_margin`);
- ``"projection"``: the projection method, which needs no QP solver
  (:func:`projection_points`, :func:`projection_weights`).

:func:`choose_weights` is either, by name.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from cvxopt import matrix, solvers
from numpy.typing import ArrayLike, NDArray

__all__ = ["METHODS", "QPMatrices", "svm_qp", "MaxMarginSolution", "solve_max_margin",
           "max_margin_weights", "projection_points", "projection_weights", "choose_weights"]

logger = logging.getLogger("uavirl_edu.irl")
"""The ``uavirl_edu.irl`` logger: the QP's dropped rows are Algorithm 1's to report."""

METHODS = ("max-margin", "projection")
"""The two ways of choosing the reward weights w in each iteration of Algorithm 1."""

_QP_OPTIONS = {"show_progress": False}
"""cvxopt options passed to each call (never written into the global ``solvers.options``)."""
_FEASIBILITY_TOL = 1e-6
"""Largest violation of G w <= h (relative to |h| = 1) accepted from the solver."""
_WELL_SCALED = (1e-6, 1e6)
"""Range of max |mu_E| in which the QP is handed to cvxopt as it is; outside it the feature
expectations are divided by max |mu_E| first (w scales by the inverse, its direction not)."""


# -- eqs. (17)-(22): the max-margin QP -------------------------------------------------------
@dataclass(frozen=True)
class QPMatrices:
    """The standard QP form of eqs. (20a)-(20c): minimise 1/2 w'Pw + q'w subject to
    G w <= h (A, b empty)."""

    P: NDArray[np.float64]
    q: NDArray[np.float64]
    G: NDArray[np.float64]
    h: NDArray[np.float64]


def _as_mus(mu_expert: ArrayLike, mu_learners: ArrayLike
            ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Validate mu_E (k,) and the learners' mus (n, k), n >= 0."""
    mu_e = np.asarray(mu_expert, dtype=float)
    if mu_e.ndim != 1 or mu_e.size == 0 or not np.all(np.isfinite(mu_e)):
        raise ValueError(f"mu_expert = {mu_expert!r} is invalid: expected a 1-D array of "
                         "finite feature expectations")
    mus = np.asarray(mu_learners, dtype=float)
    if mus.size == 0:
        mus = mus.reshape(0, mu_e.size)
    if mus.ndim != 2 or mus.shape[1] != mu_e.size or not np.all(np.isfinite(mus)):
        raise ValueError(f"mu_learners of shape {mus.shape} is invalid: expected rows of "
                         f"{mu_e.size} finite feature expectations, one per learner")
    return mu_e, mus


def svm_qp(mu_expert: ArrayLike, mu_learners: ArrayLike) -> QPMatrices:
    """The matrices of eqs. (19)-(22) for the SVM problem (17): G of (21), h of (22).

    P = 2 I_k and q = 0 make the objective ||w||^2; the first row of G and h is the expert's
    constraint w . mu_E >= 1 written as -mu_E . w <= -1, the other rows are the learners'
    constraints mu_i . w <= -1.
    """
    mu_e, mus = _as_mus(mu_expert, mu_learners)
    k = mu_e.size
    return QPMatrices(P=2.0 * np.eye(k), q=np.zeros(k), G=np.vstack([-mu_e, mus]),
                      h=-np.ones(1 + mus.shape[0]))


@dataclass(frozen=True)
class MaxMarginSolution:
    """What :func:`solve_max_margin` found.

    ``weights`` is the unit-norm w; ``raw_weights`` the QP optimum (its norm is 1 / margin);
    ``qp`` the problem actually solved, after dropping the ``n_dropped`` oldest learner rows
    that made it infeasible.
    """

    weights: NDArray[np.float64]
    raw_weights: NDArray[np.float64]
    qp: QPMatrices
    n_dropped: int

    @property
    def margin(self) -> float:
        """Half the gap between the hyperplanes w . mu = +1 and -1: 1 / ||w_raw||."""
        return float(1.0 / np.linalg.norm(self.raw_weights))


def _solve_qp(qp: QPMatrices) -> NDArray[np.float64] | None:
    """cvxopt's default QP solver, quiet; None unless it reports an optimal, feasible point."""
    try:
        result = solvers.qp(matrix(qp.P), matrix(qp.q), matrix(qp.G), matrix(qp.h),
                            options=_QP_OPTIONS)
    except (ArithmeticError, ValueError) as err:  # e.g. "domain error" on infeasible sets
        logger.debug("cvxopt failed on a %d-row QP: %s", qp.G.shape[0], err)
        return None
    w = np.array(result["x"]).ravel()
    if result["status"] != "optimal" or np.max(qp.G @ w - qp.h) > _FEASIBILITY_TOL:
        return None
    return w


def solve_max_margin(mu_expert: ArrayLike, mu_learners: ArrayLike) -> MaxMarginSolution:
    """Eqs. (19a)-(19c): min ||w||^2 s.t. w . mu_E >= 1 and w . mu_i <= -1 for every learner i.

    **Infeasibility.** When no w separates mu_E from the learners through the origin (mu_E
    lies in the cone of the learners' mus, which happens as the learners approach the expert),
    cvxopt stops with status ``"unknown"`` or raises a "domain error"; it may do the same on a
    barely separable set (margin ~1e-3). Then, as the authors' code does, the oldest learner
    row is dropped and the QP solved again, until it is feasible; each drop is logged at
    debug level on the ``uavirl_edu.irl`` logger and counted in ``n_dropped``. With no
    learner row left only the expert's constraint remains, whose answer is
    w = mu_E / ||mu_E||^2 in closed form, so this never fails for a nonzero finite mu_E. A
    solver's answer is accepted only with status ``"optimal"`` and every constraint met,
    never silently.

    **Scale.** The constraints are homogeneous: dividing every mu by s divides nothing but
    multiplies w by s. When max |mu_E| is far from 1 (:data:`_WELL_SCALED`) the QP is solved
    on mu / s with s = max |mu_E| and w is rescaled, so the unit-norm weights stay exact for
    feature expectations as small as 1e-300 or as large as 1e300.
    """
    mu_e, mus = _as_mus(mu_expert, mu_learners)
    if not np.any(mu_e):
        raise ValueError("mu_expert is all zeros: expected a nonzero feature expectation "
                         "(w . mu_E >= 1 cannot hold)")
    scale = float(np.max(np.abs(mu_e)))
    if _WELL_SCALED[0] <= scale <= _WELL_SCALED[1]:
        scale = 1.0
    for n_dropped in range(mus.shape[0]):
        w = _solve_qp(svm_qp(mu_e / scale, mus[n_dropped:] / scale))
        if w is not None:
            return MaxMarginSolution(w / np.linalg.norm(w), w / scale,
                                     svm_qp(mu_e, mus[n_dropped:]), n_dropped)
        logger.debug("max-margin QP infeasible with %d learner rows: dropping the oldest "
                     "learner row and solving again", mus.shape[0] - n_dropped)
    # the expert's constraint alone: min ||w|| on w . mu_E = 1, i.e. w = mu_E / ||mu_E||^2
    w = (mu_e / scale) / ((mu_e / scale) @ (mu_e / scale))
    return MaxMarginSolution(w / np.linalg.norm(w), w / scale, svm_qp(mu_e, mus[:0]),
                             mus.shape[0])


def max_margin_weights(mu_expert: ArrayLike, mu_learners: ArrayLike) -> NDArray[np.float64]:
    """The unit-norm w of eqs. (19a)-(19c) (see :func:`solve_max_margin` for infeasible sets)."""
    return solve_max_margin(mu_expert, mu_learners).weights


# -- the projection method (Abbeel and Ng, 2004, section 3.1) -------------------------------
def projection_points(mu_expert: ArrayLike, mu_learners: ArrayLike) -> NDArray[np.float64]:
    """The points mu_bar_0, ..., mu_bar_n of the projection method, one per learner row.

    mu_bar_0 = mu_0; mu_bar_i is the point of the segment [mu_bar_{i-1}, mu_i] closest to
    mu_E. Abbeel and Ng project onto the whole line; clipping to the segment keeps mu_bar a
    mixture of the policies found (with an exact learner the two agree). Either way
    ||mu_E - mu_bar_i|| never increases.
    """
    mu_e, mus = _as_mus(mu_expert, mu_learners)
    if mus.shape[0] == 0:
        raise ValueError("mu_learners is empty: the projection method needs at least the "
                         "initial (random) policy's feature expectation")
    points = np.empty_like(mus)
    points[0] = mus[0]
    for i in range(1, mus.shape[0]):
        step = mus[i] - points[i - 1]
        length2 = float(step @ step)
        t = 0.0 if length2 == 0.0 else float(np.clip(step @ (mu_e - points[i - 1]) / length2,
                                                     0.0, 1.0))
        points[i] = points[i - 1] + t * step
    return points


def projection_weights(mu_expert: ArrayLike, mu_learners: ArrayLike) -> NDArray[np.float64]:
    """The projection method's w = (mu_E - mu_bar) / ||mu_E - mu_bar|| (unit norm)."""
    mu_e, _ = _as_mus(mu_expert, mu_learners)
    w = mu_e - projection_points(mu_expert, mu_learners)[-1]
    norm = float(np.linalg.norm(w))
    if norm == 0.0:
        raise ValueError("mu_expert equals the projection point: a mixture of the learners "
                         "already matches the expert, so no direction w separates them")
    return w / norm


def choose_weights(method: str, mu_expert: ArrayLike, mu_learners: ArrayLike
                   ) -> tuple[NDArray[np.float64], int]:
    """Lines 7-8 of Algorithm 1 by ``method`` (one of :data:`METHODS`): the unit-norm w, and
    the oldest learner rows the max-margin QP dropped to find it (0 for projection)."""
    if method == "projection":
        return projection_weights(mu_expert, mu_learners), 0
    solution = solve_max_margin(mu_expert, mu_learners)
    return solution.weights, solution.n_dropped
