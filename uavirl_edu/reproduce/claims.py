"""The paper's numeric claims of section 4, each checked against an experiment's result
(:func:`claims`) or read back from its results.json (:func:`stored_claims`): the claim, the
paper's value, ours, the verdict (one of :data:`VERDICTS`, by :data:`VERDICT_RULE`) and the
reason. The check of each claim is in :mod:`~uavirl_edu.reproduce.claim_checks`."""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ..evaluation import ExperimentResult
from .claim_checks import (Check, _check_bc, _check_final_distance, _check_training_distance,
                           _check_verdict, _CheckArrival, _CheckStop, _value_verdict)
from .counts import AGREE, DIFFER, UNDECIDED, VERDICTS


MAIN_CHANNEL = "probabilistic"  # "Through all the experimental results a probabilistic
# channel ... is considered" (section 4)

VERDICT_RULE = (
    "A claim about runs (k of the n runs show the claimed outcome) agrees with the paper when "
    "the 95 % Wilson interval of k/n lies entirely above one half, differs when it lies "
    "entirely below one half, and is undecided when it contains one half (the n runs cannot "
    "tell whether most runs show the outcome). A claim about a value agrees when our value "
    "lies within the tolerance the claim states (exactly, where it states none), and differs "
    "otherwise.")
"""The one rule every verdict of :func:`claims` follows, as ``results.md`` states it."""

__all__ = ["VERDICT_RULE", "MAIN_CHANNEL", "CLAIM_IDS", "GUST_CLAIMS", "Claim", "claim_channel",
           "claims", "stored_claims", "verdict_counts", "claims_summary"]


@dataclass(frozen=True)
class Claim:
    """One numeric claim of section 4 beside what we measured.

    ``measured``, ``verdict`` (one of :data:`VERDICTS`) and ``reason`` are those of the
    probabilistic channel (the paper's default in section 4); ``measured_los`` is the same
    measurement on the LoS channel. Its fields are the keys of a claim in results.json.
    """

    id: str
    claim: str
    paper: str
    measured: str
    verdict: str
    reason: str
    measured_los: str

    def __post_init__(self) -> None:
        _check_verdict(self.verdict)


_CLAIMS: tuple[tuple[str, str, str, Callable[[ExperimentResult, str], Check]], ...] = (
    ("irl_qlearning_stops", "IRL with the Q-learning learner stops at iteration 10, "
     "D < epsilon_IRL = 0.1", "stops at iteration 10", _CheckStop("irl_qlearning", False)),
    ("irl_qlearning_stops_within_10", "IRL with the Q-learning learner stops within 10 "
     "iterations, D < 0.1 (the claim above read as a bound)", "stops at iteration 10",
     _CheckStop("irl_qlearning", True)),
    ("irl_dqn_stops", "IRL with the DQN learner stops at iteration 10, D < 0.1",
     "stops at iteration 10", _CheckStop("irl_dqn", False)),
    ("irl_dqn_stops_within_10", "IRL with the DQN learner stops within 10 iterations, "
     "D < 0.1 (the claim above read as a bound)", "stops at iteration 10",
     _CheckStop("irl_dqn", True)),
    ("irl_final_distance", "hyper distance D when IRL stops (agree within +-0.01)",
     "D = 0.057", _check_final_distance),
    ("bc_accuracy", "BC accuracy on held-out expert states (agree within +-2 points)",
     "89.08 %", _check_bc("accuracy", 89.08, 2.0, 100.0, " %")),
    ("bc_depth", "BC decision tree depth", "5", _check_bc("depth", 5, 0.0)),
    ("bc_leaves", "BC decision tree leaves", "7", _check_bc("n_leaves", 7, 0.0)),
    ("nominal_bc_step", "nominal: BC reaches the destination at step 6", "step 6",
     _CheckArrival("nominal", "bc", 6)),
    ("nominal_shortest_path_step", "nominal: the shortest path reaches the destination at "
     "step 6", "step 6", _CheckArrival("nominal", "shortest_path", 6)),
    ("nominal_dqn_step", "nominal: IRL + DQN reaches the destination at step 7", "step 7",
     _CheckArrival("nominal", "irl_dqn", 7)),
    ("nominal_random_never", "nominal: the random policy never reaches the destination",
     "never", _CheckArrival("nominal", "random", None)),
    ("wind_dqn_step", "wind: IRL + DQN reaches the destination at step 6", "step 6",
     _CheckArrival("wind", "irl_dqn", 6)),
    ("wind_bc_fails", "wind: BC does not reach the destination", "never",
     _CheckArrival("wind", "bc", None)),
    ("wind_qlearning_fails", "wind: IRL + Q-learning does not reach the destination", "never",
     _CheckArrival("wind", "irl_qlearning", None)),
    ("training_distance_probabilistic", "training, probabilistic channel: DQN ends at "
     "distance 0, Q-learning does not (0: a mean below 0.5 hops)", "DQN 0, Q-learning > 0",
     _check_training_distance("probabilistic")),
    ("training_distance_los", "training, LoS channel: Q-learning and DQN both end at "
     "distance 0 (0: a mean below 0.5 hops)", "both 0", _check_training_distance("los")),
)

CLAIM_IDS = tuple(c[0] for c in _CLAIMS)
"""Every claim :func:`claims` checks, in the order of section 4. ``irl_<learner>_stops`` is the
paper's "stops at iteration 10" as written; ``irl_<learner>_stops_within_10`` reads it as a
bound."""


GUST_CLAIMS: Mapping[str, bool] = {
    check.method: check.step is not None for _, _, _, check in _CLAIMS
    if isinstance(check, _CheckArrival) and check.scenario == "wind"}
"""Section 4.6's claim for each method the paper flies after the gust, read from the wind
claims of :data:`CLAIM_IDS`: True when the paper has it reach the destination (IRL + DQN,
"DQN found the destination cell"), False when it does not (IRL + Q-learning "fails to reach
the destination", BC "never reaches the destination cell"). A method not in it is one the
paper does not fly there, so the paper claims nothing for it."""


def claim_channel(claim_id: str, channels: Sequence[str] = (MAIN_CHANNEL, "los")) -> str:
    """The channel the verdict of claim ``claim_id`` is measured on, among ``channels`` (those
    that ran): the one its id names (``"training_distance_los"``: ``"los"``), else the main
    channel (:data:`MAIN_CHANNEL`, or the first of ``channels`` when it did not run)."""
    named = next((c for c in channels if claim_id.endswith(f"_{c}")), None)
    return named or (MAIN_CHANNEL if MAIN_CHANNEL in channels else channels[0])


def _rows(channels: Sequence[str], check: Callable[[str, str], Check | None]) -> list[Claim]:
    """Every claim of :data:`_CLAIMS` that ``channels`` allow, ``check(claim id, channel)``
    giving its check on one channel (None: leave the claim out): the main channel's, and the
    LoS measurement beside it."""
    main = claim_channel("", channels)
    rows = []
    for cid, text, paper, _ in _CLAIMS:
        channel = claim_channel(cid, channels)
        named = channel if cid.endswith(f"_{channel}") else None
        if cid.startswith("training_") and named is None:
            continue  # that channel was not run
        verdict = check(cid, channel)
        if verdict is None:
            continue
        los_check = check(cid, "los") if not named and "los" in channels and main != "los" \
            else None
        los = ("(this row is about one channel)" if named else
               los_check.measured if los_check is not None else "not run")
        rows.append(Claim(cid, text, paper, verdict.measured, verdict.verdict, verdict.reason,
                          los))
    return rows


def claims(result: ExperimentResult) -> list[Claim]:
    """Every numeric claim of section 4 (:data:`CLAIM_IDS`) beside our measurement.

    One rule gives every verdict (:data:`VERDICT_RULE`). A claim about runs counts the k of
    the n runs that show the claimed outcome: arriving at the claimed step, or never arriving
    (the most common outcome and the distribution are in ``measured``, for information); for
    "IRL stops at iteration 10", stopping with D < epsilon_IRL at iteration 10 exactly, and
    for its reading "within 10 iterations", at iteration 10 or before. It is
    :data:`AGREE` when the 95 % Wilson interval of k/n lies entirely above one half,
    :data:`DIFFER` when it lies entirely below, :data:`UNDECIDED` when it contains one half
    (:func:`~uavirl_edu.reproduce.counts.count_verdict`). A claim about a value (BC's
    accuracy, depth and leaves, the median D at the stop, the training distances) agrees when
    the mean (median for D) lies within the tolerance the claim states (exactly, where it
    states none), and differs otherwise. The verdict is the probabilistic channel's (the
    channel the paper uses throughout section 4, and the only channel of the training claims
    that name one: the LoS rows are checked on the LoS channel).
    """
    checks = {cid: check for cid, _, _, check in _CLAIMS}
    return _rows(list(result.runs), lambda cid, channel: checks[cid](result, channel))


def stored_claims(data: Mapping[str, Any]) -> list[Claim]:
    """The claims of a results.json (:func:`~uavirl_edu.lab.experiment_file.load_results`).

    A file whose claims carry a ``verdict`` gives them as they are. A file written before the
    verdicts had three values (its claims carry ``agree``, true or false) is judged again by
    :data:`VERDICT_RULE` from the numbers it stores: the stop claims from every run's
    iterations and convergence (both readings, whether the file has a row for them or not),
    the arrival claims from every run's arrival step (the reason is the stored one); a claim
    about a value keeps its stored verdict, whose rule is the same, and a claim the file does
    not hold is left out. Raises ``ValueError`` for a claim that is neither.
    """
    rows = data["claims"]
    if all("verdict" in row for row in rows):
        try:
            return [Claim(**row) for row in rows]
        except TypeError as error:
            raise ValueError(f"data is invalid: a claim has other fields than "
                             f"{list(Claim.__dataclass_fields__)} ({error})") from None
    by_id = {row["id"]: row for row in rows}
    for row in rows:
        if not isinstance(row.get("agree"), bool):
            raise ValueError(f"data is invalid: claim {row.get('id')!r} has neither a verdict "
                             "nor an agree flag")
    checks = {cid: check for cid, _, _, check in _CLAIMS}

    def check(cid: str, channel: str) -> Check | None:
        row, rule = by_id.get(cid), checks[cid]
        if isinstance(rule, (_CheckStop, _CheckArrival)):
            return rule.from_data(data, channel, row)
        if row is None:
            return None
        main = channel != "los" or cid.endswith("_los") or MAIN_CHANNEL not in data["channels"]
        return Check(_value_verdict(row["agree"]),
                     row["measured"] if main else row["measured_los"], row["reason"])

    return _rows(list(data["channels"]), check)


def verdict_counts(rows: Sequence[Claim]) -> dict[str, int]:
    """How many of ``rows`` get each verdict, in the order of :data:`VERDICTS`."""
    counts = Counter(row.verdict for row in rows)
    return {verdict: counts[verdict] for verdict in VERDICTS}


def claims_summary(rows: Sequence[Claim]) -> str:
    """One sentence: how many of the claims agree with the paper, differ, and are undecided."""
    counts = verdict_counts(rows)
    return (f"Of the paper's {len(rows)} claims, {counts[AGREE]} agree with our measurement, "
            f"{counts[DIFFER]} differ and {counts[UNDECIDED]} "
            f"{'is' if counts[UNDECIDED] == 1 else 'are'} undecided.")
