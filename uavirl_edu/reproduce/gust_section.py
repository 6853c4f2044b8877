"""The section "Beyond the paper" of ``results.md``: who flies the reward each IRL family
recovers, in both scenarios, and section 4.6's claim for unseen states checked per pairing by
the rule of the claims."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from ..evaluation import METHOD_LABELS, SCENARIOS, ExperimentResult
from ..evaluation import methods as registry
from ..plots.labels import CHANNEL_LABELS
from .claims import GUST_CLAIMS, MAIN_CHANNEL
from .counts import (AGREE, DIFFER, UNDECIDED, _count, _median, count_text, count_verdict,
                     markdown_table)

__all__ = ["beyond_the_paper", "beyond_the_paper_markdown", "beyond_the_paper_section",
           "gust_claims_table", "NO_CLAIM", "expected_to_arrive", "claim_text", "claim_verdict"]


def _verdict(k: int, n: int) -> str:
    """A majority outcome beyond the noise of n runs, by the rule of the claims
    (:func:`~uavirl_edu.reproduce.counts.count_verdict`): ``"yes"`` when the Wilson interval
    of k/n lies above 1/2, ``"no"`` when below, else ``"undecided"``."""
    return {AGREE: "yes", DIFFER: "no", UNDECIDED: "undecided"}[count_verdict(k, n)]


def beyond_the_paper(result: ExperimentResult, channel: str) -> list[dict[str, Any]]:
    """Per pairing of a reward family and who flies its reward (every method that ran whose
    registry entry names its ``reward`` and ``executor``, :mod:`uavirl_edu.evaluation.methods`):
    arrivals in both scenarios (counts with intervals), the median optimality gaps, and
    whether it arrives after the gust, :func:`_verdict` of the wind count (what section 4.6
    claims for it is :func:`expected_to_arrive`)."""
    rows = []
    for method in result.config.methods:
        family, executor = registry.get(method).reward, registry.get(method).executor
        if not executor:
            continue
        counts = {name: (sum(a is not None for a in result.arrival_steps(channel, name, method)),
                         len(result.runs[channel])) for name in SCENARIOS}
        rows.append({"family": family, "executor": executor, "method": method,
                     "label": METHOD_LABELS[method],
                     "arrivals": {name: _count(*counts[name]) for name in SCENARIOS},
                     "optimality_gap_median": {name: _median(result.optimality_gaps(
                         channel, name, method)) for name in SCENARIOS},
                     "arrives_after_gust": _verdict(*counts["wind"])})
    return rows


def beyond_the_paper_markdown(result: ExperimentResult) -> list[str]:
    """The section "Beyond the paper" of ``results.md`` (:func:`beyond_the_paper_section`) for
    the main channel of ``result``."""
    channel = MAIN_CHANNEL if MAIN_CHANNEL in result.runs else next(iter(result.runs))
    return beyond_the_paper_section(beyond_the_paper(result, channel),
                                    len(result.runs[channel]), result.config.wind_cell, channel)


def beyond_the_paper_section(rows: Sequence[Mapping[str, Any]], n: int, wind_cell: int,
                             channel: str) -> list[str]:
    """The lines of the section "Beyond the paper" of ``results.md``: every reward family x
    executor pairing in both scenarios, and section 4.6's claim for each pairing the paper
    flies checked against it (:func:`claim_verdict`). ``rows``: :func:`beyond_the_paper`'s,
    or the ``pairings`` a results.json holds (the same keys); ``n`` runs; the gust pushes the
    UAV into ``wind_cell``."""
    if not rows:
        return []
    lines = ["", f"## Beyond the paper: who flies the recovered reward, {CHANNEL_LABELS[channel]}",
             "", "The same demonstrations, two IRL families (Abbeel and Ng's Algorithm 1 with "
             "the max-margin QP; maximum causal entropy IRL), and who flies the reward each "
             "recovers: a learner that reads the five features (the paper's DQN and "
             "Q-learning) or the exact planner, which reads the state (cell, hops). Behavioural "
             "cloning has no reward.", ""]
    lines += markdown_table(("reward", "flown by", "nominal: arrives", "wind: arrives",
                        "median optimality gap, nominal / wind"),
                       [(r["family"], r["executor"],
                         count_text(r["arrivals"]["nominal"]["k"], n),
                         count_text(r["arrivals"]["wind"]["k"], n),
                         f"{r['optimality_gap_median']['nominal']:.4g} / "
                         f"{r['optimality_gap_median']['wind']:.4g}") for r in rows])
    lines += ["", "The paper's claims for unseen states (section 4.6), after the gust into cell "
              f"{wind_cell}, are one per learner it flies there: "
              + "; ".join(f"{METHOD_LABELS[m]} {claim_text(e)}" for m, e in GUST_CLAIMS.items())
              + "; it flies no other pairing. Each pairing the paper flies is checked against "
              "its own claim by the rule of the claims (the 95 % interval of the count above or "
              "below one half):", ""]
    return lines + gust_claims_table(rows, n)


def gust_claims_table(rows: Sequence[Mapping[str, Any]], n: int) -> list[str]:
    """The Markdown table (as lines) of section 4.6's claim per pairing: its arrivals after the
    gust over ``n`` runs, whether most runs arrive, the paper's claim for its learner
    (:func:`expected_to_arrive`, :func:`claim_text`) and the verdict (:func:`claim_verdict`).
    ``rows`` as for :func:`beyond_the_paper_section`."""
    return markdown_table(("condition", "after the gust", "arrives (majority)",
                      "the paper's claim for it", "verdict"),
                     [(f"{r['family']}, {r['executor']}",
                       count_text(r["arrivals"]["wind"]["k"], n), r["arrives_after_gust"],
                       claim_text(expected_to_arrive(r["method"])),
                       claim_verdict(r["arrives_after_gust"], expected_to_arrive(r["method"])))
                      for r in rows])


NO_CLAIM = "no claim"
"""The verdict of :func:`claim_verdict` on a pairing the paper does not fly after the gust."""


def expected_to_arrive(method: str) -> bool | None:
    """What section 4.6 claims for ``method`` after the gust
    (:data:`~uavirl_edu.reproduce.claims.GUST_CLAIMS`): True for IRL + DQN (it reaches the
    destination), False for IRL + Q-learning and BC (they do not), None for a method the paper
    does not fly there (the exact planner, maximum causal entropy IRL)."""
    return GUST_CLAIMS.get(method)


def claim_text(expected: bool | None) -> str:
    """The paper's claim after the gust, in words, for :func:`expected_to_arrive`'s answer."""
    return {True: "reaches the destination", False: "does not reach the destination",
            None: "none (the paper does not fly it)"}[expected]


def claim_verdict(arrives: str, expected_to_arrive: bool | None) -> str:
    """The verdict on section 4.6's claim for one pairing, by the rule of the claims
    (:data:`~uavirl_edu.reproduce.claims.VERDICT_RULE`). ``arrives``: whether most runs arrive
    after the gust (``"yes"``, ``"no"`` or ``"undecided"``, :func:`_verdict` of the count);
    ``expected_to_arrive``: the paper's claim for that learner (:func:`expected_to_arrive`).
    :data:`~uavirl_edu.reproduce.counts.AGREE` when the runs settle it as claimed,
    :data:`~uavirl_edu.reproduce.counts.DIFFER` when they settle it the other way,
    :data:`~uavirl_edu.reproduce.counts.UNDECIDED` when they do not settle it, and
    :data:`NO_CLAIM` when the paper claims nothing for the pairing (None)."""
    if arrives not in ("yes", "no", "undecided"):
        raise ValueError(f"arrives = {arrives!r} is invalid: expected 'yes', 'no' or "
                         "'undecided'")
    if expected_to_arrive is None:
        return NO_CLAIM
    if arrives == "undecided":
        return UNDECIDED
    return AGREE if (arrives == "yes") == expected_to_arrive else DIFFER
