"""Abbeel and Ng's mixture (2004, section 3): the policy whose feature expectation is the point
of the convex hull of mu_1 ... mu_n closest to mu_E, one of the three policies that
:class:`~uavirl_edu.irl.apprenticeship.ApprenticeshipLearning` can return beside Algorithm 1's.

The mixture coefficients solve the small QP

    min_lambda ||mu_E - sum_i lambda_i mu_i||^2   s.t.  lambda_i >= 0,  sum_i lambda_i = 1,

handed to cvxopt in its standard form (P = 2 M M', q = -2 M mu_E, G = -I, h = 0, A = 1', b = 1,
with the mu_i as the rows of M). The mixture is flown as a stochastic policy that draws one
member per episode with probabilities lambda, so its expected feature expectation is
``sum_i lambda_i mu_i`` and its expected return under any w the lambda-weighted mean of its
members' returns.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from cvxopt import matrix, solvers
from numpy.typing import ArrayLike, NDArray

from .weights import _QP_OPTIONS, _as_mus

__all__ = ["mixture_coefficients", "MixturePolicy"]

_MIXTURE_QP_OPTIONS = {**_QP_OPTIONS, "abstol": 1e-12, "reltol": 1e-10, "feastol": 1e-10}
"""cvxopt options of the mixture QP: tighter than the defaults, whose absolute tolerance on
the squared distance (1e-7) is coarse beside the distances of nearby feature expectations."""
_SIMPLEX_TOL = 1e-9
"""Coefficients below this are set to zero before the coefficients are renormalised."""


def mixture_coefficients(mu_expert: ArrayLike, mu_learners: ArrayLike) -> NDArray[np.float64]:
    """The lambda (one per row of ``mu_learners``, >= 0, summing to 1) whose mixture
    ``lambda @ mu_learners`` is the point of the learners' convex hull closest to ``mu_expert``
    in the L2 norm (the QP of the module docstring, solved with cvxopt)."""
    mu_e, mus = _as_mus(mu_expert, mu_learners)
    n = mus.shape[0]
    if n == 0:
        raise ValueError("mu_learners has no rows: expected the feature expectation of at "
                         "least one learned policy")
    if n == 1:
        return np.ones(1)
    scale = max(float(np.max(np.abs(mus))), float(np.max(np.abs(mu_e))), 1e-300)
    m, target = mus / scale, mu_e / scale
    result = solvers.qp(matrix(2.0 * m @ m.T), matrix(-2.0 * m @ target), matrix(-np.eye(n)),
                        matrix(np.zeros(n)), matrix(np.ones((1, n))), matrix(np.ones(1)),
                        options=_MIXTURE_QP_OPTIONS)
    if result["status"] != "optimal":
        raise ArithmeticError(f"cvxopt did not solve the mixture QP over {n} feature "
                              f"expectations (status {result['status']!r})")
    coefficients = np.array(result["x"]).ravel()
    coefficients[coefficients < _SIMPLEX_TOL] = 0.0
    return coefficients / coefficients.sum()


class MixturePolicy:
    """A stochastic policy that, at the start of every episode (``info["hops"] == 0``), draws
    one of ``members`` with ``probabilities`` and flies it for the whole episode.

    ``members`` are greedy policies with ``act(obs, info)``; ``probabilities`` are >= 0 and sum
    to 1; ``random_state`` seeds the draws. ``member_`` is the index of the member flying the
    current episode (None before the first).
    """

    def __init__(self, members: Sequence[Any], probabilities: ArrayLike,
                 random_state: int | np.random.Generator | None = None) -> None:
        members = list(members)
        probabilities = np.asarray(probabilities, dtype=float)
        if not members:
            raise ValueError("members = [] is invalid: expected at least one policy")
        if probabilities.shape != (len(members),) or np.any(probabilities < 0) \
                or not np.all(np.isfinite(probabilities)) \
                or not np.isclose(probabilities.sum(), 1.0, rtol=0.0, atol=1e-9):
            raise ValueError(f"probabilities = {probabilities.tolist()!r} is invalid: expected "
                             f"{len(members)} numbers >= 0 that sum to 1, one per member")
        self.members = members
        self.probabilities = probabilities
        self.rng = np.random.default_rng(random_state)
        self.member_: int | None = None

    def act(self, obs: NDArray[np.float32], info: dict[str, Any]) -> int:
        if self.member_ is None or int(info["hops"]) == 0:
            self.member_ = int(self.rng.choice(len(self.members), p=self.probabilities))
        return int(self.members[self.member_].act(obs, info))

    def expectation(self, values: ArrayLike) -> float:
        """The expectation over the draw of one member of a per-member quantity ``values``
        (e.g. each member's return or arrival): ``probabilities @ values``."""
        values = np.asarray(values, dtype=float)
        if values.shape != self.probabilities.shape:
            raise ValueError(f"values has shape {values.shape}: expected one value per member, "
                             f"shape {self.probabilities.shape}")
        return float(self.probabilities @ values)
