"""The paper's numeric claims of section 4, each checked against an experiment's result
(:func:`claims`): the claim, the paper's value, ours, the verdict and the reason."""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..evaluation import (METHOD_LABELS, ExperimentResult, channel_feature_gap, make_scenarios)
from ..evaluation.curves import episodes_per_iteration
from .counts import count_text


MAIN_LEARNERS = ("irl_qlearning", "irl_dqn")
"""The package's two apprenticeship learners, which every experiment trains; the paper's
claims of section 4 are checked on them (the paper settings appear in the tables)."""
MAIN_CHANNEL = "probabilistic"  # "Through all the experimental results a probabilistic
# channel ... is considered" (section 4)


# -- the paper's claims -------------------------------------------------------------------------
@dataclass(frozen=True)
class Check:
    """The outcome of checking one claim on one channel."""

    agree: bool
    measured: str
    reason: str


@dataclass(frozen=True)
class Claim:
    """One numeric claim of section 4 beside what we measured.

    ``measured``, ``agree`` and ``reason`` are those of the probabilistic channel (the paper's
    default in section 4); ``measured_los`` is the same measurement on the LoS channel.
    """

    id: str
    claim: str
    paper: str
    measured: str
    agree: bool
    reason: str
    measured_los: str


def arrival_summary(steps: Sequence[int | None]) -> tuple[int | None, str]:
    """The most common arrival step (None = never) and a phrase such as
    "step 6 in 24/25 runs, never in 1/25"."""
    counts = Counter(steps)
    ranked = sorted(counts.items(), key=lambda kv: (-kv[1], kv[0] is None, kv[0] or 0))
    parts = [f"{'never' if k is None else f'step {k}'} in {v}/{len(steps)} runs"
             for k, v in ranked]
    return ranked[0][0], ", ".join(parts)


def _check_irl_stop(learner: str) -> Callable[[ExperimentResult, str], Check]:
    def check(result: ExperimentResult, channel: str) -> Check:
        cfg = result.config
        records = result.irl_records(channel, learner)
        stopped = [r.n_iterations for r in records if r.converged]
        measured = (f"{count_text(len(stopped), len(records))} runs stop with "
                    f"D < {cfg.irl_epsilon:g}")
        if stopped:
            measured += f" (iterations: median {np.median(stopped):g}, max {max(stopped)})"
        episodes = episodes_per_iteration(cfg, learner)
        label = METHOD_LABELS[learner]
        agree = 2 * len(stopped) > len(records)
        reason = (f"{label} ({episodes} training episodes per iteration) matches mu_E of the "
                  "exact expert within the iteration budget" if agree else
                  f"with {episodes} training episodes per iteration the learned policy stays "
                  f"too far from mu_E in {len(records) - len(stopped)} of {len(records)} runs")
        return Check(agree, measured, reason)
    return check


def _check_final_distance(result: ExperimentResult, channel: str) -> Check:
    ds = [r.final_hyper_distance for learner in MAIN_LEARNERS
          for r in result.irl_records(channel, learner) if r.converged]
    if not ds:
        return Check(False, "no run stopped", "no IRL run got D below epsilon_IRL")
    median = float(np.median(ds))
    agree = abs(median - 0.057) <= 0.01
    return Check(agree, f"median {median:.3f} over the {len(ds)} stopped runs of both learners "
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
        return Check(abs(mean - target) <= tolerance,
                     f"{mean:.4g}{unit} (mean of {values.size} runs, range "
                     f"{values.min():.4g}-{values.max():.4g}{unit})",
                     f"gini tree on {cfg.n_bc_demos} demonstrations of our exact expert with "
                     f"wind p = {cfg.bc_wind:g}; it measures {what}, not the authors' data")
    return check


def _check_arrival(scenario: str, method: str, step: int | None
                   ) -> Callable[[ExperimentResult, str], Check]:
    def check(result: ExperimentResult, channel: str) -> Check:
        steps = result.arrival_steps(channel, scenario, method)
        mode, measured = arrival_summary(steps)
        claimed = "never" if step is None else f"step {step}"
        measured += (f"; the claimed outcome ({claimed}): "
                     f"{count_text(sum(s == step for s in steps), len(steps))}")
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
        return Check(mode == step, measured, reason)
    return check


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
        agree = dqn_zero and (q_zero if channel_name == "los" else not q_zero)
        same = ("" if cfg.train_per_channel else
                "; both channels fly the same training (their features agree to "
                f"{channel_feature_gap(result.setups):.0e})")
        return Check(agree, f"Q-learning {ends['irl_qlearning']:.2f}, DQN {ends['irl_dqn']:.2f} "
                     "hops (mean over runs of the last 10 % of training episodes)",
                     "; ".join(parts) + same)
    return check


_CLAIMS: tuple[tuple[str, str, str, Callable[[ExperimentResult, str], Check]], ...] = (
    ("irl_qlearning_stops", "IRL with the Q-learning learner stops within 10 iterations, "
     "D < epsilon_IRL = 0.1", "stops at iteration 10", _check_irl_stop("irl_qlearning")),
    ("irl_dqn_stops", "IRL with the DQN learner stops within 10 iterations, D < 0.1",
     "stops at iteration 10", _check_irl_stop("irl_dqn")),
    ("irl_final_distance", "hyper distance D when IRL stops (agree within +-0.01)",
     "D = 0.057", _check_final_distance),
    ("bc_accuracy", "BC accuracy on held-out expert states (agree within +-2 points)",
     "89.08 %", _check_bc("accuracy", 89.08, 2.0, 100.0, " %")),
    ("bc_depth", "BC decision tree depth", "5", _check_bc("depth", 5, 0.0)),
    ("bc_leaves", "BC decision tree leaves", "7", _check_bc("n_leaves", 7, 0.0)),
    ("nominal_bc_step", "nominal: BC reaches the destination at step 6", "step 6",
     _check_arrival("nominal", "bc", 6)),
    ("nominal_shortest_path_step", "nominal: the shortest path reaches the destination at "
     "step 6", "step 6", _check_arrival("nominal", "shortest_path", 6)),
    ("nominal_dqn_step", "nominal: IRL + DQN reaches the destination at step 7", "step 7",
     _check_arrival("nominal", "irl_dqn", 7)),
    ("nominal_random_never", "nominal: the random policy never reaches the destination",
     "never", _check_arrival("nominal", "random", None)),
    ("wind_dqn_step", "wind: IRL + DQN reaches the destination at step 6", "step 6",
     _check_arrival("wind", "irl_dqn", 6)),
    ("wind_bc_fails", "wind: BC does not reach the destination", "never",
     _check_arrival("wind", "bc", None)),
    ("wind_qlearning_fails", "wind: IRL + Q-learning does not reach the destination", "never",
     _check_arrival("wind", "irl_qlearning", None)),
    ("training_distance_probabilistic", "training, probabilistic channel: DQN ends at "
     "distance 0, Q-learning does not", "DQN 0, Q-learning > 0",
     _check_training_distance("probabilistic")),
    ("training_distance_los", "training, LoS channel: Q-learning and DQN both end at "
     "distance 0", "both 0", _check_training_distance("los")),
)

CLAIM_IDS = tuple(c[0] for c in _CLAIMS)
"""Every claim :func:`claims` checks, in the order of section 4."""


def claims(result: ExperimentResult) -> list[Claim]:
    """Every numeric claim of section 4 (:data:`CLAIM_IDS`) beside our measurement.

    A claim about arriving ("reaches the destination at step k", "does not reach it") agrees
    when the most common outcome over the runs is the claimed one; "stops within 10
    iterations" when most runs stop; a point value when the mean (median for D) is within the
    tolerance the claim states. The verdict is the probabilistic channel's (the channel the
    paper uses throughout section 4, and the only channel of the training claims that name
    one: the LoS rows are checked on the LoS channel).
    """
    channels = list(result.runs)
    main = MAIN_CHANNEL if MAIN_CHANNEL in channels else channels[0]
    rows = []
    for cid, text, paper, check in _CLAIMS:
        named = next((c for c in channels if cid.endswith(f"_{c}")), None)
        if cid.startswith("training_") and named is None:
            continue  # that channel was not run
        verdict = check(result, named or main)
        los = ("(this row is about one channel)" if named else
               check(result, "los").measured if "los" in channels and main != "los" else
               "not run")
        rows.append(Claim(cid, text, paper, verdict.measured, verdict.agree, verdict.reason,
                          los))
    return rows
