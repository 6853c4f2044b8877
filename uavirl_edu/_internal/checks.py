"""Argument checks shared by the environment and the learning loop."""

from __future__ import annotations

import numbers

import numpy as np

__all__ = ["is_integer", "is_number", "check_discount"]


def is_integer(value: object) -> bool:
    """True for a Python or NumPy integer; False for everything else, booleans included
    (``True`` is an ``int`` to Python, but never a cell, an action or a count here)."""
    return isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))


def is_number(value: object) -> bool:
    """True for a Python or NumPy real number (integers included); False for booleans and
    everything else."""
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def check_discount(gamma: object) -> float:
    """The discount gamma of eqs. (14)-(15) as a float; ValueError unless 0 < gamma <= 1."""
    if not (is_number(gamma) and 0.0 < float(gamma) <= 1.0):
        raise ValueError(f"gamma = {gamma!r} is invalid: expected a discount with "
                         "0 < gamma <= 1 (Table 2: 0.99)")
    return float(gamma)
