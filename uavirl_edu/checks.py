"""Argument checks shared by the environment and the learning loop."""

from __future__ import annotations

import numbers

import numpy as np

__all__ = ["is_integer", "is_number"]


def is_integer(value: object) -> bool:
    """True for a Python or NumPy integer; False for everything else, booleans included
    (``True`` is an ``int`` to Python, but never a cell, an action or a count here)."""
    return isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))


def is_number(value: object) -> bool:
    """True for a Python or NumPy real number (integers included); False for booleans and
    everything else."""
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))
