"""``results.json`` and ``results.md``: every number of an experiment, and every claim of the
paper beside our measured value (counts over runs with a 95 % Wilson score interval)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._internal.checks import is_integer
from ..evaluation import (METHOD_LABELS, SCENARIOS, STEP_METRICS, ExperimentConfig,
                          ExperimentResult, channel_feature_gap, make_scenarios)
from ..plots.labels import CHANNEL_LABELS
from .claim_checks import MAIN_LEARNERS, arrival_summary
from .claims import (Claim, MAIN_CHANNEL, VERDICT_RULE, claim_channel, claims,
                     claims_summary)
from ..evaluation.curves import binned, episodes_per_iteration, training_curves
from .observation_section import MARKOV_PAIRS, observation_section
from .counts import (_count, _median, _returned_regrets, count_text, fmt_number,
                     markdown_table)
from .gust_section import beyond_the_paper, beyond_the_paper_markdown
from .rules_section import mu_forms, mu_forms_markdown, return_rules, return_rules_markdown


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


def _stats(values: NDArray[np.float64]) -> dict[str, Any]:
    finite = values[np.isfinite(values)]
    return {"mean": float(finite.mean()) if finite.size else None,
            "std": float(finite.std()) if finite.size else None,
            "n": int(finite.size), "per_run": values}


def results_dict(result: ExperimentResult) -> dict[str, Any]:
    """Every number of the experiment as plain JSON types (deterministic for fixed seeds).

    Per channel, ``irl[learner]`` for every learner of ``config.learners`` (the package's two
    and the paper settings that ran) holds, per run, D of every IRL iteration (Fig. 6) and
    the normalised regret of every iteration's learner on its own reward w_i (``regrets``:
    from the source, ``mean_regrets``: over every start cell; 0 = optimal, 1 = no better than
    random), the returned policy's (``returned_regret``, at ``returned_iteration``) and their
    median; the three return rules' iterations and mixture coefficients, every iteration's
    return and arrival per scenario, and per rule the arrivals and median optimality gap
    (``return_rules``); counts over runs (``stopped``: D < epsilon_IRL; ``arrivals`` per
    scenario) as ``{"k", "n", "interval_95"}`` with the Wilson score interval.
    ``scenarios[s][method]`` holds every method of ``config.methods``. ``n_jobs`` and
    ``scheduler`` (where the work ran, not a result) are left out of ``config``.
    """
    cfg = result.config
    config = {f.name: getattr(cfg, f.name) for f in fields(cfg)
              if f.name not in ("base_config", "n_jobs", "scheduler", "budget")}
    config["budget"] = asdict(cfg.budget)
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
                "episodes_per_iteration": episodes_per_iteration(cfg, learner),
                "n_iterations": [r.n_iterations for r in records],
                "converged": [r.converged for r in records],
                "stopped": _count(sum(r.converged for r in records), len(records)),
                "returned_iteration": [r.returned_iteration for r in records],
                "stopping_iteration": [r.stopping_iteration for r in records],
                "closest_iteration": [r.closest_iteration for r in records],
                "mixture": [r.mixture for r in records],
                "iteration_returns": {name: [r.iteration_returns[name] for r in records]
                                      for name in SCENARIOS},
                "iteration_arrivals": {name: [r.iteration_arrivals[name].tolist()
                                              for r in records] for name in SCENARIOS},
                "return_rules": return_rules(result, channel, learner),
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
                "first_seed_episode_returns_binned": [binned(x) for x in
                                                      records[0].episode_returns[:3]],
                "training_binned": training_curves(result, channel, learner),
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
            "expert": expert, "irl": irl, "mu_forms": mu_forms(result, channel),
            "beyond_the_paper": {"pairings": beyond_the_paper(result, channel),
                                 "maxent_weights": maxent_weights},
            "bc": {"accuracy": [r.accuracy for r in bc], "depth": [r.depth for r in bc],
                   "n_leaves": [r.n_leaves for r in bc]},
            "scenarios": per_scenario,
        }
    return _clean({"format": "uavirl_edu.results", "version": 1, "config": config,
                   "claims": [asdict(c) for c in claims(result)], "channels": channels})


def claims_markdown(rows: Sequence[Claim]) -> str:
    """The claims as a Markdown table (the first table of ``results.md``), each row with the
    channel its verdict is measured on (:func:`~uavirl_edu.reproduce.claims.claim_channel`:
    the probabilistic channel, but for a claim about the LoS channel), that measurement, the
    LoS channel's beside it and the verdict (:data:`~uavirl_edu.reproduce.claims.VERDICTS`)."""
    return "\n".join(markdown_table(
        ("#", "claim", "paper", "verdict measured on", "ours", "ours, LoS channel", "verdict",
         "reason"),
        [(i + 1, c.claim, c.paper, CHANNEL_LABELS[claim_channel(c.id)], c.measured,
          c.measured_los, c.verdict, c.reason) for i, c in enumerate(rows)]))


def claims_section(rows: Sequence[Claim]) -> list[str]:
    """The section of ``results.md`` on the paper's claims: the verdict rule
    (:data:`~uavirl_edu.reproduce.claims.VERDICT_RULE`), stated once, how many claims get
    each verdict, and the table (:func:`claims_markdown`)."""
    return ["## The paper's numeric claims", "", VERDICT_RULE + " " + claims_summary(rows), "",
            claims_markdown(rows)]


_FLAGS = {"fast": "--fast", "n_runs": "--runs", "paper_dqn": "--no-paper-dqn",
          "qlearning_episodes": "--qlearning-episodes", "dqn_episodes": "--dqn-episodes",
          "train_per_channel": "--train-per-channel"}
"""The arguments of :func:`~uavirl_edu.reproduce.reproduce` that ``python -m uavirl_edu
reproduce`` takes as flags (a switch: the bare flag, when it differs from the default: True,
but ``paper_dqn`` False)."""


def reproduce_command_line(fast: bool = False, n_runs: int | None = None,
                           paper_dqn: bool = True, **budget: Any) -> str:
    """The command that runs :func:`~uavirl_edu.reproduce.reproduce` with these arguments, for
    results.md's "Produced by": ``python -m uavirl_edu reproduce`` with a flag for each
    argument given (``--fast``, ``--runs``, ``--no-paper-dqn``, then the budgets in the order
    given); a budget that has no flag makes it the Python call instead."""
    switches = {"fast": fast, "n_runs": n_runs, "paper_dqn": not paper_dqn or None}
    given = {key: value.item() if isinstance(value, np.generic) else value
             for key, value in {**switches, **budget}.items()
             if key in budget or (value is not None and value is not False)}
    if not set(given) <= set(_FLAGS):
        return "uavirl_edu.reproduce.reproduce(" + ", ".join(
            f"{key}={value!r}" for key, value in given.items()) + ")"
    return " ".join(["python -m uavirl_edu reproduce"] + [
        _FLAGS[key] if isinstance(value, bool) else f"{_FLAGS[key]} {value}"
        for key, value in given.items() if value is not False])


def results_markdown(result: ExperimentResult,
                     command: str = "uavirl_edu.reproduce.write_results") -> str:
    """``results.md``: the claims table, then per channel and scenario one row per method."""
    cfg = result.config
    lines = [
        "# Section 4 of the paper, reproduced", "",
        f"Produced by `{command}`: {cfg.n_runs} runs (seeds {cfg.seeds[0]}..{cfg.seeds[-1]}; "
        "run k trains every learner on seed k) on the channels "
        f"{', '.join(result.runs)}; IRL: max-margin, epsilon_IRL = {cfg.irl_epsilon:g}, at most "
        f"{cfg.budget.irl_max_iter} iterations; Q-learning {cfg.budget.qlearning_episodes} and "
        f"DQN {cfg.budget.dqn_episodes} training episodes per IRL iteration (the paper: 1e4); "
        f"BC on {cfg.budget.bc_demonstrations} expert demonstrations with wind p = "
        f"{cfg.budget.bc_wind:g}. Means and "
        "standard deviations (ddof = 0) are over runs; a count over runs reads "
        "\"k/n [lo-hi]\", [lo-hi] its 95 % Wilson score interval, the spread the runs "
        "alone would give. " + (
            "Every channel trains its own learners." if cfg.train_per_channel else
            f"The learners of a run are trained once, in the {next(iter(result.runs))} "
            "channel, and flown in every channel: the channels' normalised features differ by "
            f"at most {channel_feature_gap(result.setups):.1e}, below float32 resolution, so "
            "the observations, and the training, would be the same."), "",
        "", _settings_text(cfg), "",
    ]
    lines += claims_section(claims(result))
    for channel in result.runs:
        lines += ["", f"## The apprenticeship learners, {CHANNEL_LABELS[channel]}", ""]
        lines += markdown_table(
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
    lines += return_rules_markdown(result)
    lines += mu_forms_markdown(result)
    lines += beyond_the_paper_markdown(result)
    lines += observation_section(result, MAIN_CHANNEL if MAIN_CHANNEL in result.runs
                                 else next(iter(result.runs)))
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
                    fmt_number(_episode_mean(result, channel, scenario, method, "throughput_bps")
                         * 1e-6),
                    fmt_number(_episode_mean(result, channel, scenario, method, "interference_mw")
                         * 1e3),
                    f"{gap.mean():.4f} +- {gap.std():.4f}",
                    (f"{cost[feasible].mean():.3f} ({feasible.sum()}/{cost.size} feasible)"
                     if feasible.any() else f"infeasible in all {cost.size} runs")))
            lines += markdown_table(("method", "arrival", "mean throughput (Mbit/s)",
                                "mean interference (uW)", "optimality gap (return)",
                                "gap on problem (10)"), rows)
    lines += ["", "The optimality gap is the exact expert's discounted return minus the "
              "method's, both scored with the expert's reward weights (0 for the expert); the "
              "gap on problem (10) is the method's cost minus the exact minimum of (10), over "
              "the runs whose path is feasible for (10).", ""]
    return "\n".join(lines)


def _settings_text(cfg: ExperimentConfig) -> str:
    """Which learner settings ran, and how to add the ones that did not."""
    ran = [f"{METHOD_LABELS[m]} (package defaults)" for m in MAIN_LEARNERS]
    ran += [f"{METHOD_LABELS[m]} (package defaults, reading the Markov observation)"
            for _, m in MARKOV_PAIRS if m in cfg.learners]
    ran += [f"{METHOD_LABELS[m]} (Table 2's values)" for m in cfg.paper_methods]
    text = "Learners that ran: " + "; ".join(ran) + "."
    flags = {"irl_dqn_paper": "drop --no-paper-dqn",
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
    gaps = " / ".join(fmt_number(_median(result.optimality_gaps(channel, scenario, learner)))
                      for scenario in SCENARIOS)
    return (METHOD_LABELS[learner], str(episodes_per_iteration(cfg, learner)),
            count_text(sum(r.converged for r in records), n), *arrivals,
            fmt_number(_median(_returned_regrets(records))), gaps)


def _episode_mean(result: ExperimentResult, channel: str, scenario: str, method: str,
                  metric: str) -> float:
    """Mean over runs of the per-episode mean of a per-step metric (flown steps only)."""
    return float(np.mean([np.nanmean(e.steps[metric])
                          for e in result.episodes(channel, scenario, method)]))
