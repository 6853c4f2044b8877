"""Two sections of ``results.md`` on how Algorithm 1 is read: eq. (15) as printed or as the
authors' code reads it (the exact planner under both), and the three return rules of
Algorithm 1 side by side for every apprenticeship learner; and their numbers for
``results.json``."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..evaluation import METHOD_LABELS, SCENARIOS, ExperimentResult
from ..plots.labels import CHANNEL_LABELS
from .counts import _count, _median, count_text, fmt_number, markdown_table

__all__ = ["return_rules", "mu_forms", "mu_forms_markdown", "return_rules_markdown"]


def return_rules(result: ExperimentResult, channel: str, learner: str) -> dict[str, Any]:
    """Per return rule and scenario: the arrivals (the mixture's expected count, rounded
    down for its interval) and the median optimality gap over runs."""
    from ..irl.apprenticeship import RETURN_POLICIES

    out: dict[str, Any] = {}
    for rule in RETURN_POLICIES:
        out[rule] = {}
        for scenario in SCENARIOS:
            gaps, arrivals = result.return_rule_outcomes(channel, scenario, learner, rule)
            out[rule][scenario] = {"arrivals_expected": float(arrivals.sum()),
                                   "n": int(arrivals.size),
                                   "optimality_gap_median": _median(gaps)}
    return out


def mu_forms(result: ExperimentResult, channel: str) -> dict[str, Any]:
    """Per reading of eq. (15): the exact planner's Algorithm 1 per run (its w, stopping
    iteration, whether it stopped) and per scenario its arrivals and median gap."""
    out: dict[str, Any] = {}
    for form, records in result.mu_forms.get(channel, {}).items():
        out[form] = {"weights": [r.weights for r in records],
                     "stopping_iteration": [r.stopping_iteration for r in records],
                     "converged": [r.converged for r in records], "scenarios": {}}
        for scenario in SCENARIOS:
            gaps, arrivals = result.mu_form_outcomes(channel, scenario, form)
            out[form]["scenarios"][scenario] = {
                "arrivals": _count(int(arrivals.sum()), arrivals.size),
                "optimality_gap_median": _median(gaps)}
    return out


def mu_forms_markdown(result: ExperimentResult) -> list[str]:
    """Eq. (15) as printed beside the authors' code's form, with the exact planner."""
    lines: list[str] = []
    for channel in result.runs:
        forms = result.mu_forms.get(channel, {})
        if len(forms) != 2:
            continue
        (first, a), (second, b) = forms.items()
        angles = [float(np.degrees(np.arccos(np.clip(x.weights @ y.weights, -1.0, 1.0))))
                  for x, y in zip(a, b)]
        same_stop = sum(x.stopping_iteration == y.stopping_iteration for x, y in zip(a, b))
        lines += ["", f"## Eq. (15) as printed or as the authors' code reads it, "
                  f"{CHANNEL_LABELS[channel]}", "",
                  "Algorithm 1 with the exact planner (perfect RL, so the learner adds no "
                  "noise), once per run under each reading of eq. (15): *paper* sums "
                  "gamma^t phi(s_t) from t = 0, the start state included (the package's "
                  "default); *reached* sums gamma^t phi(s_{t+1}), the states reached, as the "
                  f"authors' code does. Between the two, the returned w differ by "
                  f"{fmt_number(float(np.median(angles)))} degrees in the median run (range "
                  f"{fmt_number(min(angles))}-{fmt_number(max(angles))}), and "
                  f"{same_stop}/{len(a)} runs "
                  "stop at the same iteration.", ""]
        rows = []
        for form, records in forms.items():
            cells = []
            for scenario in SCENARIOS:
                gaps, arrivals = result.mu_form_outcomes(channel, scenario, form)
                cells += [count_text(int(arrivals.sum()), arrivals.size), fmt_number(_median(gaps))]
            stops = [r.stopping_iteration + 1 for r in records]
            rows.append((form, count_text(sum(r.converged for r in records), len(records)),
                         f"{np.median(stops):g}", *cells))
        lines += markdown_table(("eq. (15) read as", f"runs stopping with D < "
                            f"{result.config.irl_epsilon:g}", "median stopping iteration",
                            "nominal: arrives", "nominal: median gap", "wind: arrives",
                            "wind: median gap"), rows)
    return lines


def return_rules_markdown(result: ExperimentResult) -> list[str]:
    """The three return rules of Algorithm 1 side by side, for every apprenticeship learner."""
    from ..irl.apprenticeship import RETURN_POLICIES

    lines: list[str] = []
    for channel in result.runs:
        lines += ["", f"## What Algorithm 1 returns, {CHANNEL_LABELS[channel]}", "",
                  "Each fitted run is scored under the three return rules of "
                  "`ApprenticeshipLearning(return_policy=...)`: *stopping* (Algorithm 1 as "
                  "written, the iteration whose D broke the loop, else the last; the "
                  "experiment flies this one), *closest* (the iteration closest to mu_E in "
                  "L2) and *mixture* (Abbeel and Ng's mixture of the iterations' policies, "
                  "one drawn per episode; its arrivals and gaps are expectations over the "
                  "draw). Arrivals are counts over runs, the mixture's an expected count.", ""]
        rows = []
        for learner in result.config.learners:
            records = result.irl_records(channel, learner)
            differ = sum(r.stopping_iteration != r.closest_iteration for r in records)
            for rule in RETURN_POLICIES:
                cells = []
                for scenario in SCENARIOS:
                    gaps, arrivals = result.return_rule_outcomes(channel, scenario, learner,
                                                                 rule)
                    count = (count_text(int(round(arrivals.sum())), arrivals.size)
                             if rule != "mixture" else f"{arrivals.sum():.1f}/{arrivals.size}")
                    cells += [count, fmt_number(_median(gaps))]
                rows.append((METHOD_LABELS[learner], rule, *cells,
                             f"{differ}/{len(records)}" if rule == "closest" else ""))
        lines += markdown_table(("learner", "return rule", "nominal: arrives",
                            "nominal: median gap", "wind: arrives", "wind: median gap",
                            "runs where closest is not stopping"), rows)
    return lines
