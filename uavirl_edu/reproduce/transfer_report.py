"""The transfer experiment's report: ``transfer.json``, ``transfer.md`` and its figures.

For each family and method: the optimality gaps over worlds and seeds (the primary score),
the arrivals where the world's expert arrives (counts with 95 % Wilson intervals), the mean
throughput and interference. Each recovered reward, flown, is compared with behavioural
cloning by the one rule of ``results.md`` (:data:`~uavirl_edu.reproduce.claims.VERDICT_RULE`),
over the paired flights (same world, same seed) on which the two differ:

- *beats BC*: k = the pairs where the reward's gap is below BC's, of the n pairs whose gaps
  differ;
- *arrives where BC does not*: among the worlds where the world's expert arrives, k = the
  pairs where the reward's flight arrives and BC's does not, of the n pairs where exactly one
  arrives.
"""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from .._internal.atomic_files import atomic_folder, atomic_write
from ..evaluation.transfer import TransferConfig, TransferResult, run_transfer
from ..evaluation.transfer_records import TRANSFER_LABELS, TRANSFER_METHODS, WorldRecord
from ..sim.world_families import endpoint_hops
from .claims import VERDICT_RULE
from .counts import (UNDECIDED, _count, count_text, count_verdict, fmt_number,
                     markdown_table)

__all__ = ["REWARD_METHODS", "GAP_TOLERANCE", "TRANSFER_FILES", "transfer_summary",
           "transfer_markdown",
           "transfer_figures", "write_transfer", "transfer", "load_transfer_summary"]

REWARD_METHODS = ("irl_planner", "maxent_planner", "irl_dqn_markov", "maxent_dqn_markov",
                  "irl_qlearning_markov", "maxent_qlearning_markov")
"""The flyers of a recovered reward, each compared with behavioural cloning."""
GAP_TOLERANCE = 1e-9
"""Gaps closer than this count as equal (a tie: the pair is left out of the comparison)."""
TRANSFER_FILES = ("transfer.json", "transfer.md", "transfer_gaps.png", "transfer_world.png")
"""The files :func:`write_transfer` writes."""


def _any_count(k: int, n: int) -> dict[str, Any]:
    """A count for transfer.json, n = 0 included (then no interval)."""
    return _count(k, n) if n else {"k": 0, "n": 0, "interval_95": None}


def _any_count_text(entry: dict[str, Any] | None) -> str:
    """``"k/n [lo-hi]"``, ``"0/0"`` for no flights, ``"n/a"`` for None."""
    if entry is None:
        return "n/a"
    return count_text(entry["k"], entry["n"]) if entry["n"] else "0/0"


def _paired(worlds: tuple[WorldRecord, ...], method: str, other: str
            ) -> list[tuple[Any, Any, bool]]:
    """``(flight of method, flight of other, expert arrived)`` for each world and seed both
    flew."""
    pairs = []
    for world in worlds:
        expert_arrived = world.of("expert")[0].arrived
        theirs = {f.seed: f for f in world.of(other)}
        pairs += [(f, theirs[f.seed], expert_arrived) for f in world.of(method)
                  if f.seed in theirs]
    return pairs


def _comparison(worlds: tuple[WorldRecord, ...], method: str) -> dict[str, Any]:
    """The two verdicts of ``method`` against behavioural cloning in ``worlds``."""
    pairs = _paired(worlds, method, "bc")
    differ = [(a, b) for a, b, _ in pairs if abs(a.gap - b.gap) > GAP_TOLERANCE]
    lower = sum(a.gap < b.gap for a, b in differ)
    one_arrives = [(a, b) for a, b, arrived in pairs if arrived and a.arrived != b.arrived]
    arrives = sum(a.arrived for a, _ in one_arrives)

    def verdict(k: int, n: int) -> dict[str, Any]:
        return {**_any_count(k, n), "verdict": count_verdict(k, n) if n else UNDECIDED}

    return {"pairs": len(pairs), "beats_bc": verdict(lower, len(differ)),
            "arrives_where_bc_does_not": verdict(arrives, len(one_arrives))}


def _quartiles(values: list[float]) -> dict[str, float]:
    array = np.asarray(values, dtype=float)
    q1, median, q3 = np.percentile(array, [25, 50, 75])
    return {"median": float(median), "q1": float(q1), "q3": float(q3),
            "mean": float(array.mean()), "zero": int(np.sum(np.abs(array) <= GAP_TOLERANCE))}


def _method_summary(worlds: tuple[WorldRecord, ...], method: str) -> dict[str, Any] | None:
    flights = [(f, w.of("expert")[0].arrived) for w in worlds for f in w.of(method)]
    if not flights:
        return None
    where = [f.arrived for f, expert_arrived in flights if expert_arrived]
    return {
        "flights": len(flights),
        "gap": _quartiles([f.gap for f, _ in flights]),
        "gaps": [round(f.gap, 6) for f, _ in flights],
        "arrived": _count(sum(f.arrived for f, _ in flights), len(flights)),
        "arrives_where_expert_does": _any_count(sum(where), len(where)),
        "throughput_mbps": float(np.mean([f.throughput_mbps for f, _ in flights])),
        "interference_mw": float(np.mean([f.interference_mw for f, _ in flights])),
    }


def _family_summary(worlds: tuple[WorldRecord, ...]) -> dict[str, Any]:
    expert = [w.of("expert")[0] for w in worlds]
    hops = [endpoint_hops(w.config) for w in worlds]
    learner_worlds = tuple(w for w in worlds if w.of("irl_dqn_markov"))
    arrived = [f.arrived for f in expert]
    irl = {a: [f.gap for w, e in zip(worlds, expert) if e.arrived == a for f in w.of(
        "irl_planner")] for a in (True, False)}
    dense = {a: [w.destination_ues for w, e in zip(worlds, expert) if e.arrived == a]
             for a in (True, False)}
    return {
        "worlds": len(worlds),
        "learner_worlds": len(learner_worlds),
        "hop_limit": {"median": float(np.median([w.config.hop_limit for w in worlds]))},
        "destination_ues_where_expert": {
            "arrives": float(np.median(dense[True])) if dense[True] else None,
            "does_not_arrive": float(np.median(dense[False])) if dense[False] else None},
        "expert_arrives": _any_count(sum(arrived), len(arrived)),
        "fewest_moves": {"median": float(np.median(hops)), "min": int(min(hops)),
                         "max": int(max(hops))},
        "irl_planner_gap_where_expert": {
            "arrives": float(np.median(irl[True])) if irl[True] else None,
            "does_not_arrive": float(np.median(irl[False])) if irl[False] else None},
        "methods": {m: s for m in TRANSFER_METHODS
                    if (s := _method_summary(worlds, m)) is not None},
        "against_bc": {m: _comparison(learner_worlds if "markov" in m else worlds, m)
                       for m in REWARD_METHODS
                       if any(w.of(m) for w in worlds)},
    }


def transfer_summary(result: TransferResult) -> dict[str, Any]:
    """Everything ``transfer.json`` holds: the settings, the recovered rewards, and per
    family the worlds' facts, each method's scores and each reward's verdicts against BC."""
    config = dataclasses.asdict(result.config)
    config.pop("scheduler")  # where it ran does not change what it found
    return {
        "config": config,
        "rewards": {"seeds": list(result.rewards.seeds),
                    "irl": result.rewards.irl.tolist(), "maxent": result.rewards.maxent.tolist()},
        "families": {family: _family_summary(result.family(family))
                     for family in result.config.families},
        "verdict_rule": VERDICT_RULE,
    }


def _reading(family: str, summary: dict[str, Any]) -> list[str]:
    """What the numbers of ``family`` say, sentence by sentence, from the numbers."""
    methods, against = summary["methods"], summary["against_bc"]
    irl, bc = methods["irl_planner"], methods["bc"]
    lines = [f"In `{family}` the world's own expert arrives in "
             f"{_any_count_text(summary['expert_arrives'])} of the worlds (fewest moves from "
             f"source to destination: median {summary['fewest_moves']['median']:g}, "
             f"{summary['fewest_moves']['min']}-{summary['fewest_moves']['max']})."]
    dense = summary["destination_ues_where_expert"]
    if dense["arrives"] is not None and dense["does_not_arrive"] is not None:
        denser = dense["does_not_arrive"] > dense["arrives"]
        lines.append(f"Where it arrives, the BSs around the destination serve a median of "
                     f"{dense['arrives']:g} UEs; where it does not, {dense['does_not_arrive']:g}"
                     + (": a destination in a dense neighbourhood costs interference on the "
                        "last hops that the success feature does not pay back under the "
                        "expert's weights." if denser else "."))
    verdict = against["irl_planner"]["beats_bc"]
    word = {"agree": "beats", "differ": "does not beat",
            "undecided": "cannot be told apart from"}[verdict["verdict"]]
    lines.append(
        f"Algorithm 1's reward, planned exactly, has median gap "
        f"{fmt_number(irl['gap']['median'], 3)} (equal to the expert in "
        f"{irl['gap']['zero']}/{irl['flights']} flights) against BC's "
        f"{fmt_number(bc['gap']['median'], 3)}: it {word} BC (lower gap in "
        f"{_any_count_text(verdict)} of the pairs that differ).")
    where = summary["irl_planner_gap_where_expert"]
    if where["arrives"] is not None and where["does_not_arrive"] is not None:
        lines.append(f"Its median gap is {fmt_number(where['arrives'], 3)} where the expert "
                     f"arrives and {fmt_number(where['does_not_arrive'], 3)} where it does not.")
    arrive = against["irl_planner"]["arrives_where_bc_does_not"]
    if arrive["n"]:
        lines.append(f"Where the expert arrives and exactly one of the two does, it is the "
                     f"reward's flight in {_any_count_text(arrive)} "
                     f"({arrive['verdict']}).")
    maxent = against["maxent_planner"]["beats_bc"]
    lines.append(f"MaxEnt's reward, planned, has median gap "
                 f"{fmt_number(methods['maxent_planner']['gap']['median'], 3)} and a lower gap "
                 f"than BC in {_any_count_text(maxent)} ({maxent['verdict']}).")
    return [" ".join(lines)]


def transfer_markdown(summary: dict[str, Any], command: str = "python -m uavirl_edu transfer"
                      ) -> str:
    """``transfer.md``: per family, the table of methods and the verdicts, then what they
    mean, every number from ``summary``."""
    config = summary["config"]
    lines = ["# Does the reward transfer?", "",
             f"Regenerate with `{command}`. Rewards recovered in the paper's world for seeds "
             f"{summary['rewards']['seeds']} (Algorithm 1 with the exact planner, stopping "
             "iteration; MaxEnt IRL), and behavioural cloning's tree fitted there, flown in "
             f"{config['n_worlds']} unseen worlds per family ({config['n_learner_worlds']} with "
             f"the trained learners: {config['budget']['dqn_episodes']} DQN and "
             f"{config['budget']['qlearning_episodes']} Q-learning episodes in each new world). "
             "Every gap is the new world's expert's discounted return from the source minus "
             "the flight's, both on the expert's weights.", "", VERDICT_RULE + " Here each "
             "reward is paired with BC on the same world and seed: *beats BC* counts the pairs "
             "where its gap is lower among those whose gaps differ; *arrives where BC does not* "
             "counts, where the world's expert arrives, the pairs where it arrives and BC does "
             "not, among those where exactly one arrives.", ""]
    for family, entry in summary["families"].items():
        lines += [f"## {family}", ""]
        rows = [[TRANSFER_LABELS[m], s["flights"],
                 f"{fmt_number(s['gap']['median'], 3)} [{fmt_number(s['gap']['q1'], 3)}-"
                 f"{fmt_number(s['gap']['q3'], 3)}]",
                 _any_count_text(s["arrives_where_expert_does"]),
                 fmt_number(s["throughput_mbps"], 3), fmt_number(s["interference_mw"], 3)]
                for m, s in entry["methods"].items()]
        lines += markdown_table(["method", "flights", "gap: median [quartiles]",
                                 "arrives where the expert does", "throughput (Mbps)",
                                 "interference (mW)"], rows) + [""]
        rows = [[TRANSFER_LABELS[m], f"{_any_count_text(c['beats_bc'])} "
                 f"{c['beats_bc']['verdict']}",
                 f"{_any_count_text(c['arrives_where_bc_does_not'])}"
                 f" {c['arrives_where_bc_does_not']['verdict']}"]
                for m, c in entry["against_bc"].items()]
        lines += markdown_table(["reward, flown by", "beats BC", "arrives where BC does not"],
                                rows) + [""]
        lines += _reading(family, entry) + [""]
    return "\n".join(lines)


def transfer_figures(result: TransferResult) -> dict[str, Figure]:
    """``transfer_gaps``: the gaps per method, a panel per family; ``transfer_world``: the
    first world of the first family with every method's flight."""
    from ..plots.transfer import plot_transfer_flights, plot_transfer_gaps
    from ..sim.world import World

    families = result.config.families
    gaps = Figure(figsize=(2.2 + 3.0 * len(families), 4.2), layout="constrained")
    gaps.suptitle("Optimality gap against each unseen world's expert, V*(source) - V(source) "
                  "on its weights (lower is better)")
    axes = np.atleast_1d(gaps.subplots(1, len(families), sharey=True))
    for k, (ax, family) in enumerate(zip(axes, families)):
        worlds = result.family(family)
        plot_transfer_gaps(ax, {m: [f.gap for w in worlds for f in w.of(m)]
                                for m in TRANSFER_METHODS}, family)
        ax.set_xlabel("optimality gap")
        if k:
            ax.tick_params(labelleft=False)
    world = Figure(figsize=(7.5, 8.5), layout="constrained")
    record = result.family(families[0])[0]
    ax = world.subplots()
    plot_transfer_flights(ax, World(record.config), record)
    handles, labels = ax.get_legend_handles_labels()
    world.legend(handles, labels, loc="outside lower center", ncol=2, fontsize=7)
    return {"transfer_gaps": gaps, "transfer_world": world}


def write_transfer(result: TransferResult, out_dir: str | Path,
                   command: str = "python -m uavirl_edu transfer") -> list[Path]:
    """Write :data:`TRANSFER_FILES` into ``out_dir``, each file atomically."""
    from . import _save_figure

    out = Path(out_dir)
    summary = transfer_summary(result)
    text = json.dumps(summary, indent=1, sort_keys=True) + "\n"
    written = [atomic_write(out / "transfer.json", lambda h: h.write(text.encode()))]
    md = transfer_markdown(summary, command)
    written.append(atomic_write(out / "transfer.md", lambda h: h.write(md.encode())))
    written += [_save_figure(fig, out / f"{stem}.png")
                for stem, fig in transfer_figures(result).items()]
    return written


def transfer(out_dir: str | Path = "figures", config: TransferConfig | None = None, *,
             progress: bool = True, command: str = "python -m uavirl_edu transfer"
             ) -> tuple[TransferResult, float]:
    """Run the transfer experiment and write its files into ``out_dir``, all or none
    (:func:`~uavirl_edu._internal.atomic_files.atomic_folder`); returns the result and the
    seconds taken."""
    start = time.perf_counter()
    result = run_transfer(config, progress=progress)
    with atomic_folder(out_dir) as staging:
        write_transfer(result, staging, command)
    return result, time.perf_counter() - start


def load_transfer_summary(path: str | Path) -> dict[str, Any]:
    """The summary a run wrote to ``transfer.json`` (plain JSON, no pickle)."""
    with open(path, encoding="utf-8") as handle:
        summary = json.load(handle)
    if not isinstance(summary, dict) or "families" not in summary:
        raise ValueError(f"path = '{path}' is invalid: expected a transfer.json written by "
                         "python -m uavirl_edu transfer")
    return summary
