"""The checks of the paper's numeric claims of section 4: each turns one claim, on one channel
of an experiment's result (or of its results.json), into a :class:`Check`, the verdict (one
of :data:`VERDICTS`, by the rule of :data:`~uavirl_edu.reproduce.claims.VERDICT_RULE`), what we
measured and why: IRL stopping at iteration 10 with D below epsilon_IRL (Fig. 6) and its D
at the stop (0.057), BC's accuracy (89.08 %), depth (5) and leaves (7), the arrival steps of
the nominal (section 4.5) and wind (section 4.6) scenarios, and where the training episodes
end (Fig. 9c / 9f). :mod:`~uavirl_edu.reproduce.claims` tables them."""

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
PAPER_STOP_ITERATION = 10
"""The IRL iteration at which the paper's hyper distance D falls below epsilon_IRL (Fig. 6)."""

__all__ = ["MAIN_LEARNERS", "PAPER_STOP_ITERATION", "Check", "arrival_summary"]


def _check_verdict(verdict: object) -> None:
    if verdict not in VERDICTS:
        raise ValueError(f"verdict = {verdict!r} is invalid: expected one of {list(VERDICTS)}")


@dataclass(frozen=True)
class Check:
    """The outcome of checking one claim on one channel: its verdict (one of
    :data:`VERDICTS`), what we measured and why."""

    verdict: str
    measured: str
    reason: str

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
                           self.within, cfg.irl_epsilon, cfg.budget.irl_max_iter,
                           episodes_per_iteration(cfg, self.learner),
                           METHOD_LABELS[self.learner])

    def from_data(self, data: Mapping[str, Any], channel: str,
                  row: Mapping[str, Any] | None) -> Check:
        """The same check on the numbers of a results.json (``row``: its claim, unused)."""
        entry, cfg = data["channels"][channel]["irl"][self.learner], data["config"]
        return _stop_check(entry["n_iterations"], entry["converged"], self.within,
                           cfg["irl_epsilon"], cfg["budget"]["irl_max_iter"],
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
                     f"gini tree on {cfg.budget.bc_demonstrations} demonstrations of our exact "
                     "expert with "
                     f"wind p = {cfg.budget.bc_wind:g}; it measures {what}, not the authors' data")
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
        if scenario == "wind" and method == "bc" and result.config.budget.bc_wind > 0:
            reason += (f"; BC's demonstrations were flown with wind p = "
                       f"{result.config.budget.bc_wind:g}, so it has seen the expert recover from "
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
