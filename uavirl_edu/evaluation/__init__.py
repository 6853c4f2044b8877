"""Evaluation of section 4: scenarios, rollouts, per-step metrics and statistics over runs.

The paper compares five ways to fly (IRL + Q-learning, IRL + DQN, behavioural cloning, the
shortest path, a random policy) on two scenarios, each under the two UAV channels:

- **nominal** (section 4.5): the UAV starts in the source cell;
- **wind** (section 4.6): a gust pushes the UAV into cell 5 before it starts, a start state the
  expert never demonstrated.

Every method is trained and flown once per *run*; run ``k`` uses seed ``k`` for everything it
draws (the learners, the IRL loop, the demonstrations, the baselines' random powers). The
exact optimum (:class:`~uavirl_edu.expert.OptimalExpert`) is flown beside them as the
reference, and each method's *optimality gap* is the expert's discounted return minus the
method's, both scored with the expert's reward weights (``w_E . phi`` of eq. (12)).

Per-step curves have one column per step ``t = 1 .. hop_limit`` (the state after the t-th
action): throughput and interference are NaN once the episode is over (nothing is
transmitted); the distance keeps its final value (the UAV stays where it stopped).

The package holds one job a module: :mod:`.scoring` (scenarios, one episode scored,
statistics over runs), :mod:`.records` (the experiment's configuration and records),
:mod:`.training` (every method of a run trained), :mod:`.experiment` (the runs, the result)
and :mod:`.curves` (the learners' training curves over runs). The methods compared are
those of the registry (:mod:`uavirl_edu.evaluation.methods`).
"""

from __future__ import annotations

from typing import Any

from . import methods as registry
from .scoring import (Episode, METHOD_LABELS, SCENARIOS, STEP_METRICS, Scenario, Scoring, StepStats,
                      discounted_return, episode_from_trajectory, evaluate_policy, make_scenarios,
                      paper_cost_or_none, step_statistics)
from .records import BCRecord, ExperimentConfig, IRLRecord, RunResult
from .training import (ChannelSetup, TrainedMethods, channel_feature_gap, make_learner,
                       setup_channel, train_irl, train_maxent, train_methods, training_metrics)
from .experiment import ExperimentResult, run_experiment, run_once

_NAME_LISTS = {
    "METHODS": lambda: registry.names(experiment=True),
    "MAXENT_METHODS": lambda: registry.names(registry.MAXENT, experiment=True),
    "PAPER_METHODS": lambda: registry.names(optional=True),
    "IRL_LEARNERS": lambda: registry.names(registry.APPRENTICESHIP),
}
"""The method names by role, read from the registry (:mod:`uavirl_edu.evaluation.methods`) on every
access: ``METHODS`` (flown by default), ``MAXENT_METHODS``, ``PAPER_METHODS`` (the optional
paper settings) and ``IRL_LEARNERS`` (every apprenticeship learner)."""


def __getattr__(name: str) -> Any:
    if name in _NAME_LISTS:
        return _NAME_LISTS[name]()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__all__ = [
    "SCENARIOS",
    "METHODS",
    "MAXENT_METHODS",
    "PAPER_METHODS",
    "IRL_LEARNERS",
    "METHOD_LABELS",
    "make_learner",
    "STEP_METRICS",
    "Scenario",
    "make_scenarios",
    "Scoring",
    "discounted_return",
    "paper_cost_or_none",
    "Episode",
    "episode_from_trajectory",
    "evaluate_policy",
    "StepStats",
    "step_statistics",
    "ExperimentConfig",
    "IRLRecord",
    "BCRecord",
    "RunResult",
    "training_metrics",
    "ChannelSetup",
    "setup_channel",
    "channel_feature_gap",
    "TrainedMethods",
    "train_methods",
    "train_irl",
    "train_maxent",
    "run_once",
    "ExperimentResult",
    "run_experiment",
]
