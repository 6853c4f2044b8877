"""Chapter 10's exercises: the authors' code's channel and features beside the paper's
(sections 2.1 and 3.1, eq. (11))."""

from __future__ import annotations

from typing import Any

import numpy as np

from ...sim.models import reference_code as rc
from ..checker import Exercise, close, register

register(Exercise(
    key="10-code-throughput",
    title="the authors' code's throughput, log2(1 + P |h|^2) with the power-law gain",
    reference=lambda power_mw, distance_m: float(rc.throughput(power_mw,
                                                               rc.channel_gain(distance_m))),
    cases=[(50.0, 50.0), (150.0, 50.0), (200.0, 50.0), (100.0, 70.0), (80.0, 35.0)],
    hidden_cases=[(120.0, 60.0), (60.0, 40.0)],
    compare=close(rtol=1e-6),
    hint="the code's gain falls with the fourth power of the distance (in metres), and its "
         "SNR is the power in mW times that gain, with no noise and no bandwidth: the result "
         "is in bit/s/Hz, well below 1 at 50 m",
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
    hidden_cases=[(11, 3), (20, 1)],
    inputs=("env",),
    compare=close(rtol=1e-6, atol=1e-9),
    hint="follow the code's order, which is not the paper's; every feature but the success "
         "one is scaled first and squared after, and the scaling constants are the world's "
         "(part 3 printed them); the success feature is 5, not 1",
))
