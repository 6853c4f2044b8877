"""The file of a fitted QLearningLFA (Algorithm 2): an ``.npz`` of arrays, no pickle.

:func:`save_qlearning` and :func:`load_qlearning` are
:meth:`QLearningLFA.save <uavirl_edu.learners.qlearning_lfa.QLearningLFA.save>` and
:meth:`QLearningLFA.load <uavirl_edu.learners.qlearning_lfa.QLearningLFA.load>`; the layout is
:data:`QLEARNING_FILE` (:class:`~uavirl_edu.learners.persistence.ModelFile`).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..sim.env import N_MOVES
from ..sim.models import N_FEATURES
from .._internal.loading import check_params, plain_params, short_repr
from ..sim.observations import ObservationEncoding
from .basis import BASES, basis_table, distinct_observations, fit_basis
from .persistence import Estimator, ModelFile

__all__ = ["QLEARNING_FILE", "save_qlearning", "load_qlearning"]

QLEARNING_FILE = ModelFile(
    format="uavirl_edu.QLearningLFA", version=5, what="QLearningLFA",
    fields=("format", "version", "params", "theta", "episode_returns", "weights",
            "basis_observations", "n_cells", "hop_limit", "sha256"))
"""Format version 5 (with a checksum): ``format``, ``version``, ``params`` (JSON,
``observation`` among them), ``theta``, ``episode_returns``, ``weights``,
``basis_observations``, ``n_cells`` and ``hop_limit`` (the world of the observation
encoding) and ``sha256``."""


def save_qlearning(model: Any, path: str | os.PathLike) -> Path:
    """Write ``model``'s parameters and linear models to ``path`` (.npz, atomically)."""
    if not isinstance(model.basis, str):
        raise ValueError(f"basis = {model.basis!r} cannot be saved: expected one of "
                         f"{list(BASES)} (a transformer object is not stored, no pickle)")
    fields: dict[str, NDArray] = {
        "format": np.array(QLEARNING_FILE.format), "version": np.array(QLEARNING_FILE.version),
        "params": np.array(json.dumps(plain_params(model.get_params()))),
        "theta": np.asarray(model.theta_, dtype=float),
        "episode_returns": np.asarray(model.episode_returns_, dtype=float),
        "weights": np.asarray(model.weights_, dtype=float),
        "basis_observations": np.asarray(model.basis_observations_, dtype=float),
        "n_cells": np.array(model.observation_encoding_.n_cells),
        "hop_limit": np.array(model.observation_encoding_.hop_limit)}
    return QLEARNING_FILE.write(path, fields, lambda handle, arrays: np.savez(handle, **arrays),
                                stored=np.array)


def load_qlearning(cls: type[Estimator], path: str | os.PathLike) -> Estimator:
    """Read a model written by :func:`save_qlearning` (no pickle) as a fitted ``cls``; every
    defect is a ``ValueError`` naming the file and the field. The basis is refitted on the
    stored distinct observations (deterministic)."""
    check = QLEARNING_FILE.checker(path)
    fields = check.npz()
    check.members(fields, ("format", "version"), fields)  # the layout's version first
    QLEARNING_FILE.check_header(check, check.text("format", fields["format"]),
                                check.integer("version", fields["version"]))
    check.members(fields, QLEARNING_FILE.fields)
    check.checksum(fields)
    returns = check.array("episode_returns", fields["episode_returns"], float, (None,))

    def validate(model: Any) -> None:
        if model.n_episodes != returns.shape[0]:  # before the schedule is built
            raise ValueError(f"n_episodes = {short_repr(model.n_episodes)} is invalid: "
                             f"field 'episode_returns' holds {returns.shape[0]} returns")
        model._validate_params()

    model = check_params(check, cls, check.json("params", fields["params"]), validate)
    weights = check.array("weights", fields["weights"], float, (N_FEATURES,))
    encoding = ObservationEncoding(model.observation,
                                   check.integer("n_cells", fields["n_cells"], low=1),
                                   check.integer("hop_limit", fields["hop_limit"], low=1))
    observations = check.array("basis_observations", fields["basis_observations"], float,
                               (None, encoding.size))
    with np.errstate(over="ignore"):  # values past float32 are not observations
        distinct = distinct_observations(observations)
    if not (observations.shape[0] and np.array_equal(distinct, observations)):
        raise check.error(f"holds {observations.shape[0]} rows, expected at least one, "
                          "distinct, sorted and at float32 precision (the distinct "
                          "observations the basis is fitted on)", "basis_observations")
    try:
        basis = fit_basis(model.basis, observations)
        n_columns = basis_table(basis, observations[:1], model.basis).n_columns
    except ValueError as error:
        raise check.error(f"cannot fit the basis: {error}", "basis_observations") from error
    theta = check.array("theta", fields["theta"], float, (None, n_columns))
    if not (theta.shape[0] and theta.shape[0] % N_MOVES == 0):
        raise check.error(f"has shape {theta.shape}, expected (n_actions, {n_columns}) with "
                          f"n_actions a positive multiple of {N_MOVES}", "theta")
    model.theta_, model.episode_returns_, model.weights_ = theta, returns, weights
    model.basis_, model.basis_observations_ = basis, observations
    model.observation_encoding_ = encoding
    return model
