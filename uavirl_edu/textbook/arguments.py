"""The textbook files' argument checks: a ValueError naming the parameter, its value and what
is allowed, before any training starts (the types by :mod:`uavirl_edu._internal.checks`)."""

from __future__ import annotations

import math
from typing import Any

from .._internal.checks import is_integer, is_number

__all__ = ["check_integer", "check_number", "check_dqn_arguments"]


def check_integer(name: str, value: Any, least: int) -> None:
    """``value`` is an integer (not a bool) >= ``least``."""
    if not (is_integer(value) and value >= least):
        raise ValueError(f"{name} = {value!r} is invalid: expected an integer >= {least}")


def check_number(name: str, value: Any, low: float, high: float = math.inf, *,
                 low_open: bool = False) -> None:
    """``value`` is a real number (not a bool) in [low, high], or (low, high] with
    ``low_open``; with no ``high``, > low (or >= low)."""
    if not (is_number(value) and (low < value if low_open else low <= value)
            and value <= high):
        allowed = (f"{'>' if low_open else '>='} {low}" if high == math.inf
                   else f"in {'(' if low_open else '['}{low}, {high}]")
        raise ValueError(f"{name} = {value!r} is invalid: expected a number {allowed}")


def check_dqn_arguments(*, n_episodes: Any, batch_size: Any, buffer_size: Any,
                        learning_starts: Any, train_frequency: Any, target_update: Any,
                        hidden_sizes: Any, gamma: Any, epsilon_min: Any,
                        learning_rate: Any) -> None:
    """The arguments of :func:`uavirl_edu.textbook.algorithm_3.dqn`."""
    for name, value, least in (("n_episodes", n_episodes, 1), ("batch_size", batch_size, 1),
                               ("buffer_size", buffer_size, 1),
                               ("train_frequency", train_frequency, 1),
                               ("target_update", target_update, 0)):
        check_integer(name, value, least)
    if learning_starts is not None:
        check_integer("learning_starts", learning_starts, 0)
    if not (isinstance(hidden_sizes, (tuple, list)) and hidden_sizes
            and all(is_integer(size) and size >= 1 for size in hidden_sizes)):
        raise ValueError(f"hidden_sizes = {hidden_sizes!r} is invalid: expected a tuple of "
                         "layer widths, integers >= 1, e.g. (30, 30)")
    check_number("gamma", gamma, 0, 1)
    check_number("epsilon_min", epsilon_min, 0, 1)
    check_number("learning_rate", learning_rate, 0, 1, low_open=True)
