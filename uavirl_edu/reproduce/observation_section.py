"""The section "What the Q-function reads" of ``results.md``: the learners reading the five
features of eq. (11), the paper's input, beside the same learners reading the Markov
observation (:mod:`~uavirl_edu.sim.observations`), first on every reward w_i that Algorithm 1
produces (the stored study of chapter 6), then inside Algorithm 1 under the paper's return
rule (the stopping iteration, or the last), after the gust of section 4.6 too."""

from __future__ import annotations

import numpy as np

from ..evaluation import ExperimentResult
from ..evaluation.methods import LABELS as METHOD_LABELS
from ..plots.labels import CHANNEL_LABELS
from .counts import count_text

__all__ = ["MARKOV_PAIRS", "GOAL_ARRIVALS", "GOAL_GAP", "observation_section"]

MARKOV_PAIRS = (("irl_dqn", "irl_dqn_markov"), ("irl_qlearning", "irl_qlearning_markov"))
"""Each learner reading the features beside the same learner reading the Markov observation."""
GOAL_ARRIVALS = 24 / 25
"""The share of runs in which a learner reading the cell should stop and arrive."""
GOAL_GAP = 0.02
"""How far its median optimality gap may lie above the exact planner's."""
STUDY = "06-observation"
"""The stored study of chapter 6 (``python -m uavirl_edu lab data --only 06-observation``)."""


def _study_rows() -> list[str]:
    """The stored study's table: each learner and observation on every reward w_i."""
    from ..lab.stored import load_stored

    try:
        study = load_stored(STUDY)
    except ValueError as error:
        return ["", f"(The stored study is missing: {error}.)"]
    rows = ["", f"**On every reward Algorithm 1 produces.** The stored study `{STUDY}` (package "
            f"data; `python -m uavirl_edu lab data --only {STUDY}` rebuilds it) takes every "
            f"iteration's w_i of Algorithm 1 with the exact planner in `reproduce`'s 25 runs "
            f"({len(study['rewards'])} rewards) and trains each learner on each, reading each "
            f"observation, for {study['n_episodes']} episodes (reward k seeded k). The score is "
            "the normalised regret from the source on that reward.", "",
            "| learner | reads | regret <= 0.01 | median regret | mean regret | trained in |",
            "|---|---|---|---|---|---|"]
    for setting in study["settings"].values():
        regrets = np.array(setting["regrets"], dtype=float)
        rows.append(f"| {setting['learner']} | {setting['observation']} | "
                    f"{count_text(int((regrets <= 0.01).sum()), regrets.size)} | "
                    f"{np.median(regrets):.4f} | {regrets.mean():.4f} | "
                    f"{setting['seconds']:.0f} s |")
    return rows


def _median_gap(result: ExperimentResult, channel: str, scenario: str, method: str) -> float:
    return float(np.median(result.optimality_gaps(channel, scenario, method)))


def _arrivals(result: ExperimentResult, channel: str, scenario: str, method: str) -> np.ndarray:
    steps = result.arrival_steps(channel, scenario, method)
    return np.array([step is not None for step in steps])


def _inside_rows(result: ExperimentResult, channel: str) -> list[str]:
    """Algorithm 1 with each learner, against the goals, and what the gust changes."""
    learners = set(result.config.learners)
    pairs = [pair for pair in MARKOV_PAIRS if set(pair) <= learners]
    if not pairs:
        return []
    planner = _median_gap(result, channel, "nominal", "irl_planner") \
        if "irl_planner" in learners else float("nan")
    rows = ["", "**Inside Algorithm 1, under the paper's return rule** (the stopping iteration, "
            f"or the last). The goals for a learner reading the cell: it stops with D < "
            f"{result.config.irl_epsilon:g} and arrives in at least {GOAL_ARRIVALS:.0%} of the "
            f"runs, with a median optimality gap within {GOAL_GAP} of the exact planner's "
            f"({planner:.4f}).", "",
            "| learner | stops with D < epsilon | nominal: arrives | nominal: median gap | "
            "wind: arrives | wind: median gap | arrives from the source, not after the gust | "
            "the reverse |", "|---|---|---|---|---|---|---|---|"]
    verdicts, pair_of = [], {method: pair for pair in pairs for method in pair}
    for method in pair_of:
        records = result.irl_records(channel, method)
        n = len(records)
        stops = sum(r.converged for r in records)
        nominal = _arrivals(result, channel, "nominal", method)
        wind = _arrivals(result, channel, "wind", method)
        gap = _median_gap(result, channel, "nominal", method)
        rows.append(f"| {METHOD_LABELS[method]} | {count_text(stops, n)} | "
                    f"{count_text(int(nominal.sum()), n)} | {gap:.4f} | "
                    f"{count_text(int(wind.sum()), n)} | "
                    f"{_median_gap(result, channel, 'wind', method):.4f} | "
                    f"{int((nominal & ~wind).sum())} | {int((wind & ~nominal).sum())} |")
        if method == pair_of[method][1]:
            met = {"stops": stops >= GOAL_ARRIVALS * n,
                   "arrives": nominal.sum() >= GOAL_ARRIVALS * n,
                   "gap": gap <= planner + GOAL_GAP}
            missed = [goal for goal, ok in met.items() if not ok]
            verdicts.append(f"{METHOD_LABELS[method]}: " + (
                "every goal met" if not missed else "goals met: "
                + (", ".join(g for g, ok in met.items() if ok) or "none")
                + "; missed: " + ", ".join(missed)))
    rows += ["", "; ".join(verdicts) + ". After the gust the UAV is in cell 5 at hop 0, a state "
             "no training flight visits (every flight starts in the source at hop 0): a learner "
             "reading the cell sees an input it never trained on there, and the last two "
             "columns count the runs where that changes the outcome."]
    return rows


def observation_section(result: ExperimentResult, channel: str) -> list[str]:
    """The lines of the section, for ``channel``."""
    inside = _inside_rows(result, channel)
    if not inside:
        return []
    intro = ("The paper's learners read the five features of eq. (11) (the rows *IRL + "
             "Q-learning* and *IRL + DQN* above): a basis for the reward w . phi, not a state, "
             "since cells can share every feature (cell 5 at hop 0 looks exactly like the "
             "source). The rows *reads the cell* read the Markov observation "
             "(`observation=\"markov\"`: the features, a one-hot of the cell and hops / hop "
             "limit); the reward they are trained on is the same.")
    return ["", f"## What the Q-function reads, {CHANNEL_LABELS[channel]}", "", intro,
            *_study_rows(), *inside]
