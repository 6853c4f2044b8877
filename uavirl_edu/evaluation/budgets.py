"""Every training budget of the package as one type: the experiment ``reproduce`` runs
(section 4), the simulator app's and the IRL controls'.

A :class:`Budget` holds how much each learner trains; a registered method reads the field of
its learner (:meth:`~uavirl_edu.evaluation.methods.Method.episodes`). The paper's budget
(Table 2) is 1e4 training episodes per IRL iteration and at most 10 iterations; the fast
budgets (:func:`uavirl_edu.fast_mode`) keep every step and shrink every number.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, fields, replace
from typing import TYPE_CHECKING, Any

from .._internal.checks import is_integer
from .._internal.fast import fast_mode

if TYPE_CHECKING:
    from . import ExperimentConfig

__all__ = ["Budget", "dqn_panel_episodes", "reproduce_config"]


@dataclass(frozen=True, kw_only=True)
class Budget:
    """How much each learner trains (the defaults: the paper's Table 2 and section 4.2).

    ``qlearning_episodes``: training episodes per fit of Q-learning with linear function
    approximation (Algorithm 2); ``dqn_episodes``: of the DQN (Algorithm 3), per iteration of
    Algorithm 1; ``irl_max_iter``: most iterations of Algorithm 1 (it stops once
    D < epsilon_IRL); ``maxent_iterations``: gradient steps of maximum causal entropy IRL;
    ``bc_demonstrations``: expert trajectories behavioural cloning (section 3.5) is fitted on,
    flown with wind probability ``bc_wind`` (for coverage of off-path states).
    """

    qlearning_episodes: int = 10_000
    dqn_episodes: int = 10_000
    irl_max_iter: int = 10
    maxent_iterations: int = 600
    bc_demonstrations: int = 200
    bc_wind: float = 0.2

    def __post_init__(self) -> None:
        for item in fields(self):  # the counts: every field whose default is an integer
            value = getattr(self, item.name)
            if is_integer(item.default) and (not is_integer(value) or value < 1):
                raise ValueError(f"Budget.{item.name} = {value!r} is invalid: "
                                 "expected a positive integer")
        if not 0.0 <= self.bc_wind <= 1.0:
            raise ValueError(f"Budget.bc_wind = {self.bc_wind!r} is invalid: "
                             "expected a probability in [0, 1]")

    @classmethod
    def app(cls, fast: bool | None = None) -> "Budget":
        """The simulator app's budget (small: it is an app); ``fast`` (default:
        :func:`uavirl_edu.fast_mode`) shrinks it."""
        if fast_mode() if fast is None else fast:
            return cls(qlearning_episodes=1_000, dqn_episodes=100, irl_max_iter=2,
                       bc_demonstrations=15, bc_wind=0.3)
        return cls(dqn_episodes=1_000, irl_max_iter=5, bc_demonstrations=60, bc_wind=0.3)

    @classmethod
    def irl_controls(cls, fast: bool | None = None) -> "Budget":
        """The IRL controls' budget (chapter 04), or a small one when ``fast`` (default:
        :func:`uavirl_edu.fast_mode`)."""
        if fast_mode() if fast is None else fast:
            return cls(qlearning_episodes=300, dqn_episodes=30, irl_max_iter=3)
        return cls(dqn_episodes=1_000)

    def replace(self, **changes: Any) -> "Budget":
        return replace(self, **changes)


def dqn_panel_episodes(fast: bool | None = None) -> int:
    """The DQN panel's training episodes (chapter 06): 500, or 100 when ``fast`` (default:
    :func:`~uavirl_edu.fast_mode`)."""
    return 100 if (fast_mode() if fast is None else fast) else 500


def reproduce_config(fast: bool = False, n_runs: int | None = None, *, paper_dqn: bool = True,
                     **budget: Any) -> ExperimentConfig:
    """The experiment ``reproduce`` runs.

    Full: the paper's budget, 25 runs (seeds 0..24) on both channels, Q-learning and the DQN
    at Table 2's 1e4 training episodes per IRL iteration, at most 10 IRL iterations with
    epsilon_IRL = 0.1 (section 4.2). Beside the package's two learners it trains the
    paper's own learners as written: Algorithm 2 with Table 2's values
    (``"irl_qlearning_paper"``) and, unless ``paper_dqn=False``, Algorithm 3 with Table 2's
    values (``"irl_dqn_paper"``), which takes a gradient step per move.
    The learners of a run are trained once, in the probabilistic channel, and flown in both
    channels: on the default map the two channels' float32 observations are identical, so
    training again in the LoS channel would repeat the same computation (pass
    ``train_per_channel=True`` to do it anyway). Learners train on up to two processes.
    ``fast``: 3 runs and tiny budgets, for tests and notebooks (every step still runs).
    ``budget`` overrides any field of :class:`~uavirl_edu.evaluation.ExperimentConfig` or of
    its :class:`Budget` (e.g. ``dqn_episodes=1_000``).
    """
    from . import ExperimentConfig  # the experiment's modules: only when asked for

    jobs = min(2, os.cpu_count() or 1)
    paper = ("irl_qlearning_paper", "irl_dqn_paper") if paper_dqn else ("irl_qlearning_paper",)
    if fast:
        config = ExperimentConfig(n_runs=3, budget=Budget(
            qlearning_episodes=300, dqn_episodes=100, irl_max_iter=3, maxent_iterations=100,
            bc_demonstrations=40), train_per_channel=False, paper_methods=paper, n_jobs=jobs)
    else:
        config = ExperimentConfig(n_runs=25, budget=Budget(), irl_epsilon=0.1,
                                  train_per_channel=False, paper_methods=paper, n_jobs=jobs)
    if n_runs is not None:
        budget["n_runs"] = n_runs
    return config.replace(**budget)
