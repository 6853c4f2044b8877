"""The experiment's configuration and what one run records (section 4): the IRL runs, the
behavioural-cloning tree, the flown episodes."""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._internal.checks import is_integer
from .._internal.workers import check_scheduler
from ..sim.config import CHANNELS, SimConfig
from ..sim.policies import Policy
from . import methods as registry
from .budgets import Budget
from .scoring import Episode, make_scenarios

# -- the experiment -----------------------------------------------------------------------------
@dataclass(frozen=True)
class ExperimentConfig:
    """Budgets and seeds of the section-4 experiment (run ``k`` uses seed ``first_seed + k``).

    ``budget`` (a :class:`~uavirl_edu.evaluation.budgets.Budget`) is how much every learner
    trains: the training episodes of every policy learner inside the IRL loop (the paper's
    Table 2: 1e4 epochs), the most iterations of Algorithm 1, and the expert demonstrations
    behavioural cloning learns from.

    ``mu_form``: the reading of eq. (15) Algorithm 1 matches (``"paper"``, as printed, or
    ``"reached"``, the authors' code's;
    :func:`~uavirl_edu.irl.apprenticeship.feature_expectation`); the
    experiment also runs Algorithm 1 with the exact planner under both forms to compare them.

    ``train_per_channel``: True trains the learners of every run once per channel; False
    trains them once per run in the first channel and flies the same policies in every
    channel. On the default map both give the same policies up to float noise: the channel
    changes the normalised features by about 1e-8, below float32 resolution, so the
    observations are bit-identical (see :func:`channel_feature_gap`).

    ``n_jobs``: the batches each learner's runs are trained in, each a task of its own;
    ``scheduler``: None runs the tasks in ``n_jobs`` processes of this machine, a Dask
    scheduler's address (``tcp://HOST:PORT``) on that cluster's workers.
    """

    n_runs: int = 25
    first_seed: int = 0
    channels: tuple[str, ...] = CHANNELS
    wind_cell: int = 5
    gamma: float = 0.99
    mu_form: str = "paper"
    irl_epsilon: float = 0.1
    budget: Budget = field(default_factory=Budget)
    train_per_channel: bool = True
    paper_methods: tuple[str, ...] = ()
    n_jobs: int = 1
    scheduler: str | None = None
    base_config: SimConfig = field(default_factory=SimConfig)

    def __post_init__(self) -> None:
        paper, optional = tuple(self.paper_methods), registry.names(optional=True)
        if any(m not in optional for m in paper) or len(set(paper)) != len(paper):
            raise ValueError(f"ExperimentConfig.paper_methods = {self.paper_methods!r} is "
                             f"invalid: expected distinct names from {list(optional)}")
        object.__setattr__(self, "paper_methods", paper)
        if not is_integer(self.n_jobs) \
                or self.n_jobs < 1:
            raise ValueError(f"ExperimentConfig.n_jobs = {self.n_jobs!r} is invalid: expected "
                             "a positive integer (processes training the learners)")
        check_scheduler(self.scheduler)
        if not is_integer(self.n_runs) or self.n_runs < 1:
            raise ValueError(f"ExperimentConfig.n_runs = {self.n_runs!r} is invalid: expected a "
                             "positive integer")
        if not isinstance(self.budget, Budget):
            raise ValueError(f"ExperimentConfig.budget = {self.budget!r} is invalid: expected a "
                             "Budget")
        if not is_integer(self.first_seed) or self.first_seed < 0:
            raise ValueError(f"ExperimentConfig.first_seed = {self.first_seed!r} is invalid: "
                             "expected an integer >= 0")
        channels = tuple(self.channels)
        if not channels or any(c not in CHANNELS for c in channels) or len(set(channels)) != len(
                channels):
            raise ValueError(f"ExperimentConfig.channels = {self.channels!r} is invalid: "
                             f"expected distinct names from {list(CHANNELS)}")
        object.__setattr__(self, "channels", channels)
        if not 0.0 < self.gamma <= 1.0:
            raise ValueError(f"ExperimentConfig.gamma = {self.gamma!r} is invalid: expected a "
                             "number in (0, 1]")
        if self.mu_form not in ("paper", "reached"):
            raise ValueError(f"ExperimentConfig.mu_form = {self.mu_form!r} is invalid: "
                             "expected 'paper' or 'reached'")
        if not self.irl_epsilon > 0.0:
            raise ValueError(f"ExperimentConfig.irl_epsilon = {self.irl_epsilon!r} is invalid: "
                             "expected a number > 0")
        if not isinstance(self.train_per_channel, bool):
            raise ValueError(f"ExperimentConfig.train_per_channel = {self.train_per_channel!r} "
                             "is invalid: expected True or False")
        make_scenarios(self.base_config, self.wind_cell)  # validates wind_cell

    @property
    def seeds(self) -> list[int]:
        return list(range(self.first_seed, self.first_seed + self.n_runs))

    @property
    def learners(self) -> tuple[str, ...]:
        """The apprenticeship learners this experiment trains: the registered ones flown by
        default, then the paper settings asked for."""
        return (*registry.names(registry.APPRENTICESHIP, experiment=True), *self.paper_methods)

    @property
    def methods(self) -> tuple[str, ...]:
        """Every method this experiment flies: the registered methods flown by default
        (:func:`uavirl_edu.evaluation.methods.names`), then the paper settings asked for."""
        return (*registry.names(experiment=True), *self.paper_methods)

    def replace(self, **changes: Any) -> "ExperimentConfig":
        """A copy with ``changes``: fields of the config, or of its budget."""
        budget = {name: changes.pop(name) for name in list(changes) if name in _BUDGET_FIELDS}
        if budget:
            changes["budget"] = changes.get("budget", self.budget).replace(**budget)
        return replace(self, **changes)


_BUDGET_FIELDS = frozenset(f.name for f in fields(Budget))


@dataclass(frozen=True)
class IRLRecord:
    """One run of apprenticeship learning (Algorithm 1) with one policy learner.

    ``hyper_distances[i]`` is D of iteration i + 1 (Fig. 6), ``episode_returns[i]`` its
    learner's accumulated reward per training episode (Figs. 7 and 8). ``regrets[i]`` is the
    normalised regret of that iteration's learner on its own reward w_i from the source, and
    ``mean_regrets[i]`` averaged over every start cell (:mod:`uavirl_edu.regret`; above 1
    is worse than flying at random). ``training``
    holds per-episode metrics of the training of the returned policy (Fig. 9): the mean
    throughput and interference over the episode's steps and the hop distance where it ended.

    The three policies Algorithm 1 can return
    (:data:`~uavirl_edu.irl.apprenticeship.RETURN_POLICIES`), as
    0-based iteration indices: ``stopping_iteration`` (the paper's), ``closest_iteration``
    (closest to mu_E in L2) and ``returned_iteration`` (the one the experiment flew), with
    Abbeel and Ng's ``mixture`` coefficients over the iterations.
    ``iteration_returns[scenario][i]`` is the discounted return, on the expert's weights, of
    iteration i's policy flown in that scenario and ``iteration_arrivals[scenario][i]``
    whether it reached the destination; they score every rule (the mixture by expectation).
    """

    hyper_distances: NDArray[np.float64]
    regrets: NDArray[np.float64]
    mean_regrets: NDArray[np.float64]
    distances: NDArray[np.float64]
    converged: bool
    returned_iteration: int
    stopping_iteration: int
    closest_iteration: int
    weights: NDArray[np.float64]
    mixture: NDArray[np.float64] = field(repr=False)
    iteration_returns: dict[str, NDArray[np.float64]] = field(repr=False)
    iteration_arrivals: dict[str, NDArray[np.bool_]] = field(repr=False)
    episode_returns: tuple[NDArray[np.float64], ...] = field(repr=False)
    training: dict[str, NDArray[np.float64]] = field(repr=False)

    def rule_iteration(self, rule: str) -> int:
        """The 0-based iteration that ``rule`` ("stopping" or "closest") returns."""
        if rule not in ("stopping", "closest"):
            raise ValueError(f"rule = {rule!r} is invalid: expected 'stopping' or 'closest' "
                             "(the mixture has no single iteration)")
        return self.stopping_iteration if rule == "stopping" else self.closest_iteration

    def rule_outcome(self, rule: str, scenario: str) -> tuple[float, float]:
        """``(return, arrival)`` of the policy ``rule`` returns, flown in ``scenario``: the
        return on the expert's weights and 1.0 / 0.0 for arriving; for ``"mixture"`` both are
        expectations over its draw of one member."""
        if scenario not in self.iteration_returns:
            raise ValueError(f"scenario = {scenario!r} is invalid: expected one of "
                             f"{list(self.iteration_returns)}")
        returns = self.iteration_returns[scenario]
        arrivals = self.iteration_arrivals[scenario].astype(float)
        if rule == "mixture":
            return float(self.mixture @ returns), float(self.mixture @ arrivals)
        i = self.rule_iteration(rule)
        return float(returns[i]), float(arrivals[i])

    @property
    def n_iterations(self) -> int:
        return int(self.hyper_distances.size)

    @property
    def final_hyper_distance(self) -> float:
        """D of the last iteration run (below epsilon_IRL when the loop stopped on it)."""
        return float(self.hyper_distances[-1])


@dataclass(frozen=True)
class BCRecord:
    """The fitted decision tree of behavioural cloning (section 3.5)."""

    accuracy: float
    depth: int
    n_leaves: int


@dataclass(frozen=True)
class RunResult:
    """Everything one run (one seed, one channel) trained and measured.

    ``episodes[scenario][method]``; ``policies[method]`` are the trained objects (kept for
    notebooks, not compared or serialised).
    """

    seed: int
    irl: dict[str, IRLRecord]
    bc: BCRecord
    episodes: dict[str, dict[str, Episode]]
    policies: dict[str, Policy] = field(default_factory=dict, compare=False, repr=False)


