"""Feature maps x(s) for Q-learning with linear function approximation (Algorithm 2).

Algorithm 2 stays linear in its parameters, ``Q(s, a) = theta_a . x(s)`` (eq. (25)), with
``x(s) = [1, b(phi(s))]``: a bias and a basis ``b`` of the five features (``"onehot"``: just
``b``, see :func:`has_bias`), or of the Markov observation when the learner reads that
(:mod:`~uavirl_edu.sim.observations`; then ``phi`` below stands for it). A basis is a
scikit-learn transformer fitted on the environment's *distinct observations* (the rows of
its feature table, as float32 observations), never on training data, so it is deterministic:

``"raw"``
    ``b(phi) = phi``: the paper's eq. (25), 1 + 5 numbers per action.
``"onehot"``
    the one-hot of the nearest distinct observation (:class:`NearestObservationOneHot`):
    one indicator per distinct feature vector of the table (1,188 in the default world), so
    ``theta_a`` holds one value per observation, a tabular Q on what the agent can see. An
    observation not in the table (another world, a gust) takes the indicator of its nearest
    table row.

Any other scikit-learn transformer (``fit``/``transform``, dense or scipy-sparse output, for
example ``Nystroem`` or ``KBinsDiscretizer``) can be passed as the basis object itself.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator, TransformerMixin, clone
from sklearn.neighbors import NearestNeighbors
from sklearn.preprocessing import FunctionTransformer

from .._internal.constraints import AnyOf, Options, Predicate, check_value
from ..sim.models import N_FEATURES

__all__ = ["BASES", "BASIS", "NearestObservationOneHot", "BasisTable", "check_basis",
           "has_bias", "distinct_observations", "fit_basis", "basis_table", "transform"]

BASES = ("raw", "onehot")
"""The named bases of :class:`~uavirl_edu.learners.QLearningLFA`."""
BASIS = AnyOf(Options(BASES), Predicate(
    lambda basis: callable(getattr(basis, "fit", None))
    and callable(getattr(basis, "transform", None)),
    "a scikit-learn transformer (fit/transform)"))
"""The ``basis`` of :class:`~uavirl_edu.learners.QLearningLFA`: a name of :data:`BASES` or a
transformer object."""


class NearestObservationOneHot(TransformerMixin, BaseEstimator):
    """One-hot of the nearest row of the fitted observations (Euclidean, scikit-learn's
    ``NearestNeighbors``): a sparse (n, n_observations) indicator matrix."""

    def fit(self, X: ArrayLike, y: Any = None) -> "NearestObservationOneHot":
        self.observations_ = np.unique(np.asarray(X, dtype=float), axis=0)
        self.neighbors_ = NearestNeighbors(n_neighbors=1).fit(self.observations_)
        return self

    def transform(self, X: ArrayLike) -> sp.csr_matrix:
        rows = np.asarray(X, dtype=float)
        nearest = self.neighbors_.kneighbors(rows, return_distance=False)[:, 0]
        n = rows.shape[0]
        return sp.csr_matrix((np.ones(n), (np.arange(n), nearest)),
                             shape=(n, self.observations_.shape[0]))


def check_basis(basis: object) -> None:
    """ValueError unless ``basis`` meets :data:`BASIS`."""
    check_value("basis", basis, BASIS)


def distinct_observations(phi: ArrayLike) -> NDArray[np.float64]:
    """The distinct rows of an observation table (n, size), (n, 5) for the features, at the
    observations' float32 precision."""
    rows = _rows(phi)
    return np.unique(rows.astype(np.float32), axis=0).astype(float)


def fit_basis(basis: object, observations: NDArray[np.float64]) -> Any:
    """A fitted transformer for ``basis`` (a name or an object, cloned), fitted on
    ``observations`` (from :func:`distinct_observations`); ValueError if it is not finite."""
    check_basis(basis)
    if basis == "raw":
        transformer = FunctionTransformer()
    elif basis == "onehot":
        transformer = NearestObservationOneHot()
    else:
        transformer = clone(basis)
    transformer.fit(observations)
    transform(transformer, observations, basis)  # checks the output
    return transformer


def transform(transformer: Any, phi: ArrayLike, basis: object = "basis"
              ) -> NDArray[np.float64] | sp.csr_matrix:
    """``b(phi)`` for rows ``phi`` (n, size), (n, 5) for the features: dense float or CSR,
    checked finite, n rows."""
    rows = _rows(phi)
    out = transformer.transform(rows)
    out = sp.csr_matrix(out, dtype=float) if sp.issparse(out) else np.asarray(out, dtype=float)
    values = out.data if sp.issparse(out) else out
    if out.ndim != 2 or out.shape[0] != rows.shape[0]:
        raise ValueError(f"basis = {basis!r} is invalid: its output has shape {out.shape}, "
                         f"expected ({rows.shape[0]}, n_columns)")
    if not np.isfinite(values).all():
        raise ValueError(f"basis = {basis!r} is invalid: its output is not finite")
    return out


@dataclass(frozen=True)
class BasisTable:
    """``x(s)`` of every state, as ``k`` stored entries per state:
    ``x(s)[columns[s, j]] = values[s, j]``, every other entry 0. A dense basis stores every
    column (``columns[s] = 0..n_columns-1``); a sparse one its nonzeros, padded with column
    ``n_columns`` (one spare column past the model, value 0)."""

    columns: NDArray[np.int64]
    values: NDArray[np.float64]
    n_columns: int


def has_bias(basis: object) -> bool:
    """Whether ``x(s)`` leads with a bias 1: every basis but ``"onehot"``, whose indicators
    sum to 1 already (a bias there would tie every observation's Q together)."""
    return not (isinstance(basis, str) and basis == "onehot")


def basis_table(transformer: Any, phi: ArrayLike, basis: object = "basis") -> BasisTable:
    """The :class:`BasisTable` of the states' observations ``phi`` (n_states, size)."""
    out = transform(transformer, phi, basis)
    n = out.shape[0]
    bias = has_bias(basis)
    n_columns = int(bias) + out.shape[1]
    if not sp.issparse(out):
        values = np.hstack([np.ones((n, 1)), out]) if bias else out
        columns = np.broadcast_to(np.arange(n_columns), values.shape).copy()
        return BasisTable(columns, values, n_columns)
    full = sp.hstack([sp.csr_matrix(np.ones((n, 1))), out], format="csr") if bias else out
    full.eliminate_zeros()
    full.sort_indices()
    counts = np.diff(full.indptr)
    k = int(counts.max())
    columns = np.full((n, k), n_columns, dtype=np.int64)
    values = np.zeros((n, k))
    slot = np.arange(full.nnz) - np.repeat(full.indptr[:-1], counts)
    rows = np.repeat(np.arange(n), counts)
    columns[rows, slot], values[rows, slot] = full.indices, full.data
    return BasisTable(columns, values, n_columns)


def _rows(phi: ArrayLike) -> NDArray[np.float64]:
    """``phi`` as float rows: one observation (size,) as one row, a table (n, size) as it is."""
    rows = np.asarray(phi, dtype=float)
    return rows.reshape(-1, rows.shape[-1] if rows.ndim else N_FEATURES)
