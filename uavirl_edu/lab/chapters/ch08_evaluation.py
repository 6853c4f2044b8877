"""Chapter 8's exercises: counting over runs and scoring a flight (section 4).

The Wilson score interval of a count over runs, how many runs a unanimous verdict needs to
exclude a coin flip, and the discounted return ``sum_t gamma^t w_E . phi(s_{t+1})`` of a flown
path (eq. (12), the reward, summed as the value of eq. (14)), from which every optimality gap
of the chapter is made.
"""

from __future__ import annotations

from collections.abc import Sequence

from ...evaluation import ChannelSetup, discounted_return
from ...reproduce import wilson_interval
from ..checker import Exercise, close, equal, register
from ..experiment_file import replay_path


def _unanimous_runs(threshold: float = 0.5) -> int:
    """The smallest n whose unanimous count n/n has a Wilson lower bound above ``threshold``."""
    n = 1
    while wilson_interval(n, n)[0] <= threshold:
        n += 1
    return n


def _return(cells: Sequence[int], powers: Sequence[int], *, setup: ChannelSetup) -> float:
    """The expert-weighted discounted return of a path, flown again in ``setup``'s env."""
    trajectory = replay_path(setup.env, list(cells), list(powers))
    return discounted_return(setup.env, trajectory, setup.scoring.weights, setup.scoring.gamma)


register(Exercise(
    key="08-wilson-interval",
    title="the 95 % Wilson score interval of a count k/n over runs",
    reference=lambda k, n: wilson_interval(k, n),
    cases=[(15, 25), (0, 25), (25, 25), (19, 25), (1, 2), (3, 4)],
    compare=close(rtol=1e-6, atol=1e-9),
    hint="p = k/n, z = 1.96: centre (p + z^2/(2n)) / (1 + z^2/n), half-width "
         "z / (1 + z^2/n) * sqrt(p(1-p)/n + z^2/(4n^2)); return (max(0, centre - half), "
         "min(1, centre + half)) as two floats",
))

register(Exercise(
    key="08-unanimous-runs",
    title="the fewest runs for which a unanimous count excludes a coin flip",
    reference=lambda: _unanimous_runs(0.5),
    compare=equal(),
    hint="for k = n the interval's lower bound is n / (n + z^2); find the smallest integer n "
         "with n / (n + 1.96^2) > 0.5",
))

register(Exercise(
    key="08-discounted-return",
    title="the discounted return of a flown path on the expert's reward (eqs. (12) and (14))",
    reference=_return,
    cases=[((0, 1, 2, 3, 9, 14, 19, 24), (0, 4, 3, 3, 2, 5, 3, 5)),
           ((0, 6, 11, 17, 22, 23, 24), (0, 5, 3, 3, 1, 1, 0)),
           ((5, 6, 7, 8, 13, 19, 24), (0, 4, 1, 2, 2, 3, 5)),
           ((0, 5, 10, 16, 17, 22, 17, 16, 11), (0, 3, 1, 0, 0, 4, 5, 3, 4))],
    inputs=("setup",),
    compare=close(rtol=1e-6, atol=1e-9),
    hint="the state after step t is (cells[t], t hops, powers[t]); sum over t = 1..T of "
         "gamma^(t-1) * (features[cells[t], t, powers[t]] @ w_E), with features = "
         "setup.env.features.values, w_E = setup.scoring.weights, gamma = setup.scoring.gamma",
))
