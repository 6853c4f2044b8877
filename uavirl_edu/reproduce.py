"""``python -m uavirl_edu reproduce``: the figures, numbers and claims of the paper's section 4.

:func:`reproduce` runs :func:`~uavirl_edu.evaluation.run_experiment` and writes, atomically,
into one folder (``figures/`` by default):

- one PNG per results figure of section 4 (:data:`FIGURES`, named by the paper's figure
  numbers: Fig. 6 hyper distance, Figs. 7-8 the learners' reward, Fig. 9 training phase,
  Figs. 10-11 nominal, Figs. 12-13 wind), each titled with what it shows, plus two of ours:
  the optimality gaps and the learners' regret per IRL iteration;
- ``results.json``: every number measured, machine-readable and deterministic (the same seeds
  give the same file; no timings in it);
- ``results.md``: every numeric claim of the paper beside our measured value, agree or differ,
  and why (counts over runs with a 95 % Wilson score interval), then the per-learner and
  per-method tables;
- ``timings.json``: the wall-clock seconds of each phase (not results: they vary).

The drawing functions take an ``ax`` (as :mod:`uavirl_edu.plots` does) so notebooks and the
evaluation widgets reuse them.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator
from numpy.typing import NDArray

from .checks import is_integer, is_number
from .evaluation import (METHOD_LABELS, METHODS, SCENARIOS, STEP_METRICS, ExperimentConfig,
                         ExperimentResult, channel_feature_gap, make_scenarios, run_experiment,
                         step_statistics)
from .atomic_files import atomic_folder, atomic_write

__all__ = ["FIGURES", "CLAIM_IDS", "Check", "Claim", "reproduce_config", "wilson_interval",
           "count_text", "arrival_summary", "BEYOND_THE_PAPER", "beyond_the_paper",
           "claim_verdict", "claims", "claims_markdown", "results_dict", "results_markdown", "plot_step_metric", "plot_hyper_distance",
           "plot_reward_convergence", "plot_training_metric", "plot_paths",
           "plot_optimality_gaps", "plot_regret", "make_figures", "write_results", "reproduce"]

MAIN_LEARNERS = ("irl_qlearning", "irl_dqn")
"""The package's two apprenticeship learners, which every experiment trains; the paper's
claims of section 4 are checked on them (the paper settings appear in the tables)."""
METRIC_LABELS = {
    "throughput_bps": "throughput (Mbit/s)",
    "interference_mw": "interference on neighbour UEs (uW)",
    "distance_to_destination": "distance to destination (hops)",
}
_METRIC_SCALE = {"throughput_bps": 1e-6, "interference_mw": 1e3, "distance_to_destination": 1.0}
_SHORT = {"throughput_bps": "throughput", "interference_mw": "interference",
          "distance_to_destination": "distance"}
CHANNEL_LABELS = {"probabilistic": "probabilistic channel", "los": "LoS channel"}
_COLOURS = {"expert": "k", "irl_qlearning": "tab:blue", "irl_dqn": "tab:red",
            "irl_planner": "tab:purple", "maxent_dqn": "tab:brown",
            "maxent_planner": "tab:olive", "bc": "tab:green",
            "shortest_path": "tab:orange", "random": "tab:gray",
            "irl_qlearning_paper": "tab:cyan", "irl_dqn_paper": "tab:pink"}
"""One colour per method of :data:`~uavirl_edu.evaluation.METHOD_LABELS`."""
_MAIN_CHANNEL = "probabilistic"  # "Through all the experimental results a probabilistic
# channel ... is considered" (section 4)


# -- budgets ------------------------------------------------------------------------------------
def reproduce_config(fast: bool = False, n_runs: int | None = None, *, paper_dqn: bool = False,
                     **budget: Any) -> ExperimentConfig:
    """The experiment ``reproduce`` runs.

    Full: the paper's budget, 25 runs (seeds 0..24) on both channels, Q-learning and the DQN
    at Table 2's 1e4 training episodes per IRL iteration, at most 10 IRL iterations with
    epsilon_IRL = 0.1 (section 4.2). Beside the package's two learners it trains the
    paper's own Q-learning setting (Algorithm 2 with Table 2's values,
    ``"irl_qlearning_paper"``); ``paper_dqn=True`` adds the paper's Algorithm 3 with Table 2's
    values (``"irl_dqn_paper"``), which takes far longer than every other method together.
    The learners of a run are trained once, in the probabilistic channel, and flown in both
    channels: on the default map the two channels' float32 observations are identical, so
    training again in the LoS channel would repeat the same computation (pass
    ``train_per_channel=True`` to do it anyway). Learners train on up to two processes.
    ``fast``: 3 runs and tiny budgets, for tests and notebooks (every step still runs).
    ``budget`` overrides any field of :class:`~uavirl_edu.evaluation.ExperimentConfig`
    (e.g. ``dqn_episodes=1_000``).
    """
    jobs = min(2, os.cpu_count() or 1)
    paper = ("irl_qlearning_paper", "irl_dqn_paper") if paper_dqn else ("irl_qlearning_paper",)
    if fast:
        config = ExperimentConfig(n_runs=3, qlfa_episodes=300, dqn_episodes=100,
                                  irl_max_iter=3, maxent_iterations=100, n_bc_demos=40,
                                  train_per_channel=False,
                                  paper_methods=paper, n_jobs=jobs)
    else:
        config = ExperimentConfig(n_runs=25, qlfa_episodes=10_000, dqn_episodes=10_000,
                                  irl_max_iter=10, irl_epsilon=0.1, train_per_channel=False,
                                  paper_methods=paper, n_jobs=jobs)
    if n_runs is not None:
        budget["n_runs"] = n_runs
    return config.replace(**budget)


# -- counts over runs ---------------------------------------------------------------------------
def wilson_interval(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of a proportion k/n (z = 1.96: 95 %).

    ``(p + z^2/2n -+ z sqrt(p(1 - p)/n + z^2/4n^2)) / (1 + z^2/n)`` with ``p = k/n``, clipped
    to [0, 1]; unlike the normal approximation it stays informative at k = 0 and k = n
    (0/25 gives (0, 0.133)).
    """
    if not is_integer(n) or n < 1:
        raise ValueError(f"n = {n!r} is invalid: expected a positive integer (runs)")
    if not is_integer(k) or not 0 <= k <= n:
        raise ValueError(f"k = {k!r} is invalid: expected an integer with 0 <= k <= n = {n}")
    if not (is_number(z) and math.isfinite(z) and z > 0):
        raise ValueError(f"z = {z!r} is invalid: expected a positive finite number")
    p, z2 = k / n, z * z
    denominator = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / denominator
    half = z / denominator * math.sqrt(p * (1.0 - p) / n + z2 / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def count_text(k: int, n: int) -> str:
    """``"k/n [lo-hi]"``: a count over runs with its 95 % Wilson score interval."""
    lo, hi = wilson_interval(k, n)
    return f"{k}/{n} [{lo:.2f}-{hi:.2f}]"


def _count(k: int, n: int) -> dict[str, Any]:
    """A count over runs for results.json: k, n and the 95 % Wilson interval."""
    return {"k": int(k), "n": int(n), "interval_95": list(wilson_interval(int(k), int(n)))}


def _episodes_per_iteration(config: ExperimentConfig, learner: str) -> int:
    """Training episodes per IRL iteration (0 for the exact planner, which trains none)."""
    if learner == "irl_planner":
        return 0
    return config.qlfa_episodes if learner.startswith("irl_qlearning") else config.dqn_episodes


def _returned_regrets(records: Sequence[Any], mean: bool = False) -> NDArray[np.float64]:
    """Per run: the normalised regret (from the source, or the mean over start cells) of the
    policy apprenticeship learning returned (the iteration ``best_iteration``)."""
    return np.array([(r.mean_regrets if mean else r.regrets)[r.best_iteration]
                     for r in records], dtype=float)


def _median(values: NDArray[np.float64]) -> float:
    finite = np.asarray(values, dtype=float)
    finite = finite[np.isfinite(finite)]
    return float(np.median(finite)) if finite.size else float("nan")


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
        episodes = _episodes_per_iteration(cfg, learner)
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
            episodes = _episodes_per_iteration(cfg, learner)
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
    main = _MAIN_CHANNEL if _MAIN_CHANNEL in channels else channels[0]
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


# -- results.json and results.md ----------------------------------------------------------------
def _clean(value: Any, digits: int = 6) -> Any:
    """JSON-ready copy: floats to ``digits`` significant digits, NaN and inf to None."""
    if isinstance(value, dict):
        return {str(k): _clean(v, digits) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v, digits) for v in value]
    if isinstance(value, np.ndarray):
        return _clean(value.tolist(), digits)
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if is_integer(value):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(f"{value:.{digits}g}") if math.isfinite(value) else None
    return value


def _binned(values: NDArray[np.float64], n_bins: int = 100) -> NDArray[np.float64]:
    """Means of ``n_bins`` consecutive blocks of a per-episode curve (fewer if it is short)."""
    values = np.asarray(values, dtype=float)
    if values.size == 0:  # a learner that trains no episodes (the exact planner)
        return values
    return np.array([b.mean() for b in np.array_split(values, min(n_bins, values.size))])


def _stats(values: NDArray[np.float64]) -> dict[str, Any]:
    finite = values[np.isfinite(values)]
    return {"mean": float(finite.mean()) if finite.size else None,
            "std": float(finite.std()) if finite.size else None,
            "n": int(finite.size), "per_run": values}


def _trained_learners(config: ExperimentConfig) -> list[str]:
    """The apprenticeship learners that train episodes (all but the exact planner)."""
    return [name for name in config.learners if _episodes_per_iteration(config, name) > 0]


def _training_curves(result: ExperimentResult, channel: str, learner: str
                     ) -> dict[str, dict[str, NDArray[np.float64]]]:
    """Per metric: the mean and std over runs of the binned per-episode training curve."""
    out = {}
    for metric in STEP_METRICS:
        binned = np.array([_binned(r.training[metric])
                           for r in result.irl_records(channel, learner)])
        stats = step_statistics(binned)
        out[metric] = {"mean": stats.mean, "std": stats.std}
    return out


BEYOND_THE_PAPER = (("Abbeel-Ng (max-margin)", "DQN, reads the features", "irl_dqn"),
                    ("Abbeel-Ng (max-margin)", "Q-learning, one-hot features", "irl_qlearning"),
                    ("Abbeel-Ng (max-margin)", "exact planner, reads the state", "irl_planner"),
                    ("maximum causal entropy", "DQN, reads the features", "maxent_dqn"),
                    ("maximum causal entropy", "exact planner, reads the state",
                     "maxent_planner"),
                    ("none (behavioural cloning)", "decision tree, reads the features", "bc"))
"""The pairings of a reward family and who flies its reward, compared after the gust."""


def _verdict(k: int, n: int) -> str:
    """A majority outcome beyond the noise of n runs: ``"yes"`` when the Wilson interval of
    k/n lies above 1/2, ``"no"`` when below, else ``"undecided"``."""
    lo, hi = wilson_interval(k, n)
    return "yes" if lo > 0.5 else "no" if hi < 0.5 else "undecided"


def beyond_the_paper(result: ExperimentResult, channel: str) -> list[dict[str, Any]]:
    """Per pairing of :data:`BEYOND_THE_PAPER` that ran: arrivals in both scenarios (counts
    with intervals), the median optimality gaps, and whether it arrives after the gust (the
    paper's section 4.6 claim: IRL does, BC does not), :func:`_verdict` of the wind count."""
    rows = []
    for family, executor, method in BEYOND_THE_PAPER:
        if method not in result.config.methods:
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


def results_dict(result: ExperimentResult) -> dict[str, Any]:
    """Every number of the experiment as plain JSON types (deterministic for fixed seeds).

    Per channel, ``irl[learner]`` for every learner of ``config.learners`` (the package's two
    and the paper settings that ran) holds, per run, D of every IRL iteration (Fig. 6) and
    the normalised regret of every iteration's learner on its own reward w_i (``regrets``:
    from the source, ``mean_regrets``: over every start cell; 0 = optimal, 1 = no better than
    random), the returned policy's (``returned_regret``, at ``best_iteration``) and their
    median; counts over runs (``stopped``: D < epsilon_IRL; ``arrivals`` per scenario) as
    ``{"k", "n", "interval_95"}`` with the Wilson score interval. ``scenarios[s][method]``
    holds every method of ``config.methods``. ``n_jobs`` (processes, not a result) is left
    out of ``config``.
    """
    cfg = result.config
    config = {f.name: getattr(cfg, f.name) for f in fields(cfg)
              if f.name not in ("base_config", "n_jobs")}
    config["base_config"] = {f.name: getattr(cfg.base_config, f.name)
                             for f in fields(cfg.base_config) if f.init}
    channels: dict[str, Any] = {}
    for channel, runs in result.runs.items():
        setup = result.setups[channel]
        scenarios = make_scenarios(setup.env.config, cfg.wind_cell)
        expert = {}
        for name, scenario in scenarios.items():
            plan = setup.expert.plan(scenario.start_cell)
            paper = setup.paper_expert.plan(scenario.start_cell)
            expert[name] = {"start_cell": scenario.start_cell, "cells": plan.cells,
                            "power_indices": plan.power_indices, "return": plan.value,
                            "paper_optimum_cells": paper.cells, "paper_optimum_cost": paper.value}
        irl = {}
        for learner in cfg.learners:
            records = result.irl_records(channel, learner)
            returned = _returned_regrets(records)
            irl[learner] = {
                "label": METHOD_LABELS[learner],
                "episodes_per_iteration": _episodes_per_iteration(cfg, learner),
                "n_iterations": [r.n_iterations for r in records],
                "converged": [r.converged for r in records],
                "stopped": _count(sum(r.converged for r in records), len(records)),
                "best_iteration": [r.best_iteration for r in records],
                "hyper_distances": [r.hyper_distances for r in records],
                "feature_distances": [r.distances for r in records],
                "regrets": [r.regrets for r in records],
                "mean_regrets": [r.mean_regrets for r in records],
                "returned_regret": returned,
                "returned_mean_regret": _returned_regrets(records, mean=True),
                "returned_regret_median": _median(returned),
                "arrivals": {name: _count(sum(a is not None for a in
                                              result.arrival_steps(channel, name, learner)),
                                          len(records)) for name in SCENARIOS},
                "optimality_gap_median": {name: _median(result.optimality_gaps(
                    channel, name, learner)) for name in SCENARIOS},
                "weights": [r.weights for r in records],
                "first_seed_episode_returns_binned": [_binned(x) for x in
                                                      records[0].episode_returns[:3]],
                "training_binned": _training_curves(result, channel, learner),
            }
        bc = result.bc_records(channel)
        per_scenario: dict[str, Any] = {}
        for name in SCENARIOS:
            per_scenario[name] = {}
            for method in cfg.methods:
                episodes = result.episodes(channel, name, method)
                arrivals = result.arrival_steps(channel, name, method)
                per_scenario[name][method] = {
                    "arrival_steps": arrivals,
                    "success_rate": float(np.mean([a is not None for a in arrivals])),
                    "arrivals": _count(sum(a is not None for a in arrivals), len(arrivals)),
                    "optimality_gap": _stats(result.optimality_gaps(channel, name, method)),
                    "paper_cost_gap": _stats(result.paper_cost_gaps(channel, name, method)),
                    "steps": {m: result.step_stats(channel, name, method, m).to_dict()
                              for m in STEP_METRICS},
                    "cells": [e.cells for e in episodes],
                    "power_indices": [e.powers for e in episodes],
                }
        maxent_weights = [run.policies["maxent_planner"].weights_ for run in runs
                          if "maxent_planner" in run.policies]
        channels[channel] = {
            "expert": expert, "irl": irl,
            "beyond_the_paper": {"pairings": beyond_the_paper(result, channel),
                                 "maxent_weights": maxent_weights},
            "bc": {"accuracy": [r.accuracy for r in bc], "depth": [r.depth for r in bc],
                   "n_leaves": [r.n_leaves for r in bc]},
            "scenarios": per_scenario,
        }
    return _clean({"format": "uavirl_edu.results", "version": 1, "config": config,
                   "claims": [asdict(c) for c in claims(result)], "channels": channels})


def _md_table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> list[str]:
    cells = [[str(c).replace("|", "/") for c in row] for row in rows]
    return (["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
            + ["| " + " | ".join(row) + " |" for row in cells])


def claims_markdown(rows: Sequence[Claim]) -> str:
    """The claims as a Markdown table (the first table of ``results.md``)."""
    return "\n".join(_md_table(
        ("#", "claim", "paper", "ours (probabilistic)", "ours (LoS)", "verdict", "reason"),
        [(i + 1, c.claim, c.paper, c.measured, c.measured_los, "agree" if c.agree else "differ",
          c.reason) for i, c in enumerate(rows)]))


def results_markdown(result: ExperimentResult,
                     command: str = "uavirl_edu.reproduce.write_results") -> str:
    """``results.md``: the claims table, then per channel and scenario one row per method."""
    cfg = result.config
    lines = [
        "# Section 4 of the paper, reproduced", "",
        f"Produced by `{command}`: {cfg.n_runs} runs (seeds {cfg.seeds[0]}..{cfg.seeds[-1]}; "
        "run k trains every learner on seed k) on the channels "
        f"{', '.join(result.runs)}; IRL: max-margin, epsilon_IRL = {cfg.irl_epsilon:g}, at most "
        f"{cfg.irl_max_iter} iterations; Q-learning {cfg.qlfa_episodes} and DQN "
        f"{cfg.dqn_episodes} training episodes per IRL iteration (the paper: 1e4); BC on "
        f"{cfg.n_bc_demos} expert demonstrations with wind p = {cfg.bc_wind:g}. Means and "
        "standard deviations (ddof = 0) are over runs; a count over runs reads "
        "\"k/n [lo-hi]\", [lo-hi] its 95 % Wilson score interval, the spread the runs "
        "alone would give. " + (
            "Every channel trains its own learners." if cfg.train_per_channel else
            f"The learners of a run are trained once, in the {next(iter(result.runs))} "
            "channel, and flown in every channel: the channels' normalised features differ by "
            f"at most {channel_feature_gap(result.setups):.1e}, below float32 resolution, so "
            "the observations, and the training, would be the same."), "",
        "", _settings_text(cfg), "",
        "## The paper's numeric claims", "",
    ]
    lines.append(claims_markdown(claims(result)))
    for channel in result.runs:
        lines += ["", f"## The apprenticeship learners, {CHANNEL_LABELS[channel]}", ""]
        lines += _md_table(
            ("learner", "episodes per IRL iteration",
             f"runs stopping with D < {cfg.irl_epsilon:g}", "nominal: arrives",
             "wind: arrives", "median regret of the returned policy",
             "median optimality gap, nominal / wind"),
            [_learner_row(result, channel, learner) for learner in cfg.learners])
    lines += ["", "The regret is normalised, from the source, on the learner's own reward "
              "w_i of the returned iteration: 0 for an optimal policy of that reward, 1 for "
              "one no better than uniformly random moves and powers (every iteration's in "
              "regret_per_iteration.png). The optimality gap scores the flown path with the "
              "expert's weights instead."]
    lines += _beyond_the_paper_markdown(result)
    for channel in result.runs:
        for scenario in SCENARIOS:
            start = make_scenarios(cfg.base_config, cfg.wind_cell)[scenario].start_cell
            lines += ["", f"## {scenario.capitalize()} scenario (start in cell {start}), "
                      f"{CHANNEL_LABELS[channel]}", ""]
            rows = []
            for method in cfg.methods:
                _, arrivals = arrival_summary(result.arrival_steps(channel, scenario, method))
                gap = result.optimality_gaps(channel, scenario, method)
                cost = result.paper_cost_gaps(channel, scenario, method)
                feasible = np.isfinite(cost)
                rows.append((
                    METHOD_LABELS[method], arrivals,
                    _fmt(_episode_mean(result, channel, scenario, method, "throughput_bps")
                         * 1e-6),
                    _fmt(_episode_mean(result, channel, scenario, method, "interference_mw")
                         * 1e3),
                    f"{gap.mean():.4f} +- {gap.std():.4f}",
                    (f"{cost[feasible].mean():.3f} ({feasible.sum()}/{cost.size} feasible)"
                     if feasible.any() else f"infeasible in all {cost.size} runs")))
            lines += _md_table(("method", "arrival", "mean throughput (Mbit/s)",
                                "mean interference (uW)", "optimality gap (return)",
                                "gap on problem (10)"), rows)
    lines += ["", "The optimality gap is the exact expert's discounted return minus the "
              "method's, both scored with the expert's reward weights (0 for the expert); the "
              "gap on problem (10) is the method's cost minus the exact minimum of (10), over "
              "the runs whose path is feasible for (10).", ""]
    return "\n".join(lines)


def _beyond_the_paper_markdown(result: ExperimentResult) -> list[str]:
    """The section "Beyond the paper" of ``results.md``: every reward family x executor
    pairing in both scenarios, and the paper's unseen-state claim checked per pairing."""
    channel = _MAIN_CHANNEL if _MAIN_CHANNEL in result.runs else next(iter(result.runs))
    rows = beyond_the_paper(result, channel)
    if not rows:
        return []
    n = len(result.runs[channel])
    lines = ["", f"## Beyond the paper: who flies the recovered reward, {CHANNEL_LABELS[channel]}",
             "", "The same demonstrations, two IRL families (Abbeel and Ng's Algorithm 1 with "
             "the max-margin QP; maximum causal entropy IRL), and who flies the reward each "
             "recovers: a learner that reads the five features (the paper's DQN and "
             "Q-learning) or the exact planner, which reads the state (cell, hops). Behavioural "
             "cloning has no reward.", ""]
    lines += _md_table(("reward", "flown by", "nominal: arrives", "wind: arrives",
                        "median optimality gap, nominal / wind"),
                       [(r["family"], r["executor"],
                         count_text(r["arrivals"]["nominal"]["k"], n),
                         count_text(r["arrivals"]["wind"]["k"], n),
                         f"{r['optimality_gap_median']['nominal']:.4g} / "
                         f"{r['optimality_gap_median']['wind']:.4g}") for r in rows])
    lines += ["", "The paper's claim for unseen states (section 4.6): after the gust into cell "
              f"{result.config.wind_cell}, IRL reaches the destination and BC does not. "
              "Checked per pairing (a majority of runs beyond the noise: the 95 % interval of "
              "the count above or below one half):", ""]
    lines += _md_table(("condition", "after the gust", "arrives (majority)",
                        "the paper's claim for it"),
                       [(f"{r['family']}, {r['executor']}",
                         count_text(r["arrivals"]["wind"]["k"], n), r["arrives_after_gust"],
                         claim_verdict(r["arrives_after_gust"], expected_to_arrive=(
                             r["method"] != "bc"))) for r in rows])
    return lines


def claim_verdict(arrives: str, expected_to_arrive: bool) -> str:
    """Section 4.6's claim for one pairing: IRL arrives after the gust, BC does not."""
    if arrives == "undecided":
        return "undecided"
    return "supported" if (arrives == "yes") == expected_to_arrive else "contradicted"


def _settings_text(cfg: ExperimentConfig) -> str:
    """Which learner settings ran, and how to add the ones that did not."""
    ran = [f"{METHOD_LABELS[m]} (package defaults)" for m in MAIN_LEARNERS]
    ran += [f"{METHOD_LABELS[m]} (Table 2's values)" for m in cfg.paper_methods]
    text = "Learners that ran: " + "; ".join(ran) + "."
    flags = {"irl_dqn_paper": "add --paper-dqn",
             "irl_qlearning_paper": "add paper_methods=('irl_qlearning_paper',)"}
    for method in ("irl_qlearning_paper", "irl_dqn_paper"):
        if method not in cfg.paper_methods:
            text += f" {METHOD_LABELS[method]}: not run; {flags[method]}."
    return text


def _learner_row(result: ExperimentResult, channel: str, learner: str) -> tuple[str, ...]:
    """One row of the learners' table of ``results.md``."""
    cfg = result.config
    records = result.irl_records(channel, learner)
    n = len(records)
    arrivals = [count_text(sum(a is not None for a in
                               result.arrival_steps(channel, scenario, learner)), n)
                for scenario in SCENARIOS]
    gaps = " / ".join(_fmt(_median(result.optimality_gaps(channel, scenario, learner)))
                      for scenario in SCENARIOS)
    return (METHOD_LABELS[learner], str(_episodes_per_iteration(cfg, learner)),
            count_text(sum(r.converged for r in records), n), *arrivals,
            _fmt(_median(_returned_regrets(records))), gaps)


def _episode_mean(result: ExperimentResult, channel: str, scenario: str, method: str,
                  metric: str) -> float:
    """Mean over runs of the per-episode mean of a per-step metric (flown steps only)."""
    return float(np.mean([np.nanmean(e.steps[metric])
                          for e in result.episodes(channel, scenario, method)]))


def _fmt(x: float, digits: int = 4) -> str:
    return "n/a" if not math.isfinite(x) else f"{x:.{digits}g}"


# -- drawing (each function takes an ax) --------------------------------------------------------
def plot_step_metric(ax: Axes, result: ExperimentResult, channel: str, scenario: str,
                     metric: str, methods: Sequence[str] = METHODS) -> list:
    """Mean and std over runs of ``metric`` at every step, one line per method (Figs. 10,
    11, 13). Methods are shifted a little sideways so their error bars stay readable."""
    artists = []
    width = 0.5 / max(len(methods), 1)
    for k, method in enumerate(methods):
        stats = result.step_stats(channel, scenario, method, metric)
        steps = np.arange(1, stats.mean.size + 1) + (k - (len(methods) - 1) / 2) * width
        scale = _METRIC_SCALE[metric]
        artists.append(ax.errorbar(steps, stats.mean * scale, yerr=stats.std * scale,
                                   marker="o", ms=3, capsize=2, color=_COLOURS[method],
                                   label=METHOD_LABELS[method]))
    ax.set_xlabel("step")
    ax.set_ylabel(METRIC_LABELS[metric])
    ax.set_xticks(range(1, result.config.base_config.hop_limit + 1))
    ax.set_title(f"{_SHORT[metric]}, {scenario}, {CHANNEL_LABELS[channel]}", fontsize=9)
    return artists


def plot_regret(ax: Axes, result: ExperimentResult, channel: str) -> list:
    """The normalised regret of every IRL iteration's learner on its own reward w_i
    (:mod:`uavirl_edu.regret`; 0 = optimal for w_i, 1 = no better than random), for every
    learner of the experiment: from the source, every run thin and the mean over runs bold;
    averaged over every start cell, mean over runs dashed. Where the hyper distance of Fig. 6
    says how far a policy is from the expert, this says how well the inner RL step solved the
    reward it was given."""
    artists = []
    for learner in result.config.learners:
        records = result.irl_records(channel, learner)
        longest = max(r.n_iterations for r in records)
        source = np.full((len(records), longest), np.nan)
        starts = np.full((len(records), longest), np.nan)
        for k, record in enumerate(records):
            source[k, :record.n_iterations] = record.regrets
            starts[k, :record.n_iterations] = record.mean_regrets
            artists += ax.plot(np.arange(1, record.n_iterations + 1), record.regrets,
                               color=_COLOURS[learner], alpha=0.2, lw=0.8)
        x = np.arange(1, longest + 1)
        artists += ax.plot(x, step_statistics(source).mean, color=_COLOURS[learner], lw=2,
                           marker="o", label=f"{METHOD_LABELS[learner]}, from the source")
        artists += ax.plot(x, step_statistics(starts).mean, color=_COLOURS[learner], lw=1.5,
                           ls="--", label=f"{METHOD_LABELS[learner]}, mean over start cells")
    artists.append(ax.axhline(0.0, color="k", lw=0.6))
    artists.append(ax.axhline(1.0, color="tab:gray", lw=0.8, ls=":", label="uniform random"))
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("IRL iteration")
    ax.set_ylabel("normalised regret on w_i")
    ax.set_title(f"Regret of each iteration's learner, {CHANNEL_LABELS[channel]}", fontsize=9)
    return artists


def plot_hyper_distance(ax: Axes, result: ExperimentResult, channel: str) -> list:
    """Fig. 6: D per IRL iteration of every learner of the experiment (the paper settings
    too), every run thin and the mean over runs bold."""
    artists = []
    for learner in result.config.learners:
        records = result.irl_records(channel, learner)
        longest = max(r.n_iterations for r in records)
        table = np.full((len(records), longest), np.nan)
        for row, record in zip(table, records):
            row[:record.n_iterations] = record.hyper_distances
            artists += ax.plot(np.arange(1, record.n_iterations + 1), record.hyper_distances,
                               color=_COLOURS[learner], alpha=0.2, lw=0.8)
        mean = step_statistics(table).mean
        artists += ax.plot(np.arange(1, longest + 1), mean, color=_COLOURS[learner], lw=2,
                           marker="o", label=f"{METHOD_LABELS[learner]} (mean of runs)")
    artists.append(ax.axhline(result.config.irl_epsilon, color="k", ls="--",
                              label=f"epsilon_IRL = {result.config.irl_epsilon:g}"))
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("IRL iteration")
    ax.set_ylabel("hyper distance D = |w . (mu_E - mu_i)|")
    ax.set_title(f"Hyper distance per IRL iteration, {CHANNEL_LABELS[channel]}", fontsize=9)
    return artists


def plot_reward_convergence(ax: Axes, result: ExperimentResult, channel: str, learner: str,
                            iteration: int, run: int = 0) -> list:
    """Figs. 7 and 8: accumulated reward per training episode at one IRL iteration (1-based)
    of one run, raw and as a moving average of 1 % of the episodes."""
    record = result.irl_records(channel, learner)[run]
    ax.set_xlabel("training episode")
    ax.set_ylabel("accumulated reward")
    ax.set_title(f"{METHOD_LABELS[learner]}, iteration {iteration} (seed "
                 f"{result.runs[channel][run].seed})", fontsize=9)
    if iteration > record.n_iterations:
        return [ax.text(0.5, 0.5, f"IRL stopped after {record.n_iterations} iteration(s)",
                        transform=ax.transAxes, ha="center")]
    returns = record.episode_returns[iteration - 1]
    window = max(1, returns.size // 100)
    smooth = np.convolve(returns, np.ones(window) / window, mode="valid")
    return (ax.plot(returns, color=_COLOURS[learner], alpha=0.25, lw=0.5)
            + ax.plot(np.arange(smooth.size) + window - 1, smooth, color=_COLOURS[learner],
                      lw=1.5, label=f"moving average ({window} episodes)"))


def plot_training_metric(ax: Axes, result: ExperimentResult, channel: str, metric: str) -> list:
    """Fig. 9: a metric of every training episode of the returned IRL policy, mean over runs
    (in 100 blocks of episodes) with a one-std band, for every learner of the experiment,
    against the share of the training done (the learners' budgets differ)."""
    artists = []
    for learner in _trained_learners(result.config):
        curves = _training_curves(result, channel, learner)[metric]
        mean, std = curves["mean"] * _METRIC_SCALE[metric], curves["std"] * _METRIC_SCALE[metric]
        x = (np.arange(mean.size) + 0.5) * 100.0 / mean.size  # learners' budgets differ
        artists += ax.plot(x, mean, color=_COLOURS[learner], label=METHOD_LABELS[learner])
        artists.append(ax.fill_between(x, mean - std, mean + std, color=_COLOURS[learner],
                                       alpha=0.2))
    ax.set_xlabel("training episodes done (%)")
    ax.set_ylabel(METRIC_LABELS[metric].replace("(", "per step (") if metric != 
                  "distance_to_destination" else "final " + METRIC_LABELS[metric])
    ax.set_title(f"training: {_SHORT[metric]}, {CHANNEL_LABELS[channel]}", fontsize=9)
    return artists


def plot_paths(ax: Axes, result: ExperimentResult, channel: str, scenario: str,
               method: str) -> list:
    """The paths ``method`` flew in ``scenario`` over the map (Fig. 12): the most frequent
    path bold with its power circles, the others thin; the gust as a dashed arrow."""
    from matplotlib.patches import FancyArrowPatch

    from .plots import draw_path, draw_world

    setup = result.setups[channel]
    world = setup.env.world
    artists = draw_world(ax, world, show_ues=True)
    episodes = result.episodes(channel, scenario, method)
    counts = Counter(e.cells for e in episodes)
    (main_cells, main_count), *others = counts.most_common()
    for cells, _ in others:
        faint = draw_path(ax, world, cells, colour=_COLOURS[method], show_uav=False)
        for artist in faint:
            artist.set_alpha(0.3)
        artists += faint
    main = next(e for e in episodes if e.cells == main_cells)
    artists += draw_path(ax, world, main.cells, main.powers, colour=_COLOURS[method])
    source = setup.env.config.source_cell
    if main.cells[0] != source:
        centres = world.grid.centres_m
        gust = FancyArrowPatch(centres[source], centres[main.cells[0]], arrowstyle="-|>",
                               mutation_scale=14, color="tab:purple", ls="--", lw=1.5)
        ax.add_patch(gust)
        artists.append(gust)
    reached = sum(e.reached for e in episodes)
    ax.set_title(f"{METHOD_LABELS[method]}, {scenario}: reached {reached}/{len(episodes)} runs;"
                 f"\nbold path flown in {main_count} run(s)", fontsize=9)
    return artists


# -- the figures --------------------------------------------------------------------------------
def _figure(n_rows: int, n_cols: int, title: str, size: tuple[float, float] = (4.2, 3.3)
            ) -> tuple[Figure, NDArray]:
    fig = Figure(figsize=(size[0] * n_cols, size[1] * n_rows + 0.6), layout="constrained")
    axes = np.atleast_2d(fig.subplots(n_rows, n_cols, squeeze=False))
    fig.suptitle(title)
    return fig, axes


def _legend_below(fig: Figure, ax: Axes, max_columns: int = 6) -> None:
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center",
               ncol=min(len(labels), max_columns), fontsize=8)


FIGURES = (
    "fig06_hyper_distance", "fig07_qlearning_reward_convergence", "fig08_dqn_reward_convergence",
    "fig09_training_phase", "fig10_nominal_throughput_interference", "fig11_nominal_distance",
    "fig12_wind_paths", "fig13_wind_metrics", "optimality_gaps", "regret_per_iteration",
)
"""The PNG files :func:`reproduce` writes (the paper's figure numbers; the last two are
ours)."""

_WIND_METHODS = ("expert", "irl_qlearning", "irl_dqn", "irl_planner", "maxent_planner", "bc",
                 "shortest_path")


def make_figures(result: ExperimentResult) -> dict[str, Figure]:
    """Every figure of :data:`FIGURES`, keyed by file stem."""
    channels = list(result.runs)
    main = _MAIN_CHANNEL if _MAIN_CHANNEL in channels else channels[0]
    n = result.config.n_runs
    figs: dict[str, Figure] = {}

    fig, axes = _figure(1, len(channels), f"Fig. 6: hyper distance D per IRL iteration ({n} "
                        "runs; thin lines: single runs)")
    for ax, channel in zip(axes[0], channels):
        plot_hyper_distance(ax, result, channel)
    _legend_below(fig, axes[0, 0])
    figs["fig06_hyper_distance"] = fig

    for stem, learner, number in (("fig07_qlearning_reward_convergence", "irl_qlearning", 7),
                                  ("fig08_dqn_reward_convergence", "irl_dqn", 8)):
        fig, axes = _figure(1, 3, f"Fig. {number}: accumulated reward per training episode of "
                            f"{METHOD_LABELS[learner]} at IRL iterations 1-3 "
                            f"({CHANNEL_LABELS[main]})")
        for k, ax in enumerate(axes[0], start=1):
            plot_reward_convergence(ax, result, main, learner, k)
        figs[stem] = fig

    fig, axes = _figure(len(channels), 3, "Fig. 9: throughput, interference and final "
                        "distance of the training episodes of the returned IRL policy "
                        f"(mean and std over {n} runs)")
    for row, channel in zip(axes, channels):
        for ax, metric in zip(row, STEP_METRICS):
            plot_training_metric(ax, result, channel, metric)
    _legend_below(fig, axes[0, 0])
    figs["fig09_training_phase"] = fig

    fig, axes = _figure(len(channels), 2, "Fig. 10: throughput and interference per step, "
                        f"nominal scenario (mean and std over {n} runs)")
    for row, channel in zip(axes, channels):
        for ax, metric in zip(row, STEP_METRICS[:2]):
            plot_step_metric(ax, result, channel, "nominal", metric)
    _legend_below(fig, axes[0, 0])
    figs["fig10_nominal_throughput_interference"] = fig

    fig, axes = _figure(1, len(channels), "Fig. 11: distance to the destination per step, "
                        f"nominal scenario (mean and std over {n} runs)")
    for ax, channel in zip(axes[0], channels):
        plot_step_metric(ax, result, channel, "nominal", "distance_to_destination")
    _legend_below(fig, axes[0, 0])
    figs["fig11_nominal_distance"] = fig

    fig, axes = _figure(1, 4, f"Fig. 12: paths after a gust pushes the UAV from cell "
                        f"{result.config.base_config.source_cell} into cell "
                        f"{result.config.wind_cell} ({CHANNEL_LABELS[main]}, {n} runs)",
                        size=(4.6, 4.6))
    for ax, method in zip(axes[0], ("bc", "irl_qlearning", "irl_dqn", "irl_planner")):
        plot_paths(ax, result, main, "wind", method)
    figs["fig12_wind_paths"] = fig

    fig, axes = _figure(len(channels), 3, "Fig. 13: throughput, interference and distance per "
                        f"step in the wind scenario (mean and std over {n} runs)")
    for row, channel in zip(axes, channels):
        for ax, metric in zip(row, STEP_METRICS):
            plot_step_metric(ax, result, channel, "wind", metric, _WIND_METHODS)
    _legend_below(fig, axes[0, 0])
    figs["fig13_wind_metrics"] = fig

    fig, axes = _figure(1, len(channels), "Optimality gap: expert's return minus the method's, "
                        f"on the expert's reward ({n} runs)")
    for ax, channel in zip(axes[0], channels):
        plot_optimality_gaps(ax, result, channel)
    figs["optimality_gaps"] = fig

    fig, axes = _figure(1, len(channels), "Normalised regret of each IRL iteration's learner "
                        f"on its own reward w_i\n({n} runs; thin: single runs from the source; "
                        "dashed: mean over start cells)")
    for ax, channel in zip(axes[0], channels):
        plot_regret(ax, result, channel)
    _legend_below(fig, axes[0, 0], max_columns=2)
    figs["regret_per_iteration"] = fig
    return figs


def plot_optimality_gaps(ax: Axes, result: ExperimentResult, channel: str) -> list:
    """Mean and std over runs of the optimality gap of every method of the experiment (the
    paper settings too), both scenarios side by side."""
    artists = []
    methods = result.config.methods
    x = np.arange(len(methods))
    for k, scenario in enumerate(SCENARIOS):
        gaps = [result.optimality_gaps(channel, scenario, m) for m in methods]
        artists.append(ax.bar(x + (k - 0.5) * 0.38, [g.mean() for g in gaps], 0.38,
                              yerr=[g.std() for g in gaps], capsize=2, label=scenario))
    ax.set_xticks(x, [METHOD_LABELS[m] for m in methods], rotation=30, ha="right", fontsize=8)
    ax.set_ylabel("optimality gap (return)")
    ax.set_title(CHANNEL_LABELS[channel], fontsize=9)
    ax.legend(fontsize=8)
    return artists


# -- writing ------------------------------------------------------------------------------------
def _save_figure(fig: Figure, path: Path) -> Path:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    return atomic_write(path, lambda handle: fig.savefig(handle, format="png", dpi=110))


def write_results(result: ExperimentResult, out_dir: str | Path,
                  command: str = "uavirl_edu.reproduce.write_results") -> list[Path]:
    """Write every figure, ``results.json`` and ``results.md`` into ``out_dir``.

    Each file is written atomically (:func:`~uavirl_edu.atomic_files.atomic_write`): interrupted at any
    point, the folder holds only complete files, some of them possibly from an earlier run.
    """
    out = Path(out_dir)
    written = [_save_figure(fig, out / f"{stem}.png")
               for stem, fig in make_figures(result).items()]
    text = json.dumps(results_dict(result), indent=1, sort_keys=True) + "\n"
    written.append(atomic_write(out / "results.json", lambda h: h.write(text.encode())))
    md = results_markdown(result, command)
    written.append(atomic_write(out / "results.md", lambda h: h.write(md.encode())))
    return written


def reproduce(out_dir: str | Path = "figures", *, fast: bool = False, n_runs: int | None = None,
              paper_dqn: bool = False, progress: bool = True, **budget: Any) -> ExperimentResult:
    """Run the section-4 experiment (:func:`reproduce_config`) and write its files, then
    ``timings.json`` (the seconds of each phase).

    The files are written into a temporary folder beside ``out_dir`` that replaces it only
    once all are complete (:func:`~uavirl_edu.atomic_files.atomic_folder`; files of ``out_dir`` that
    this run does not write are kept): interrupted, ``out_dir`` stays as it was and no
    temporary folder is left behind."""
    config = reproduce_config(fast, n_runs, paper_dqn=paper_dqn, **budget)
    start = time.perf_counter()
    result = run_experiment(config, progress=progress)
    result.seconds["experiment_s"] = time.perf_counter() - start
    command = "python -m uavirl_edu reproduce" + (" --fast" if fast else "") + (
        f" --runs {n_runs}" if n_runs is not None else "") + (
        " --paper-dqn" if paper_dqn else "")
    start = time.perf_counter()
    with atomic_folder(out_dir) as staging:
        write_results(result, staging, command)
        result.seconds["writing_s"] = time.perf_counter() - start
        timings = json.dumps(_clean(result.seconds, 4), indent=1, sort_keys=True) + "\n"
        atomic_write(staging / "timings.json", lambda h: h.write(timings.encode()))
    return result
