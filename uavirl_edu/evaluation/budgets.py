"""Every training budget of the package in one place: the experiment ``reproduce`` runs
(section 4), the simulator app's, the IRL controls' and the DQN panel's.

The section-4 experiment's own budget fields live in its
:class:`~uavirl_edu.evaluation.ExperimentConfig`; :func:`reproduce_config` sets them. Each
budget answers ``episodes(key)`` for the budget keys of the registry of methods
(:data:`uavirl_edu.evaluation.methods.BUDGET_KEYS`), so a registered learner trains with the episodes of
its key wherever it runs. The paper's budget (Table 2) is 1e4 training episodes per IRL
iteration and at most 10 iterations; the fast budgets (:func:`uavirl_edu.fast_mode`) keep
every step and shrink every number.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING, Any

from .._internal.checks import is_integer
from .._internal.fast import fast_mode
from .methods import episodes_of

if TYPE_CHECKING:
    from . import ExperimentConfig

__all__ = ["EpisodeBudget", "TrainingBudget", "IRLBudget", "dqn_panel_episodes",
           "reproduce_config"]


@dataclass(frozen=True, kw_only=True)
class EpisodeBudget:
    """Training episodes per fit of each learner kind: ``qlearning_episodes`` (Q-learning
    with linear function approximation, Algorithm 2) and ``dqn_episodes`` (Algorithm 3)."""

    qlearning_episodes: int = 10_000
    dqn_episodes: int = 1_000

    def __post_init__(self) -> None:
        for item in fields(self):  # the counts: every field whose default is an integer
            value = getattr(self, item.name)
            if is_integer(item.default) and (not is_integer(value) or value < 1):
                raise ValueError(f"{type(self).__name__}.{item.name} = {value!r} is invalid: "
                                 "expected a positive integer")

    def episodes(self, key: str) -> int:
        """Training episodes per fit of the learners of budget ``key`` (one of
        :data:`~uavirl_edu.evaluation.methods.BUDGET_KEYS`)."""
        return episodes_of(self, key, {"qlearning": "qlearning_episodes",
                                       "dqn": "dqn_episodes"})


@dataclass(frozen=True, kw_only=True)
class TrainingBudget(EpisodeBudget):
    """How much training a learned policy of the simulator app gets when first selected
    (small: it is an app).

    ``demonstrations``/``demo_wind``: expert trajectories behavioural cloning is fitted on
    (with wind for coverage of off-path states); ``qlearning_episodes``/``dqn_episodes``:
    training episodes of each learner per apprenticeship-learning iteration (the paper: 1e4);
    ``irl_iterations``: most iterations of Algorithm 1 (the paper: 10; it stops once D < 0.1);
    ``maxent_iterations``: gradient steps of maximum causal entropy IRL.
    """

    demonstrations: int = 60
    demo_wind: float = 0.3
    irl_iterations: int = 5
    maxent_iterations: int = 600

    def __post_init__(self) -> None:
        super().__post_init__()
        if not 0.0 <= self.demo_wind <= 1.0:
            raise ValueError(f"TrainingBudget.demo_wind = {self.demo_wind!r} is invalid: "
                             "expected a probability in [0, 1]")

    @classmethod
    def default(cls, fast: bool | None = None) -> "TrainingBudget":
        """The app's budget; ``fast`` (default: :func:`uavirl_edu.fast_mode`) shrinks it."""
        if fast_mode() if fast is None else fast:
            return cls(demonstrations=15, qlearning_episodes=1_000, dqn_episodes=100,
                       irl_iterations=2)
        return cls()


@dataclass(frozen=True, kw_only=True)
class IRLBudget(EpisodeBudget):
    """Training budget of each learner per iteration of the IRL controls, and the most
    iterations (the paper: 1e4 episodes, 10 iterations)."""

    max_iter: int = 10

    @classmethod
    def default(cls, fast: bool | None = None) -> "IRLBudget":
        """The chapter's budget, or a small one when ``fast`` (default: :func:`fast_mode`)."""
        if fast_mode() if fast is None else fast:
            return cls(qlearning_episodes=300, dqn_episodes=30, max_iter=3)
        return cls()


def dqn_panel_episodes(fast: bool | None = None) -> int:
    """The DQN panel's training episodes (chapter 06): 500, or 100 when ``fast`` (default:
    :func:`~uavirl_edu.fast_mode`)."""
    return 100 if (fast_mode() if fast is None else fast) else 500


def reproduce_config(fast: bool = False, n_runs: int | None = None, *, paper_dqn: bool = False,
                     **budget: Any) -> ExperimentConfig:
    """The experiment ``reproduce`` runs.

    Full: the paper's budget, 25 runs (seeds 0..24) on both channels, Q-learning and the DQN
    at Table 2's 1e4 training episodes per IRL iteration, at most 10 IRL iterations with
    epsilon_IRL = 0.1 (section 4.2). Beside the package's two learners it trains the
    paper's own Q-learning setting (Algorithm 2 with Table 2's values,
    ``"irl_qlearning_paper"``); ``paper_dqn=True`` adds the paper's Algorithm 3 with Table 2's
    values (``"irl_dqn_paper"``), which takes far longer than every other method together.
    The learners of a run are trained once, in the probabilistic channel, and flown in both
    channels: on the default map the two channels' float32 observations are identical, so
    training again in the LoS channel would repeat the same computation (pass
    ``train_per_channel=True`` to do it anyway). Learners train on up to two processes.
    ``fast``: 3 runs and tiny budgets, for tests and notebooks (every step still runs).
    ``budget`` overrides any field of :class:`~uavirl_edu.evaluation.ExperimentConfig`
    (e.g. ``dqn_episodes=1_000``).
    """
    from . import ExperimentConfig  # the experiment's modules: only when asked for

    jobs = min(2, os.cpu_count() or 1)
    paper = ("irl_qlearning_paper", "irl_dqn_paper") if paper_dqn else ("irl_qlearning_paper",)
    if fast:
        config = ExperimentConfig(n_runs=3, qlfa_episodes=300, dqn_episodes=100,
                                  irl_max_iter=3, maxent_iterations=100, n_bc_demos=40,
                                  train_per_channel=False,
                                  paper_methods=paper, n_jobs=jobs)
    else:
        config = ExperimentConfig(n_runs=25, qlfa_episodes=10_000, dqn_episodes=10_000,
                                  irl_max_iter=10, irl_epsilon=0.1, train_per_channel=False,
                                  paper_methods=paper, n_jobs=jobs)
    if n_runs is not None:
        budget["n_runs"] = n_runs
    return config.replace(**budget)
