"""``results.json`` and ``results.md``: every number of an experiment, and every claim of the
paper beside our measured value (counts over runs with a 95 % Wilson score interval)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..evaluation import methods as registry
from .._internal.checks import is_integer
from ..evaluation import (METHOD_LABELS, SCENARIOS, STEP_METRICS, ExperimentConfig,
                          ExperimentResult, channel_feature_gap, make_scenarios)
from ..plots.labels import CHANNEL_LABELS
from .counts import AGREE, DIFFER, UNDECIDED
from .claims import (GUST_CLAIMS, Claim, MAIN_CHANNEL, MAIN_LEARNERS, VERDICT_RULE, arrival_summary,
                     claim_channel, claims, claims_summary)
from ..evaluation.curves import binned, episodes_per_iteration, training_curves
from .observation_section import MARKOV_PAIRS, observation_section
from .counts import _count, _median, _returned_regrets, count_text, count_verdict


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
    scenario) as ``{"k", "n", "interval_95"}`` with the Wilson score interval. ``scenarios[s][method]``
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
                "return_rules": _return_rules(result, channel, learner),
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
            "expert": expert, "irl": irl, "mu_forms": _mu_forms(result, channel),
            "beyond_the_paper": {"pairings": beyond_the_paper(result, channel),
                                 "maxent_weights": maxent_weights},
            "bc": {"accuracy": [r.accuracy for r in bc], "depth": [r.depth for r in bc],
                   "n_leaves": [r.n_leaves for r in bc]},
            "scenarios": per_scenario,
        }
    return _clean({"format": "uavirl_edu.results", "version": 1, "config": config,
                   "claims": [asdict(c) for c in claims(result)], "channels": channels})


def _return_rules(result: ExperimentResult, channel: str, learner: str) -> dict[str, Any]:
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


def _mu_forms(result: ExperimentResult, channel: str) -> dict[str, Any]:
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


def _mu_forms_markdown(result: ExperimentResult) -> list[str]:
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
                  f"{_fmt(float(np.median(angles)))} degrees in the median run (range "
                  f"{_fmt(min(angles))}-{_fmt(max(angles))}), and {same_stop}/{len(a)} runs "
                  "stop at the same iteration.", ""]
        rows = []
        for form, records in forms.items():
            cells = []
            for scenario in SCENARIOS:
                gaps, arrivals = result.mu_form_outcomes(channel, scenario, form)
                cells += [count_text(int(arrivals.sum()), arrivals.size), _fmt(_median(gaps))]
            stops = [r.stopping_iteration + 1 for r in records]
            rows.append((form, count_text(sum(r.converged for r in records), len(records)),
                         f"{np.median(stops):g}", *cells))
        lines += _md_table(("eq. (15) read as", f"runs stopping with D < "
                            f"{result.config.irl_epsilon:g}", "median stopping iteration",
                            "nominal: arrives", "nominal: median gap", "wind: arrives",
                            "wind: median gap"), rows)
    return lines


def _return_rules_markdown(result: ExperimentResult) -> list[str]:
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
                    cells += [count, _fmt(_median(gaps))]
                rows.append((METHOD_LABELS[learner], rule, *cells,
                             f"{differ}/{len(records)}" if rule == "closest" else ""))
        lines += _md_table(("learner", "return rule", "nominal: arrives",
                            "nominal: median gap", "wind: arrives", "wind: median gap",
                            "runs where closest is not stopping"), rows)
    return lines


def _md_table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> list[str]:
    cells = [[str(c).replace("|", "/") for c in row] for row in rows]
    return (["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
            + ["| " + " | ".join(row) + " |" for row in cells])


def claims_markdown(rows: Sequence[Claim]) -> str:
    """The claims as a Markdown table (the first table of ``results.md``), each row with the
    channel its verdict is measured on (:func:`~uavirl_edu.reproduce.claims.claim_channel`:
    the probabilistic channel, but for a claim about the LoS channel), that measurement, the
    LoS channel's beside it and the verdict (:data:`~uavirl_edu.reproduce.claims.VERDICTS`)."""
    return "\n".join(_md_table(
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


_FLAGS = {"fast": "--fast", "n_runs": "--runs", "paper_dqn": "--paper-dqn",
          "qlfa_episodes": "--qlfa-episodes", "dqn_episodes": "--dqn-episodes",
          "train_per_channel": "--train-per-channel"}
"""The arguments of :func:`~uavirl_edu.reproduce.reproduce` that ``python -m uavirl_edu
reproduce`` takes as flags (a switch: the bare flag, when True)."""


def reproduce_command_line(fast: bool = False, n_runs: int | None = None,
                           paper_dqn: bool = False, **budget: Any) -> str:
    """The command that runs :func:`~uavirl_edu.reproduce.reproduce` with these arguments, for
    results.md's "Produced by": ``python -m uavirl_edu reproduce`` with a flag for each
    argument given (``--fast``, ``--runs``, ``--paper-dqn``, then the budgets in the order
    given); a budget that has no flag makes it the Python call instead."""
    given = {key: value.item() if isinstance(value, np.generic) else value
             for key, value in {"fast": fast, "n_runs": n_runs, "paper_dqn": paper_dqn,
                                **budget}.items()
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
    ]
    lines += claims_section(claims(result))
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
    lines += _return_rules_markdown(result)
    lines += _mu_forms_markdown(result)
    lines += _beyond_the_paper_markdown(result)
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
    lines += _md_table(("reward", "flown by", "nominal: arrives", "wind: arrives",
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
    return _md_table(("condition", "after the gust", "arrives (majority)",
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


def _settings_text(cfg: ExperimentConfig) -> str:
    """Which learner settings ran, and how to add the ones that did not."""
    ran = [f"{METHOD_LABELS[m]} (package defaults)" for m in MAIN_LEARNERS]
    ran += [f"{METHOD_LABELS[m]} (package defaults, reading the Markov observation)"
            for _, m in MARKOV_PAIRS if m in cfg.learners]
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
    return (METHOD_LABELS[learner], str(episodes_per_iteration(cfg, learner)),
            count_text(sum(r.converged for r in records), n), *arrivals,
            _fmt(_median(_returned_regrets(records))), gaps)


def _episode_mean(result: ExperimentResult, channel: str, scenario: str, method: str,
                  metric: str) -> float:
    """Mean over runs of the per-episode mean of a per-step metric (flown steps only)."""
    return float(np.mean([np.nanmean(e.steps[metric])
                          for e in result.episodes(channel, scenario, method)]))


def _fmt(x: float, digits: int = 4) -> str:
    return "n/a" if not math.isfinite(x) else f"{x:.{digits}g}"

