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

The package holds one job a module: :mod:`.claims` (the paper's claims, checked),
:mod:`.counts` (counts over runs and their intervals), :mod:`.report` (``results.json`` and
``results.md``) and :mod:`.figures` (the figures, composed of the drawing functions of
:mod:`uavirl_edu.plots`); this module holds the writing. The budgets live in
:mod:`uavirl_edu.evaluation.budgets`.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from ..evaluation.budgets import reproduce_config
from ..evaluation import ExperimentResult, run_experiment
from .._internal.atomic_files import atomic_folder, atomic_write
from .claim_checks import MAIN_LEARNERS, Check, arrival_summary
from .claims import CLAIM_IDS, MAIN_CHANNEL, Claim, claims
from .counts import count_text, wilson_interval
from .figures import FIGURES, make_figures
from .gust_section import (NO_CLAIM, beyond_the_paper, beyond_the_paper_section, claim_text,
                           claim_verdict, expected_to_arrive, gust_claims_table)
from .report import (_clean, claims_markdown, reproduce_command_line, results_dict,
                     results_markdown)

__all__ = ["FIGURES", "CLAIM_IDS", "Check", "Claim", "reproduce_config", "wilson_interval",
           "count_text", "arrival_summary", "beyond_the_paper", "beyond_the_paper_section",
           "gust_claims_table", "expected_to_arrive", "claim_text", "claim_verdict", "NO_CLAIM",
           "claims", "claims_markdown", "results_dict", "results_markdown",
           "make_figures", "write_results", "reproduce", "phase_times", "MAIN_CHANNEL",
           "MAIN_LEARNERS"]


# -- writing ------------------------------------------------------------------------------------
def _save_figure(fig: Figure, path: Path) -> Path:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    return atomic_write(path, lambda handle: fig.savefig(handle, format="png", dpi=110))


def write_results(result: ExperimentResult, out_dir: str | Path,
                  command: str = "uavirl_edu.reproduce.write_results") -> list[Path]:
    """Write every figure, ``results.json`` and ``results.md`` into ``out_dir``.

    Each file is written atomically (:func:`~uavirl_edu._internal.atomic_files.atomic_write`):
    interrupted at any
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


def phase_times(seconds: dict[str, float]) -> str:
    """One line of ``timings.json``'s phases: the wall-clock seconds of the experiment and of
    the writing, then each training task's seconds (process time, summed over its workers),
    the longest first."""
    wall = {key: seconds[key] for key in ("experiment_s", "writing_s") if key in seconds}
    tasks = sorted(((key, value) for key, value in seconds.items() if key not in wall),
                   key=lambda item: (-item[1], item[0]))
    return ("phase times (timings.json): " + ", ".join(f"{k} {v:.0f} s" for k, v in wall.items())
            + "; training, process time: " + ", ".join(f"{k} {v:.0f} s" for k, v in tasks))


def reproduce(out_dir: str | Path = "figures", *, fast: bool = False, n_runs: int | None = None,
              paper_dqn: bool = True, progress: bool = True, scheduler: str | None = None,
              **budget: Any) -> ExperimentResult:
    """Run the section-4 experiment (:func:`reproduce_config`) and write its files, then
    ``timings.json`` (the seconds of each phase).

    The files are written into a temporary folder inside ``out_dir`` and moved in only once
    all are complete (:func:`~uavirl_edu._internal.atomic_files.atomic_folder`; files of ``out_dir``
    that this run does not write are kept): interrupted, ``out_dir`` stays as it was and no
    temporary folder is left behind. ``scheduler``: None, or a Dask scheduler's address whose
    workers train the runs (where they run changes no result)."""
    config = reproduce_config(fast, n_runs, paper_dqn=paper_dqn, **budget).replace(
        scheduler=scheduler)
    start = time.perf_counter()
    result = run_experiment(config, progress=progress)
    result.seconds["experiment_s"] = time.perf_counter() - start
    command = reproduce_command_line(fast, n_runs, paper_dqn, **budget)
    start = time.perf_counter()
    with atomic_folder(out_dir) as staging:
        write_results(result, staging, command)
        result.seconds["writing_s"] = time.perf_counter() - start
        timings = json.dumps(_clean(result.seconds, 4), indent=1, sort_keys=True) + "\n"
        atomic_write(staging / "timings.json", lambda h: h.write(timings.encode()))
    return result
