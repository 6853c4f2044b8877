"""The experiment of section 4: every method trained and flown once per run, in both channels
(:func:`run_experiment`), and its records."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from . import methods as registry
from ..sim.policies import Policy
from .scoring import (SCENARIOS, STEP_METRICS, Episode, StepStats, evaluate_policy, make_scenarios,
                      step_statistics)

from .records import BCRecord, ExperimentConfig, IRLRecord, RunResult
from .training import (ChannelSetup, TrainedMethods, _irl_record, compare_mu_forms, setup_channel,
                       train_methods)

def run_once(setup: ChannelSetup, trained: TrainedMethods, config: ExperimentConfig,
             seed: int) -> RunResult:
    """Fly every method of one run in both scenarios of ``setup``'s channel.

    The exact expert is the channel's; the baselines (the shortest path, random) are built
    with ``seed``, which draws their powers; the training-phase metrics of the IRL learners
    are measured with the channel's radio tables.
    """
    env = setup.env
    policies: dict[str, Policy] = {}
    for name in config.methods:
        method = registry.get(name)
        policies[name] = (setup.expert if method.family == registry.REFERENCE
                          else trained.irl[name].policy_
                          if method.family == registry.APPRENTICESHIP
                          else trained.maxent[name] if method.family == registry.MAXENT
                          else trained.bc if method.family == registry.CLONING
                          else method.build(env, seed))
    scenarios = make_scenarios(env.config, config.wind_cell)
    episodes = {name: {method: evaluate_policy(env, policies[method], scenario,
                                               setup.scoring, seed=seed)
                       for method in config.methods}
                for name, scenario in scenarios.items()}
    records = {name: _irl_record(env, irl, scenarios, setup.scoring)
               for name, irl in trained.irl.items()}
    bc = BCRecord(float(trained.bc.accuracy_), int(trained.bc.depth_),
                  int(trained.bc.n_leaves_))
    return RunResult(seed, records, bc, episodes, policies)


@dataclass
class ExperimentResult:
    """All runs of :func:`run_experiment`, with the statistics of section 4.

    ``runs[channel]`` lists the :class:`RunResult` of every seed; ``setups[channel]`` the
    shared :class:`ChannelSetup`; ``seconds`` the wall-clock time per phase (not results).
    """

    config: ExperimentConfig
    setups: dict[str, ChannelSetup]
    runs: dict[str, list[RunResult]]
    seconds: dict[str, float] = field(default_factory=dict)
    mu_forms: dict[str, dict[str, list[IRLRecord]]] = field(default_factory=dict)
    """``mu_forms[channel][form]``: the exact planner's Algorithm 1 under each reading of
    eq. (15) (:func:`~uavirl_edu.evaluation.training.compare_mu_forms`)."""

    def episodes(self, channel: str, scenario: str, method: str) -> list[Episode]:
        """The episode of ``method`` in ``scenario`` of every run of ``channel``."""
        self._check(channel, scenario, method)
        return [run.episodes[scenario][method] for run in self.runs[channel]]

    def step_stats(self, channel: str, scenario: str, method: str, metric: str) -> StepStats:
        """Mean and std over runs of one per-step metric (Figs. 10, 11 and 13)."""
        if metric not in STEP_METRICS:
            raise ValueError(f"metric = {metric!r} is invalid: expected one of "
                             f"{list(STEP_METRICS)}")
        return step_statistics([e.steps[metric] for e in self.episodes(channel, scenario,
                                                                       method)])

    def arrival_steps(self, channel: str, scenario: str, method: str) -> list[int | None]:
        return [e.arrival_step for e in self.episodes(channel, scenario, method)]

    def optimality_gaps(self, channel: str, scenario: str, method: str) -> NDArray[np.float64]:
        """Per run: the expert's discounted return minus the method's (both scored with the
        expert's weights); 0 for the expert, >= 0 for every method."""
        optimum = self.episodes(channel, scenario, "expert")
        return np.array([o.expert_return - e.expert_return
                         for o, e in zip(optimum, self.episodes(channel, scenario, method))])

    def return_rule_outcomes(self, channel: str, scenario: str, learner: str, rule: str
                             ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Per run, for the policy that return rule ``rule`` (one of
        :data:`~uavirl_edu.irl.apprenticeship.RETURN_POLICIES`) picks from apprenticeship learner
        ``learner``'s Algorithm 1 flown in ``scenario``: its optimality gap (the expert's
        discounted return minus its own, on the expert's weights) and its arrival (1.0 / 0.0;
        for the mixture both are expectations over its draw of one member)."""
        return self._rule_outcomes(channel, scenario, self.irl_records(channel, learner), rule)

    def mu_form_outcomes(self, channel: str, scenario: str, form: str
                         ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """As :meth:`return_rule_outcomes`, for the exact planner's Algorithm 1 under the
        reading ``form`` of eq. (15) (:attr:`mu_forms`), under Algorithm 1's return rule."""
        if form not in self.mu_forms.get(channel, {}):
            raise ValueError(f"form = {form!r} is invalid: expected one of "
                             f"{list(self.mu_forms.get(channel, {}))} (channel {channel!r})")
        return self._rule_outcomes(channel, scenario, self.mu_forms[channel][form],
                                   "stopping")

    def _rule_outcomes(self, channel: str, scenario: str, records: list[IRLRecord],
                       rule: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        from ..irl.apprenticeship import RETURN_POLICIES

        if rule not in RETURN_POLICIES:
            raise ValueError(f"rule = {rule!r} is invalid: expected one of "
                             f"{list(RETURN_POLICIES)}")
        optimum = self.episodes(channel, scenario, "expert")
        outcomes = [record.rule_outcome(rule, scenario) for record in records]
        return (np.array([o.expert_return - value for o, (value, _) in zip(optimum, outcomes)]),
                np.array([arrived for _, arrived in outcomes]))

    def paper_cost_gaps(self, channel: str, scenario: str, method: str) -> NDArray[np.float64]:
        """Per run: the method's cost of problem (10) minus the exact optimum of (10) from the
        same start; NaN when the method's path is infeasible for (10)."""
        start = make_scenarios(self.config.base_config, self.config.wind_cell)[scenario]
        optimum = self.setups[channel].paper_expert.plan(start.start_cell).value
        return np.array([np.nan if e.paper_cost is None else e.paper_cost - optimum
                         for e in self.episodes(channel, scenario, method)])

    def irl_records(self, channel: str, learner: str) -> list[IRLRecord]:
        if learner not in self.config.learners:
            raise ValueError(f"learner = {learner!r} is invalid: expected one of "
                             f"{list(self.config.learners)}")
        self._check(channel, SCENARIOS[0], learner)
        return [run.irl[learner] for run in self.runs[channel]]

    def bc_records(self, channel: str) -> list[BCRecord]:
        self._check(channel, SCENARIOS[0], "bc")
        return [run.bc for run in self.runs[channel]]

    def _check(self, channel: str, scenario: str, method: str) -> None:
        if channel not in self.runs:
            raise ValueError(f"channel = {channel!r} is invalid: expected one of "
                             f"{list(self.runs)}")
        if scenario not in SCENARIOS:
            raise ValueError(f"scenario = {scenario!r} is invalid: expected one of "
                             f"{list(SCENARIOS)}")
        if method not in self.config.methods:
            raise ValueError(f"method = {method!r} is invalid: expected one of "
                             f"{list(self.config.methods)}")


def run_experiment(config: ExperimentConfig | None = None, *, progress: bool = True
                   ) -> ExperimentResult:
    """Section 4 end to end: train every method on every run's seed (each IRL learner's runs
    as one batch) and fly it in both scenarios of every channel. tqdm shows the channels
    trained and the runs flown.

    With ``config.train_per_channel`` every channel trains its own learners; otherwise they
    are trained once in the first channel and flown in every channel (see
    :class:`ExperimentConfig`).
    """
    from tqdm.auto import tqdm

    config = config if config is not None else ExperimentConfig()
    setups = {channel: setup_channel(config, channel) for channel in config.channels}
    runs: dict[str, list[RunResult]] = {channel: [] for channel in config.channels}
    seconds: dict[str, float] = {}
    trained: list[TrainedMethods] = []
    for channel, setup in setups.items():
        if not trained or config.train_per_channel:
            trained = train_methods(setup, config, config.seeds, progress=progress)
            for run in trained:
                for name, value in run.seconds.items():
                    seconds[f"{name}_s"] = seconds.get(f"{name}_s", 0.0) + value
        for seed, methods in tqdm(list(zip(config.seeds, trained)), unit="run",
                                  desc=f"flying, {channel} channel", disable=not progress):
            runs[channel].append(run_once(setup, methods, config, seed))
    mu_forms = {}  # the experiment's own exact-planner runs are the comparison's config.mu_form
    for channel, setup in setups.items():
        known = ({config.mu_form: [run.irl["irl_planner"] for run in runs[channel]]}
                 if "irl_planner" in config.learners else None)
        mu_forms[channel] = compare_mu_forms(setup, config, config.seeds, known)
    return ExperimentResult(config, setups, runs, seconds, mu_forms)

