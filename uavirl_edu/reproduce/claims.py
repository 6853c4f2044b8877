"""The paper's numeric claims of section 4, each checked against an experiment's result
(:func:`claims`) or read back from its results.json (:func:`stored_claims`): the claim, the
paper's value, ours, the verdict (one of :data:`VERDICTS`, by :data:`VERDICT_RULE`) and the
reason."""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..evaluation import METHOD_LABELS, ExperimentResult, channel_feature_gap, make_scenarios
from ..evaluation.curves import episodes_per_iteration
from .counts import AGREE, DIFFER, UNDECIDED, VERDICTS, count_text, count_verdict


MAIN_LEARNERS = ("irl_qlearning", "irl_dqn")
"""The package's two apprenticeship learners, which every experiment trains; the paper's
claims of section 4 are checked on them (the paper settings appear in the tables)."""
MAIN_CHANNEL = "probabilistic"  # "Through all the experimental results a probabilistic
# channel ... is considered" (section 4)
PAPER_STOP_ITERATION = 10
"""The IRL iteration at which the paper's hyper distance D falls below epsilon_IRL (Fig. 6)."""

VERDICT_RULE = (
    "A claim about runs (k of the n runs show the claimed outcome) agrees with the paper when "
    "the 95 % Wilson interval of k/n lies entirely above one half, differs when it lies "
    "entirely below one half, and is undecided when it contains one half (the n runs cannot "
    "tell whether most runs show the outcome). A claim about a value agrees when our value "
    "lies within the tolerance the claim states (exactly, where it states none), and differs "
    "otherwise.")
"""The one rule every verdict of :func:`claims` follows, as ``results.md`` states it."""

__all__ = ["VERDICT_RULE", "MAIN_LEARNERS", "MAIN_CHANNEL", "PAPER_STOP_ITERATION", "CLAIM_IDS",
           "GUST_CLAIMS", "Check", "Claim", "claim_channel", "arrival_summary", "claims",
           "stored_claims", "verdict_counts", "claims_summary"]


def _check_verdict(verdict: object) -> None:
    if verdict not in VERDICTS:
        raise ValueError(f"verdict = {verdict!r} is invalid: expected one of {list(VERDICTS)}")


# -- the paper's claims -------------------------------------------------------------------------
@dataclass(frozen=True)
class Check:
    """The outcome of checking one claim on one channel: its verdict (one of
    :data:`VERDICTS`), what we measured and why."""

    verdict: str
    measured: str
    reason: str

    def __post_init__(self) -> None:
        _check_verdict(self.verdict)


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


def _value_verdict(within_tolerance: bool) -> str:
    """The verdict on a claim about a value: agree within the claim's tolerance, else differ."""
    return AGREE if within_tolerance else DIFFER


def _undecided(n: int, outcome: str) -> str:
    return (f"the interval contains one half: {n} runs cannot tell whether more or fewer than "
            f"half of the runs {outcome}")


def arrival_summary(steps: Sequence[int | None]) -> tuple[int | None, str]:
    """The most common arrival step (None = never) and a phrase such as
    "step 6 in 24/25 runs, never in 1/25"."""
    counts = Counter(steps)
    ranked = sorted(counts.items(), key=lambda kv: (-kv[1], kv[0] is None, kv[0] or 0))
    parts = [f"{'never' if k is None else f'step {k}'} in {v}/{len(steps)} runs"
             for k, v in ranked]
    return ranked[0][0], ", ".join(parts)


def _stop_check(iterations: Sequence[int], converged: Sequence[bool], within: bool,
                epsilon: float, max_iter: int, episodes: int, label: str) -> Check:
    """The claim "IRL stops at iteration 10" (``within``: "within 10 iterations") on the runs
    of one learner: ``iterations[r]`` IRL iterations ran in run r, ``converged[r]`` whether
    its D fell below ``epsilon``; k counts the runs that stop at iteration 10 exactly (at
    iteration 10 or before), n every run."""
    at, n = PAPER_STOP_ITERATION, len(iterations)
    stops = [int(i) for i, c in zip(iterations, converged) if c]
    k = sum(i <= at for i in stops) if within else sum(i == at for i in stops)
    verdict = count_verdict(k, n)
    when = f"within {at} iterations" if within else f"at iteration {at}"
    measured = f"{count_text(k, n)} runs stop with D < {epsilon:g} {when}"
    if stops:
        measured += (f" ({len(stops)}/{n} stop at all, at iterations: median "
                     f"{np.median(stops):g}, range {min(stops)}-{max(stops)})")
    else:
        measured += " (no run stops)"
    learner = f"{label} ({episodes} training episodes per iteration)"
    if verdict == UNDECIDED:
        reason = _undecided(n, f"stop {when}")
    elif within:
        reason = (f"{learner} matches mu_E of the exact expert within the iteration budget"
                  if verdict == AGREE else
                  f"with {episodes} training episodes per iteration the learned policy stays "
                  f"too far from mu_E in {n - k} of {n} runs")
    elif verdict == AGREE:
        reason = f"{learner} gets D below epsilon_IRL at iteration {at}, as the paper's does"
    elif stops:
        reason = (f"{learner} gets D below epsilon_IRL in {len(stops)} of {n} runs, in {k} of "
                  f"them at iteration {at} (median iteration {np.median(stops):g})")
    else:
        reason = f"no run of {learner} gets D below epsilon_IRL within {max_iter} iterations"
    if max_iter < at:
        reason += f"; the experiment runs at most {max_iter} IRL iterations, fewer than {at}"
    return Check(verdict, measured, reason)


@dataclass(frozen=True)
class _CheckStop:
    """The stop claim of one learner, as written (at iteration 10) or ``within`` 10."""

    learner: str
    within: bool

    def __call__(self, result: ExperimentResult, channel: str) -> Check:
        cfg = result.config
        records = result.irl_records(channel, self.learner)
        return _stop_check([r.n_iterations for r in records], [r.converged for r in records],
                           self.within, cfg.irl_epsilon, cfg.irl_max_iter,
                           episodes_per_iteration(cfg, self.learner),
                           METHOD_LABELS[self.learner])

    def from_data(self, data: Mapping[str, Any], channel: str,
                  row: Mapping[str, Any] | None) -> Check:
        """The same check on the numbers of a results.json (``row``: its claim, unused)."""
        entry, cfg = data["channels"][channel]["irl"][self.learner], data["config"]
        return _stop_check(entry["n_iterations"], entry["converged"], self.within,
                           cfg["irl_epsilon"], cfg["irl_max_iter"],
                           entry["episodes_per_iteration"], entry["label"])


def _check_final_distance(result: ExperimentResult, channel: str) -> Check:
    ds = [r.final_hyper_distance for learner in MAIN_LEARNERS
          for r in result.irl_records(channel, learner) if r.converged]
    if not ds:
        return Check(DIFFER, "no run stopped", "no IRL run got D below epsilon_IRL")
    median = float(np.median(ds))
    return Check(_value_verdict(abs(median - 0.057) <= 0.01),
                 f"median {median:.3f} over the {len(ds)} stopped runs of both learners "
                 f"(range {min(ds):.3f}-{max(ds):.3f})",
                 "D at the stop is only bounded by epsilon_IRL: its value depends on the "
                 "expert, the features and the learner's last policy")


def _check_bc(attr: str, target: float, tolerance: float, scale: float = 1.0,
              unit: str = "") -> Callable[[ExperimentResult, str], Check]:
    def check(result: ExperimentResult, channel: str) -> Check:
        cfg = result.config
        values = np.array([getattr(r, attr) for r in result.bc_records(channel)]) * scale
        mean = float(values.mean())
        what = ("how separable our expert's actions are in feature space" if attr == "accuracy"
                else "how many distinct expert decisions the tree must separate")
        return Check(_value_verdict(abs(mean - target) <= tolerance),
                     f"{mean:.4g}{unit} (mean of {values.size} runs, range "
                     f"{values.min():.4g}-{values.max():.4g}{unit})",
                     f"gini tree on {cfg.n_bc_demos} demonstrations of our exact expert with "
                     f"wind p = {cfg.bc_wind:g}; it measures {what}, not the authors' data")
    return check


def _arrival_count(steps: Sequence[int | None], step: int | None) -> tuple[str, str]:
    """The verdict on "arrives at ``step``" (None: "never arrives") over the runs' arrival
    ``steps`` (k: the runs with that outcome), and the measured text: every outcome, the most
    common first, then the claimed outcome's count."""
    k = sum(s == step for s in steps)
    _, measured = arrival_summary(steps)
    claimed = "never" if step is None else f"step {step}"
    return (count_verdict(k, len(steps)),
            f"{measured}; the claimed outcome ({claimed}): {count_text(k, len(steps))}")


@dataclass(frozen=True)
class _CheckArrival:
    """An arrival claim: ``method`` in ``scenario`` arrives at ``step`` (None: never)."""

    scenario: str
    method: str
    step: int | None

    def __call__(self, result: ExperimentResult, channel: str) -> Check:
        scenario, method = self.scenario, self.method
        steps = result.arrival_steps(channel, scenario, method)
        verdict, measured = _arrival_count(steps, self.step)
        mode, _ = arrival_summary(steps)
        setup = result.setups[channel]
        start = make_scenarios(setup.env.config, result.config.wind_cell)[scenario].start_cell
        hops = int(setup.env.world.hop_distance_to_destination[start])
        expert = len(setup.expert.plan(start).actions)
        outcome = "never arrives" if mode is None else f"arrives at step {mode}"
        reason = (f"from cell {start} the fewest-hop route has {hops} hops and the exact "
                  f"expert flies {expert}; {METHOD_LABELS[method]} most often {outcome}")
        values = setup.env.features.values
        source = setup.env.config.source_cell
        if (scenario == "wind" and method in ("bc", "irl_qlearning", "irl_dqn")
                and np.allclose(values[start, 0], values[source, 0])):
            reason += (f"; at hop 0 cell {start} has the same features as cell {source}, so a "
                       "feature-based policy starts as if it were in the source cell")
        if scenario == "wind" and method == "bc" and result.config.bc_wind > 0:
            reason += (f"; BC's demonstrations were flown with wind p = "
                       f"{result.config.bc_wind:g}, so it has seen the expert recover from "
                       "cells around the source")
        if verdict == UNDECIDED:
            reason += "; " + _undecided(len(steps), "show the claimed outcome")
        return Check(verdict, measured, reason)

    def from_data(self, data: Mapping[str, Any], channel: str,
                  row: Mapping[str, Any] | None) -> Check:
        """The same check on the arrival steps of a results.json; the reason is ``row``'s
        (the stored claim's), with the interval's when the verdict is undecided."""
        steps = data["channels"][channel]["scenarios"][self.scenario][self.method][
            "arrival_steps"]
        verdict, measured = _arrival_count(steps, self.step)
        reason = row["reason"] if row is not None else ""
        if verdict == UNDECIDED:
            reason += "; " + _undecided(len(steps), "show the claimed outcome")
        return Check(verdict, measured, reason)


def _check_training_distance(channel_name: str) -> Callable[[ExperimentResult, str], Check]:
    """Fig. 9c / 9f: where the late training episodes end, for both learners."""
    def check(result: ExperimentResult, channel: str) -> Check:
        cfg = result.config
        ends, parts = {}, []
        for learner in MAIN_LEARNERS:
            curves = [r.training["distance_to_destination"]
                      for r in result.irl_records(channel, learner)]
            tail = max(1, curves[0].size // 10)
            ends[learner] = end = float(np.mean([c[-tail:].mean() for c in curves]))
            episodes = episodes_per_iteration(cfg, learner)
            floor = result.runs[channel][0].policies[learner].epsilon_min
            parts.append(f"{METHOD_LABELS[learner]} " + (
                "reaches the destination late in training" if end < 0.5 else
                f"still ends {end:.1f} hops away after {episodes} episodes (it explores with "
                f"epsilon >= {floor:g} to the end)"))
        dqn_zero, q_zero = ends["irl_dqn"] < 0.5, ends["irl_qlearning"] < 0.5
        verdict = _value_verdict(dqn_zero and (q_zero if channel_name == "los" else not q_zero))
        same = ("" if cfg.train_per_channel else
                "; both channels fly the same training (their features agree to "
                f"{channel_feature_gap(result.setups):.0e})")
        return Check(verdict, f"Q-learning {ends['irl_qlearning']:.2f}, DQN {ends['irl_dqn']:.2f} "
                     "hops (mean over runs of the last 10 % of training episodes)",
                     "; ".join(parts) + same)
    return check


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
    (:func:`count_verdict`). A claim about a value (BC's accuracy, depth and leaves, the
    median D at the stop, the training distances) agrees when the mean (median for D) lies
    within the tolerance the claim states (exactly, where it states none), and differs
    otherwise. The verdict is the probabilistic channel's (the channel the paper uses
    throughout section 4, and the only channel of the training claims that name one: the LoS
    rows are checked on the LoS channel).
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
