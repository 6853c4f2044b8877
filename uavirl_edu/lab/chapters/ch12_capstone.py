"""Chapter 12's exercises (the capstone): a hand-flown demonstration, its feature expectation
mu_E of eq. (15), and apprenticeship learning (Algorithm 1) on it."""

from __future__ import annotations

from typing import Any

from ...irl.apprenticeship import feature_expectation
from ..checker import Exercise, close, register, same_list

register(Exercise(
    key="12-mu-e",
    title="eq. (15), the feature expectation mu_E of your demonstration (gamma = 0.99)",
    reference=lambda *, demonstration: feature_expectation([demonstration], 0.99),
    inputs=("demonstration",),
    compare=close(rtol=1e-6, atol=1e-9),
    hint="eq. (15) as printed counts every state of your flight from the start, the first one "
         "undiscounted; one row of demonstration.obs per state, so T moves give T + 1 rows",
))


def _matching_iterations(*, al: Any, demonstration: Any) -> list[int]:
    """The iterations (numbered from 1) of Algorithm 1 whose policy, flown from the source,
    visits exactly the cells of ``demonstration``."""
    cells = [int(c) for c in demonstration.cells]
    return [int(record.iteration) for record in al.history_
            if [int(c) for c in record.trajectory.cells] == cells]


register(Exercise(
    key="12-matching-iterations",
    title="the iterations of Algorithm 1 whose policy flies exactly the cells of your flight",
    reference=_matching_iterations,
    inputs=("al", "demonstration"),
    compare=same_list("the list of the iterations that fly your cells"),
    hint="Algorithm 1 keeps one record per iteration, with the flight its policy flew from the "
         "source; compare each flight's cells with yours, cell by cell and in order (the "
         "powers do not count), and collect the iteration numbers, counted from 1 as the "
         "records count them; an empty list is a possible answer",
))
register(Exercise(
    key="12-hyper-distance",
    title="the hyper distance D = |w . (mu_E - mu_i)| of the last iteration of Algorithm 1",
    reference=lambda *, al: float(al.hyper_distances_[-1]),
    inputs=("al",),
    compare=close(rtol=1e-6, atol=1e-9),
    hint="D measures the gap between the two feature expectations only along the last "
         "iteration's weights: project mu_E - mu_i on w and drop the sign (not the length of "
         "mu_E - mu_i)",
))
