"""The section-4 experiment that ``python -m uavirl_edu reproduce`` wrote, read back.

``figures/results.json`` (:func:`uavirl_edu.reproduce.results_dict`) keeps every flown path
(cells and power indices per run, scenario and method), the IRL records per run (D per
iteration for Fig. 6, the regrets, the weights) and the tree sizes of behavioural cloning.
:func:`experiment_from_results` turns it back into an
:class:`~uavirl_edu.evaluation.ExperimentResult`: each path is flown again in the channel's
environment, so the per-step metrics (Figs. 10, 11 and 13), the arrival steps and the
optimality gaps are recomputed by :func:`~uavirl_edu.evaluation.episode_from_trajectory`, and
the package's drawing functions (:mod:`uavirl_edu.reproduce`) and the evaluation widgets work
on it unchanged.

What the file does not keep per run is left out: the trained policies (``policies`` is empty),
the training-phase curves of Fig. 9 (``training`` is empty; the file has their mean over runs,
``training_binned``) and the learners' reward per training episode of Figs. 7-8 beyond the first
run (run 0 has the first three iterations' curves in blocks of 1 % of the episodes).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..evaluation.budgets import Budget
from ..sim.config import SimConfig
from ..sim.env import UAVEnv
from ..evaluation import (SCENARIOS, BCRecord, ChannelSetup, Episode, ExperimentConfig,
                          ExperimentResult, IRLRecord, RunResult, episode_from_trajectory,
                          make_scenarios, setup_channel)
from ..sim.policies import ScriptedPolicy
from ..sim.trajectories import Trajectory, rollout

__all__ = ["RESULTS_PATH", "RESULTS_ENV", "results_path", "load_results",
           "experiment_from_results", "replay_path"]

RESULTS_PATH = Path(__file__).resolve().parents[2] / "figures" / "results.json"
"""Where ``python -m uavirl_edu reproduce`` writes results.json in a source checkout."""
RESULTS_ENV = "UAVIRL_RESULTS"
"""The environment variable naming the results.json the chapters read, for an install that
is not a clone (``pip install .`` copies the package, not ``figures/``)."""


def results_path() -> Path:
    """The results.json the chapters read: the file :data:`RESULTS_ENV` names, if set, else
    :data:`RESULTS_PATH`, a clone's ``figures/results.json``."""
    named = os.environ.get(RESULTS_ENV)
    return Path(named) if named else RESULTS_PATH


def load_results(path: str | Path | None = None) -> dict[str, Any]:
    """The parsed results.json at ``path`` (default :func:`results_path`); a missing or
    unreadable file names the command that writes it, and a file that is not a results.json
    (not a JSON object of format ``"uavirl_edu.results"`` with its ``config``, ``claims``
    and ``channels``) is a ``ValueError`` naming it."""
    if path is not None and not isinstance(path, (str, os.PathLike)):
        raise ValueError(f"path = {path!r:.80} is invalid: expected None (the default "
                         "results.json) or a file path (a str or an os.PathLike)")
    where = Path(path) if path is not None else results_path()
    if path is None and not where.exists():
        raise ValueError(f"path = None is invalid here: the default results.json '{where}' does "
                         "not exist (an install that is not a clone carries no figures/): set "
                         f"the environment variable {RESULTS_ENV} to a results.json, a clone's "
                         "figures/results.json or one written by `python -m uavirl_edu "
                         "reproduce --out DIR`, or pass its path")
    try:
        data = json.loads(where.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError) as error:
        raise ValueError(f"path = '{where}' cannot be read ({error}): write it with "
                         "`python -m uavirl_edu reproduce`") from None
    _check_results(where, data)
    return data


_RESULTS_FIELDS = {"config": dict, "claims": list, "channels": dict}
"""The top-level fields of a results.json besides ``format``, and their JSON types."""
_JSON_NAMES = {dict: "object", list: "array", str: "string", int: "number", float: "number",
               bool: "boolean", type(None): "null"}


def _check_results(where: Path, data: object) -> None:
    """ValueError naming ``where`` unless ``data`` is a results.json document: an object of
    format ``"uavirl_edu.results"`` holding :data:`_RESULTS_FIELDS`."""
    expected = "expected a results.json written by `python -m uavirl_edu reproduce`"
    if not isinstance(data, dict):
        raise ValueError(f"path = '{where}' is invalid: {expected}, got a JSON "
                         f"{_JSON_NAMES.get(type(data), type(data).__name__)} instead of an "
                         "object")
    fmt = data.get("format")
    if not (isinstance(fmt, str) and fmt == "uavirl_edu.results"):
        shown = repr(fmt) if isinstance(fmt, (str, int, float, type(None))) else (
            f"a JSON {_JSON_NAMES.get(type(fmt), type(fmt).__name__)}")
        raise ValueError(f"path = '{where}' is invalid: {expected}, got format {shown:.80}")
    for name, kind in _RESULTS_FIELDS.items():
        if not isinstance(data.get(name), kind):
            got = ("it is missing" if name not in data else
                   f"it is a JSON {_JSON_NAMES.get(type(data[name]), 'value')}")
            raise ValueError(f"path = '{where}' is invalid: {expected}, whose field {name!r} "
                             f"is a JSON {_JSON_NAMES[kind]} ({got})")


def _config(data: dict[str, Any]) -> ExperimentConfig:
    raw = dict(data["config"])
    base = {k: tuple(v) if isinstance(v, list) else v for k, v in raw.pop("base_config").items()}
    budget = Budget(**raw.pop("budget"))
    fields = {k: tuple(v) if isinstance(v, list) else v for k, v in raw.items()}
    return ExperimentConfig(**fields, budget=budget, base_config=SimConfig(**base))


def replay_path(env: UAVEnv, cells: list[int], powers: list[int]) -> Trajectory:
    """Fly the path ``cells`` (power index ``powers[t]`` in ``cells[t]``; ``powers[0]`` is the
    reset value) again in ``env``, one action per hop, and return its trajectory with infos."""
    tables = env.tables
    actions = []
    for here, cell, power in zip(cells, cells[1:], powers[1:]):
        fits = np.flatnonzero((tables.next_cell[here] == cell)
                              & (tables.power_of_action == power))
        if fits.size == 0:
            raise ValueError(f"cells = {list(cells)!r} is invalid: no action leads from cell "
                             f"{here} to cell {cell} at power index {power}")
        actions.append(int(fits[0]))
    return rollout(env, ScriptedPolicy(actions), start_cell=int(cells[0]))


def _irl_record(entry: dict[str, Any], run: int) -> IRLRecord:
    def floats(key: str) -> np.ndarray:
        return np.array(entry[key][run], dtype=float)

    returns = tuple(np.array(r, dtype=float) for r in entry["first_seed_episode_returns_binned"]
                    ) if run == 0 else ()
    def per_scenario(key: str, dtype: type) -> dict[str, np.ndarray]:
        return {scenario: np.array(values[run], dtype=dtype)
                for scenario, values in entry[key].items()}

    return IRLRecord(hyper_distances=floats("hyper_distances"), regrets=floats("regrets"),
                     mean_regrets=floats("mean_regrets"), distances=floats("feature_distances"),
                     converged=bool(entry["converged"][run]),
                     returned_iteration=int(entry["returned_iteration"][run]),
                     stopping_iteration=int(entry["stopping_iteration"][run]),
                     closest_iteration=int(entry["closest_iteration"][run]),
                     weights=floats("weights"), mixture=floats("mixture"),
                     iteration_returns=per_scenario("iteration_returns", float),
                     iteration_arrivals=per_scenario("iteration_arrivals", bool),
                     episode_returns=returns, training={})


def experiment_from_results(data: dict[str, Any]) -> ExperimentResult:
    """An :class:`~uavirl_edu.evaluation.ExperimentResult` of the experiment in ``data``
    (:func:`load_results`), every path flown again (see the module docstring for what is
    left out)."""
    config = _config(data)
    setups: dict[str, ChannelSetup] = {}
    runs: dict[str, list[RunResult]] = {}
    for channel in config.channels:
        stored = data["channels"][channel]
        setup = setups[channel] = setup_channel(config, channel)
        starts = make_scenarios(setup.env.config, config.wind_cell)
        runs[channel] = []
        for k, seed in enumerate(config.seeds):
            episodes: dict[str, dict[str, Episode]] = {}
            for scenario in SCENARIOS:
                episodes[scenario] = {}
                for method in config.methods:
                    entry = stored["scenarios"][scenario][method]
                    cells, powers = entry["cells"][k], entry["power_indices"][k]
                    if cells[0] != starts[scenario].start_cell:
                        raise ValueError(f"data is invalid: {method} in {scenario} starts in "
                                         f"cell {cells[0]}, expected "
                                         f"{starts[scenario].start_cell}")
                    episodes[scenario][method] = episode_from_trajectory(
                        setup.env, replay_path(setup.env, cells, powers), setup.scoring)
            irl = {learner: _irl_record(stored["irl"][learner], k) for learner in config.learners}
            bc = BCRecord(float(stored["bc"]["accuracy"][k]), int(stored["bc"]["depth"][k]),
                          int(stored["bc"]["n_leaves"][k]))
            runs[channel].append(RunResult(seed, irl, bc, episodes, {}))
    return ExperimentResult(config, setups, runs, {})
