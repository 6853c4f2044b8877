"""Chapter 13's exercises: does the reward transfer? A recovered w flown with the exact
planner in a world of the student's choosing, scored against that world's own expert (the
return of eq. (14)), and the arrivals counted where that expert arrives."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ...evaluation.scoring import discounted_return
from ...evaluation.transfer_records import WorldRecord
from ...expert import OptimalExpert, default_expert_weights
from ...sim.config import SimConfig
from ...sim.env import UAVEnv
from ...sim.trajectories import rollout
from ...sim.world_families import unseen_worlds
from ..checker import Exercise, close, equal, register


def planned_gap(world: SimConfig, weights: Sequence[float], *, gamma: float = 0.99) -> float:
    """The optimality gap of the exact planner on ``weights`` in ``world``: the world
    expert's discounted return from the source (eq. (14), its default expert weights) minus
    the planner's flight's, both on the expert's weights."""
    env = UAVEnv(world)
    expert_weights = default_expert_weights(world)
    expert = OptimalExpert(gamma=gamma).fit(env, expert_weights)
    planner = OptimalExpert(gamma=gamma).fit(env, weights)
    return (discounted_return(env, rollout(env, expert), expert_weights, gamma)
            - discounted_return(env, rollout(env, planner), expert_weights, gamma))


def arrivals_where_expert_arrives(records: Sequence[WorldRecord], method: str
                                  ) -> tuple[int, int]:
    """(k, n): of the n flights of ``method`` in the worlds where the world's expert arrives,
    the k that arrive too."""
    flown = [f.arrived for record in records if record.of("expert")[0].arrived
             for f in record.of(method)]
    return int(sum(flown)), len(flown)


def _gap_cases(*, weights: Any) -> list[tuple[SimConfig, Any]]:
    w = np.asarray(weights, dtype=float)
    return [(unseen_worlds("ue_layouts", 2)[1], w), (unseen_worlds("endpoints", 1)[0], w),
            (SimConfig(destination_cell=12, hop_limit=5), w), (unseen_worlds("grid_7x7", 1)[0], w)]


register(Exercise(
    key="13-planned-gap",
    title="the optimality gap of a recovered w flown by the exact planner in a world of your "
          "choice",
    reference=lambda world, w, **_: planned_gap(world, w),
    cases=_gap_cases,
    inputs=("weights",),
    hidden_cases=lambda *, weights: [(unseen_worlds("grid_10x10", 1)[0],
                                      np.asarray(weights, dtype=float))],
    compare=close(rtol=1e-6, atol=1e-9),
    hint="build the world's environment, fit one exact expert on the world's own expert "
         "weights and one on w, fly both from the source, and score both flights with the "
         "expert's weights (eq. (14), discounted, the states reached); the gap is the "
         "expert's return minus the planner's, never below zero",
    reveals=("planned_gap",),
    minutes=15,
))
register(Exercise(
    key="13-arrivals",
    title="how often a method arrives where the new world's expert arrives",
    reference=lambda flown, method, **_: arrivals_where_expert_arrives(flown, method),
    cases=lambda *, records: [(records, "irl_planner"), (records, "bc"),
                              (records, "shortest_path"), (records, "expert")],
    inputs=("records",),
    hidden_cases=lambda *, records: [(records[:1], "maxent_planner"), (records, "random")],
    compare=equal(),
    hint="keep only the worlds whose expert flight arrived (record.of('expert')), then count, "
         "over every seed's flight of the method in those worlds, the flights that arrived; "
         "return the pair (arrived, flights)",
))
