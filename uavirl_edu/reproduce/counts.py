"""Counts over runs: the 95 % Wilson score interval, the "k/n [lo-hi]" text of every count
the report gives and the verdict on a count (:func:`count_verdict`), and the per-run summaries
of the learners' regrets (the training curves are :mod:`uavirl_edu.evaluation.curves`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._internal.checks import is_integer, is_number


# -- counts over runs ---------------------------------------------------------------------------
def wilson_interval(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of a proportion k/n (z = 1.96: 95 %).

    ``(p + z^2/2n -+ z sqrt(p(1 - p)/n + z^2/4n^2)) / (1 + z^2/n)`` with ``p = k/n``, clipped
    to [0, 1]; unlike the normal approximation it stays informative at k = 0 and k = n
    (0/25 gives (0, 0.133)).
    """
    if not is_integer(n) or n < 1:
        raise ValueError(f"n = {n!r} is invalid: expected a positive integer (runs)")
    if not is_integer(k) or not 0 <= k <= n:
        raise ValueError(f"k = {k!r} is invalid: expected an integer with 0 <= k <= n = {n}")
    if not (is_number(z) and math.isfinite(z) and z > 0):
        raise ValueError(f"z = {z!r} is invalid: expected a positive finite number")
    p, z2 = k / n, z * z
    denominator = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / denominator
    half = z / denominator * math.sqrt(p * (1.0 - p) / n + z2 / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def count_text(k: int, n: int) -> str:
    """``"k/n [lo-hi]"``: a count over runs with its 95 % Wilson score interval."""
    lo, hi = wilson_interval(k, n)
    return f"{k}/{n} [{lo:.2f}-{hi:.2f}]"


AGREE = "agree"
"""The verdict on a claim our measurement supports."""
DIFFER = "differ"
"""The verdict on a claim our measurement contradicts."""
UNDECIDED = "undecided"
"""The verdict on a count claim whose runs cannot settle it (its interval contains 1/2)."""
VERDICTS = (AGREE, DIFFER, UNDECIDED)
"""Every verdict a claim can get."""


def count_verdict(k: int, n: int) -> str:
    """The verdict on a claim that k of n runs show: :data:`AGREE` when the 95 % Wilson
    interval of k/n (:func:`wilson_interval`) lies entirely above one half, :data:`DIFFER`
    when it lies entirely below, :data:`UNDECIDED` when it contains one half.

    15/25 [0.41-0.77] is undecided, 21/25 [0.65-0.94] agrees, 4/25 [0.06-0.35] differs; a bad
    k or n raises ``ValueError`` (as :func:`wilson_interval`)."""
    lo, hi = wilson_interval(k, n)
    return AGREE if lo > 0.5 else DIFFER if hi < 0.5 else UNDECIDED


def _count(k: int, n: int) -> dict[str, Any]:
    """A count over runs for results.json: k, n and the 95 % Wilson interval."""
    return {"k": int(k), "n": int(n), "interval_95": list(wilson_interval(int(k), int(n)))}


def _returned_regrets(records: Sequence[Any], mean: bool = False) -> NDArray[np.float64]:
    """Per run: the normalised regret (from the source, or the mean over start cells) of the
    policy apprenticeship learning returned (the iteration ``returned_iteration``)."""
    return np.array([(r.mean_regrets if mean else r.regrets)[r.returned_iteration]
                     for r in records], dtype=float)


def _median(values: NDArray[np.float64]) -> float:
    finite = np.asarray(values, dtype=float)
    finite = finite[np.isfinite(finite)]
    return float(np.median(finite)) if finite.size else float("nan")


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> list[str]:
    """A Markdown table as lines: ``header``, then one line per row (a ``|`` in a cell becomes
    ``/``)."""
    cells = [[str(c).replace("|", "/") for c in row] for row in rows]
    return (["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
            + ["| " + " | ".join(row) + " |" for row in cells])


def fmt_number(x: float, digits: int = 4) -> str:
    """``x`` to ``digits`` significant digits, "n/a" when it is not finite."""
    return "n/a" if not math.isfinite(x) else f"{x:.{digits}g}"
