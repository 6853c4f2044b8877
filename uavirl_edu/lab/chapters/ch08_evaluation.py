"""Chapter 8's exercises: counting over runs and scoring a flight (section 4).

The Wilson score interval of a count over runs, how many runs a unanimous verdict needs
before its interval lies above a given level, and the discounted return
``sum_t gamma^t w_E . phi(s_{t+1})`` of a flown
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
    if not 0.0 <= threshold < 1.0:
        raise ValueError(f"threshold = {threshold!r} is invalid: expected a level in [0, 1), "
                         "which a unanimous count can exceed")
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
    hidden_cases=[(7, 25), (24, 25), (5, 10)],
    compare=close(rtol=1e-6, atol=1e-9),
    hint="part 1's interval is a centre pulled towards 1/2 and a half-width, both shrinking "
         "with n; clip the bounds to [0, 1] and try the counts 0/25 and 25/25 by hand; return "
         "two floats",
))

register(Exercise(
    key="08-unanimous-runs",
    title="the fewest runs for which a unanimous count has its Wilson lower bound above a level",
    reference=_unanimous_runs,
    cases=[(0.5,), (0.8,), (0.9,), (0.95,), (0.99,), (0.25,)],
    hidden_cases=[(0.75,), (0.975,)],
    compare=equal(),
    hint="with every run agreeing the Wilson interval's lower bound has a simple closed form "
         "in n (work it out from part 1's formula with k = n); it grows with n, so look for "
         "the first n whose bound is strictly above the level; return an int",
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
    hint="the reward is paid on the states reached, not on the start, and the first reward "
         "is undiscounted; the state after step t has used t hops; count the terms: a path "
         "of T moves has T rewards",
))
