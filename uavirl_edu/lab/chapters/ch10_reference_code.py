"""Chapter 10's exercises: the authors' code's channel and features beside the paper's
(sections 2.1 and 3.1, eq. (11))."""

from __future__ import annotations

from typing import Any

import numpy as np

from ... import reference_code as rc
from ..checker import Exercise, close, register

register(Exercise(
    key="10-code-throughput",
    title="the authors' code's throughput, log2(1 + P |h|^2) with the power-law gain",
    reference=lambda power_mw, distance_m: float(rc.throughput(power_mw,
                                                               rc.channel_gain(distance_m))),
    cases=[(50.0, 50.0), (150.0, 50.0), (200.0, 50.0), (100.0, 70.0), (80.0, 35.0)],
    compare=close(rtol=1e-6),
    hint="the gain is |h|^2 = 2 G^2 / d^4 with G = 100 and d in metres; the throughput is "
         "log2(1 + P_mW |h|^2), no noise and no bandwidth",
))


def _code_features(cell: int, power_index: int, *, env: Any) -> np.ndarray:
    """The reference-code feature vector of the state reached (cell, power index) in ``env``
    (a reference-code world): the package's feature table, the same for every hop count."""
    return np.asarray(env.features.values[int(cell), 0, int(power_index)], dtype=float)


register(Exercise(
    key="10-code-features",
    title="the authors' code's five features of a state reached (cell, power)",
    reference=_code_features,
    cases=[(9, 4), (14, 5), (24, 5), (16, 0), (4, 2)],
    inputs=("env",),
    compare=close(rtol=1e-6, atol=1e-9),
    hint="in the code's order: (hops to 24 / 6)^2; 5 in cell 24 else 0; ((n(c) - 4) / 25)^2; "
         "(T(P) / T(200 mW))^2; ((I(c, P) - I_min) / (I_max - I_min))^2, each of the last "
         "four squared after scaling",
))
