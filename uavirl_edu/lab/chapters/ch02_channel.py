"""Chapter 2's exercises: the channel of section 2.1."""

from __future__ import annotations

from ...channel import los_probability
from ..checker import Exercise, close, register

register(Exercise(
    key="02-los-probability",
    title="eq. (3), the LoS probability, as a function of the elevation angle",
    reference=lambda elevation_deg, c1, c2: float(los_probability(elevation_deg, c1, c2)),
    cases=[(10.0, 9.61, 0.16), (45.0, 9.61, 0.16), (90.0, 9.61, 0.16), (30.0, 12.08, 0.11)],
    compare=close(rtol=1e-6),
    hint="eq. (3) is 1 / (1 + C1 exp(-C2 (theta - C1))), theta in degrees",
))
