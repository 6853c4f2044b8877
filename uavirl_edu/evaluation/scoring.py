"""Scoring of section 4: the scenarios, one episode flown and scored (its return on
the expert's weights, its cost of problem (10a)-(10i), its per-step metrics), and the
statistics over runs."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import methods as registry
from ..sim.config import SimConfig
from ..sim.env import UAVEnv
from ..expert import OptimalExpert, paper_cost
from ..sim.policies import Policy
from ..sim.trajectories import Trajectory, rollout
from ..sim.world import HexGrid

SCENARIOS = ("nominal", "wind")
"""The two scenarios of section 4: start in the source cell, or pushed by wind into cell 5."""

METHOD_LABELS = registry.LABELS
"""Every registered method's label, by name (:mod:`uavirl_edu.evaluation.methods`)."""

STEP_METRICS = ("throughput_bps", "interference_mw", "distance_to_destination")
"""The per-step quantities of Figs. 9-13, as named in the environment's ``info``."""

_HELD_METRICS = frozenset({"distance_to_destination"})


# -- scenarios ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class Scenario:
    """Where an evaluation episode starts."""

    name: str
    start_cell: int
    description: str


def make_scenarios(config: SimConfig, wind_cell: int = 5) -> dict[str, Scenario]:
    """The nominal and wind scenarios of ``config`` (section 4.5 and 4.6).

    ``wind_cell`` must be a neighbour of the source cell other than the destination (the gust
    moves the UAV by one cell).
    """
    grid = HexGrid(config.n_rows, config.n_cols, config.cell_radius_m)
    neighbours = sorted(int(c) for c in grid.neighbour_table[config.source_cell] if c >= 0
                        and c != config.destination_cell)
    if wind_cell not in neighbours:
        raise ValueError(f"wind_cell = {wind_cell!r} is invalid: expected a neighbour of the "
                         f"source cell {config.source_cell} other than the destination, one "
                         f"of {neighbours}")
    return {
        "nominal": Scenario("nominal", config.source_cell,
                            f"start in the source cell {config.source_cell}"),
        "wind": Scenario("wind", int(wind_cell),
                         f"a gust pushes the UAV from cell {config.source_cell} into cell "
                         f"{wind_cell} before its first step"),
    }


# -- one episode --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Scoring:
    """How an episode is scored against the expert.

    ``weights`` and ``gamma``: the expert's reward weights and discount, for its discounted
    return ``sum_t gamma^t w . phi(s_{t+1})`` (eq. (14)); ``alpha``, ``beta``, ``delta``: the
    weights of problem (10) (see :func:`~uavirl_edu.expert.paper_cost`).
    """

    weights: NDArray[np.float64]
    gamma: float
    alpha: float
    beta: float
    delta: float

    @classmethod
    def of(cls, expert: OptimalExpert, paper_expert: OptimalExpert) -> "Scoring":
        """The scoring of a fitted reward expert and a fitted problem-(10) expert."""
        return cls(np.asarray(expert.weights_, dtype=float), float(expert.gamma),
                   float(paper_expert.alpha), float(paper_expert.beta),
                   float(paper_expert.delta))


def discounted_return(env: UAVEnv, trajectory: Trajectory, weights: ArrayLike,
                      gamma: float) -> float:
    """``sum_t gamma^t w . phi(s_{t+1})`` (eq. (14)) of a trajectory, from the exact float64
    feature table (the observations are float32)."""
    cells, hops, powers = _states(trajectory)
    phi = env.features.values[cells[1:], hops[1:], powers[1:]]
    rewards = phi @ np.asarray(weights, dtype=float)
    return float(np.sum(gamma ** np.arange(rewards.size) * rewards))


def _states(trajectory: Trajectory) -> tuple[NDArray[np.int64], ...]:
    infos = trajectory.infos
    if not infos:
        raise ValueError("expected a trajectory with infos (from rollout), got none")
    return tuple(np.array([int(info[key]) for info in infos])
                 for key in ("cell", "hops", "power_index"))


def paper_cost_or_none(env: UAVEnv, cells: Sequence[int], powers: Sequence[int],
                       scoring: Scoring) -> float | None:
    """Cost of problem (10) of a flown path, or None when the path is not feasible for (10):
    it must end at the destination, visit no cell twice and meet the throughput threshold
    (10d) in every cell it transmits from. ``powers[t]`` is the power used in ``cells[t]``
    (``powers[0]``, the start, is not a transmission)."""
    meets = env.world.tables.meets_threshold
    feasible = (cells[-1] == env.config.destination_cell and len(set(cells)) == len(cells)
                and all(meets[c, p] for c, p in zip(cells[1:], powers[1:])))
    if not feasible:
        return None
    return paper_cost(env, cells, powers[1:], alpha=scoring.alpha, beta=scoring.beta,
                      delta=scoring.delta)


@dataclass(frozen=True)
class Episode:
    """What one method did in one scenario of one run.

    ``cells`` and ``powers`` list the T+1 states (the power of the start state is the reset
    value 0); ``steps[metric]`` has ``hop_limit`` entries, one per step (see the module
    docstring); ``arrival_step`` is the step at which the destination was reached (None:
    never); ``expert_return`` is the discounted return under the expert's weights and
    ``paper_cost`` the cost of problem (10) (None when infeasible).
    """

    cells: tuple[int, ...]
    powers: tuple[int, ...]
    steps: dict[str, NDArray[np.float64]] = field(compare=False)
    arrival_step: int | None
    expert_return: float
    paper_cost: float | None

    @property
    def reached(self) -> bool:
        return self.arrival_step is not None


def episode_from_trajectory(env: UAVEnv, trajectory: Trajectory, scoring: Scoring) -> Episode:
    """Per-step metrics, arrival step and both scores of one rollout."""
    hop_limit = env.config.hop_limit
    if len(trajectory) > hop_limit:
        raise ValueError(f"expected a trajectory of at most hop_limit = {hop_limit} steps, got "
                         f"{len(trajectory)}")
    steps = {}
    for metric in STEP_METRICS:
        values = trajectory.metric(metric)[1:]
        padded = np.full(hop_limit, np.nan)
        padded[:values.size] = values
        if metric in _HELD_METRICS and values.size:
            padded[values.size:] = values[-1]
        steps[metric] = padded
    cells, _, powers = (tuple(a.tolist()) for a in _states(trajectory))
    arrival = len(trajectory) if trajectory.terminal else None
    return Episode(cells, powers, steps, arrival,
                   discounted_return(env, trajectory, scoring.weights, scoring.gamma),
                   paper_cost_or_none(env, cells, powers, scoring))


def evaluate_policy(env: UAVEnv, policy: Policy, scenario: Scenario, scoring: Scoring,
                    seed: int | None = None) -> Episode:
    """Fly ``policy`` once in ``scenario`` and measure it (see :class:`Episode`)."""
    trajectory = rollout(env, policy, start_cell=scenario.start_cell, seed=seed)
    return episode_from_trajectory(env, trajectory, scoring)


# -- statistics over runs -----------------------------------------------------------------------
@dataclass(frozen=True)
class StepStats:
    """Mean and population standard deviation (ddof = 0) over runs, per column, ignoring NaN;
    ``count`` is the number of runs that contributed (NaN mean and std where it is 0)."""

    mean: NDArray[np.float64]
    std: NDArray[np.float64]
    count: NDArray[np.int64]

    def to_dict(self) -> dict[str, list]:
        return {"mean": self.mean.tolist(), "std": self.std.tolist(),
                "count": self.count.tolist()}


def step_statistics(values: ArrayLike) -> StepStats:
    """:class:`StepStats` of a ``(n_runs, n_columns)`` array (a 1-D array is one column)."""
    data = np.asarray(values, dtype=float)
    if data.ndim == 1:
        data = data[:, None]
    if data.ndim != 2 or data.shape[0] == 0:
        raise ValueError(f"values of shape {data.shape} are invalid: expected a non-empty "
                         "(n_runs, n_columns) array")
    present = ~np.isnan(data)
    count = present.sum(axis=0)
    total = np.where(present, data, 0.0).sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(count > 0, total / np.maximum(count, 1), np.nan)
        spread = np.where(present, (data - mean) ** 2, 0.0).sum(axis=0)
        std = np.where(count > 0, np.sqrt(spread / np.maximum(count, 1)), np.nan)
    return StepStats(mean, std, count.astype(np.int64))


