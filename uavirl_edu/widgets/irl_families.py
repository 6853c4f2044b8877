"""Two IRL families on the same demonstrations: the rewards they recover, and where each
reward leads when it is planned exactly or learned by the DQN.

:class:`RewardFamilies` is the plain controller. From the same demonstrations it recovers a
unit-norm reward w with each family of :data:`REWARD_FAMILIES`: Abbeel and Ng's apprenticeship
learning (Algorithm 1, with the max-margin QP of eqs. (19a)-(19c) or the projection method, and the
exact planner as its RL step) and maximum causal entropy IRL
(:class:`~uavirl_edu.irl.maxent.MaxEntIRL`). Each reward is then flown by an executor of
:data:`EXECUTORS`: the exact planner (:class:`~uavirl_edu.expert.OptimalExpert`, which reads
the state) or the DQN of section 3.4 (which reads the five features of eq. (11)); behavioural
cloning on the same demonstrations is the baseline. :class:`RewardFamiliesView` is the
ipywidgets view: menus for the family, the executor and the start cell; each callback is a
one-line adapter.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from ..bc import BehavioralCloning
from .._internal.checks import is_integer
from ..sim.env import UAVEnv
from ..expert import OptimalExpert
from ..irl.apprenticeship import ApprenticeshipLearning
from ..irl.maxent import MaxEntIRL
from ..plots.flight import draw_trajectories
from ..regret import regret
from ..sim.trajectories import Trajectory, rollout
from .playback import figure_png
from .view import WidgetView

__all__ = ["REWARD_FAMILIES", "EXECUTORS", "RewardFamilies", "RewardFamiliesView"]

REWARD_FAMILIES = ("max-margin", "projection", "maximum entropy")
"""The ways to recover w: Algorithm 1 with either weight rule, or maximum causal entropy."""
EXECUTORS = ("exact planner", "DQN", "behavioural cloning")
"""Who flies: the exact planner or the DQN on a family's reward, or BC (no reward at all)."""


class RewardFamilies:
    """The rewards of every IRL family on ``demonstrations``, and the flights they give.

    Parameters: ``env`` (default: the paper's world), ``demonstrations`` (default: the exact
    expert's optimal flight from the source), ``dqn_episodes`` (the DQN's budget per reward;
    paper: 1e4), ``dqn_seeds`` (the DQN runs per reward, trained as one batch),
    ``maxent_iterations``, ``irl_max_iter`` (Algorithm 1's at most), ``random_state``.
    Everything is fitted lazily and cached until the demonstrations change.
    """

    def __init__(self, env: UAVEnv | None = None,
                 demonstrations: Sequence[Trajectory] | None = None, *,
                 dqn_episodes: int = 10_000, dqn_seeds: int = 3, maxent_iterations: int = 600,
                 irl_max_iter: int = 10, random_state: int = 0) -> None:
        for name, value in (("dqn_episodes", dqn_episodes), ("dqn_seeds", dqn_seeds),
                            ("maxent_iterations", maxent_iterations),
                            ("irl_max_iter", irl_max_iter)):
            if not (is_integer(value) and value >= 1):
                raise ValueError(f"{name} = {value!r} is invalid: expected an integer >= 1")
        if not (is_integer(random_state) and random_state >= 0):
            raise ValueError(f"random_state = {random_state!r} is invalid: expected an "
                             "integer >= 0")
        self.env = env if env is not None else UAVEnv()
        self.expert = OptimalExpert().fit(self.env)
        self.dqn_episodes, self.dqn_seeds = int(dqn_episodes), int(dqn_seeds)
        self.maxent_iterations, self.irl_max_iter = int(maxent_iterations), int(irl_max_iter)
        self.random_state = int(random_state)
        self.set_demonstrations(demonstrations if demonstrations is not None
                                else [rollout(self.env, self.expert)])

    def set_demonstrations(self, demonstrations: Sequence[Trajectory]) -> None:
        """New demonstrations (e.g. flown in the recorder): every reward is recovered again."""
        demos = list(demonstrations)
        if not demos or not all(isinstance(d, Trajectory) and len(d) > 0 for d in demos):
            raise ValueError(f"demonstrations = {demonstrations!r} is invalid: expected at "
                             "least one Trajectory with a move")
        self.demonstrations = demos
        self._weights: dict[str, NDArray[np.float64]] = {}
        self._policies: dict[tuple[str, str], list[Any]] = {}

    # -- the rewards ----------------------------------------------------------------------
    def weights(self, family: str) -> NDArray[np.float64]:
        """The unit-norm reward weights that ``family`` recovers from the demonstrations."""
        _check_choice("family", family, REWARD_FAMILIES)
        if family not in self._weights:
            if family == "maximum entropy":
                fitted = MaxEntIRL(max_iter=self.maxent_iterations,
                                   random_state=self.random_state).fit(self.demonstrations,
                                                                       self.env)
                w = fitted.unit_weights_
            else:
                fitted = ApprenticeshipLearning(OptimalExpert(), method=family,
                                                max_iter=self.irl_max_iter,
                                                random_state=self.random_state,
                                                progress=False).fit(self.demonstrations,
                                                                    self.env)
                w = np.asarray(fitted.weights_, dtype=float)
            self._weights[family] = w / np.linalg.norm(w)
        return self._weights[family]

    def cosine(self, family_a: str, family_b: str) -> float:
        """The cosine of the angle between two families' rewards (1: the same direction)."""
        return float(self.weights(family_a) @ self.weights(family_b))

    # -- who flies ------------------------------------------------------------------------
    def policies(self, family: str, executor: str) -> list[Any]:
        """The fitted policies that fly ``family``'s reward with ``executor``: one exact plan,
        ``dqn_seeds`` DQN runs, or ``dqn_seeds`` BC trees (BC ignores the family)."""
        _check_choice("family", family, REWARD_FAMILIES)
        _check_choice("executor", executor, EXECUTORS)
        key = (family if executor != "behavioural cloning" else "", executor)
        if key not in self._policies:
            seeds = [self.random_state + k for k in range(self.dqn_seeds)]
            if executor == "exact planner":
                fitted = [OptimalExpert().fit(self.env, self.weights(family))]
            elif executor == "DQN":
                from ..learners import DQN  # loads torch

                weights = np.tile(self.weights(family), (len(seeds), 1))
                fitted = DQN(n_episodes=self.dqn_episodes).fit_runs(self.env, weights, seeds)
            else:
                fitted = [BehavioralCloning(random_state=seed).fit(self.demonstrations)
                          for seed in seeds]
            self._policies[key] = fitted
        return self._policies[key]

    def flights(self, family: str, executor: str, start_cell: int | None = None
                ) -> list[Trajectory]:
        """One greedy flight per fitted policy from ``start_cell`` (default: the source)."""
        n_cells = self.env.config.n_cells
        if start_cell is not None and not (is_integer(start_cell) and 0 <= start_cell < n_cells):
            raise ValueError(f"start_cell = {start_cell!r} is invalid: expected a cell id in "
                             f"0..{n_cells - 1}")
        return [rollout(self.env, policy, start_cell=start_cell)
                for policy in self.policies(family, executor)]

    def arrivals(self, family: str, executor: str, start_cell: int | None = None
                 ) -> tuple[int, int]:
        """(flights that reach the destination, flights) from ``start_cell``."""
        flown = self.flights(family, executor, start_cell)
        return sum(t.terminal for t in flown), len(flown)

    def expert_regret(self, family: str, executor: str, start_cell: int | None = None) -> float:
        """Mean normalised regret of the policies on the *expert's* reward
        (:func:`~uavirl_edu.regret.regret`; 0 = the expert's return) from ``start_cell``."""
        start = self.env.config.source_cell if start_cell is None else start_cell
        values = []
        for policy in self.policies(family, executor):
            scored = regret(policy, self.env, self.expert.weights_)
            index = list(scored.start_cells).index(start)
            gap = scored.optimal[index] - scored.policy[index]
            values.append(gap / (scored.optimal[index] - scored.random[index]))
        return float(np.mean(values))

    def summary(self, family: str, executor: str, start_cell: int | None = None) -> str:
        """One line: the reward, how many flights arrive, their regret on the expert's reward."""
        k, n = self.arrivals(family, executor, start_cell)
        reward = ("no reward" if executor == "behavioural cloning" else
                  f"w = {np.round(self.weights(family), 3).tolist()}")
        start = self.env.config.source_cell if start_cell is None else start_cell
        return (f"{family}, {executor}, from cell {start}: {reward}; {k}/{n} flights arrive; "
                f"normalised regret on the expert's reward "
                f"{self.expert_regret(family, executor, start_cell):.3f}")


def _check_choice(name: str, value: object, choices: Sequence[str]) -> None:
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"{name} = {value!r} is invalid: expected one of {list(choices)}")


def draw_flights(fig: Figure, families: RewardFamilies, family: str, executor: str,
                 start_cell: int | None = None) -> None:
    """The map with every flight of ``executor`` on ``family``'s reward from ``start_cell``."""
    fig.clear()
    ax = fig.add_subplot()
    draw_trajectories(ax, families.env.world, families.flights(family, executor, start_cell))
    k, n = families.arrivals(family, executor, start_cell)
    ax.set_title(f"{family} reward, {executor}: {k}/{n} arrive", fontsize=9)
    fig.tight_layout()


class RewardFamiliesView(WidgetView):
    """``display(RewardFamiliesView(families))``: family, executor and start-cell menus, the
    map of the flights and a one-line summary."""

    def __init__(self, families: RewardFamilies, *, start_cells: Sequence[int] | None = None
                 ) -> None:
        import ipywidgets as W

        self.families = families
        cfg = families.env.config
        cells = list(start_cells) if start_cells is not None else [
            c for c in range(cfg.n_cells) if c != cfg.destination_cell]
        self.figure = Figure(figsize=(4.8, 4.8))
        self.family = W.Dropdown(options=REWARD_FAMILIES, value=REWARD_FAMILIES[0],
                                 description="reward")
        self.executor = W.Dropdown(options=EXECUTORS, value=EXECUTORS[0],
                                   description="flown by")
        self.start = W.Dropdown(options=cells, value=cfg.source_cell, description="start cell")
        self.image = W.Image(format="png")
        self.text = W.HTML()
        for control in (self.family, self.executor, self.start):
            control.observe(lambda change: self.redraw(), names="value")
        self.widget = W.VBox([W.HBox([self.family, self.executor, self.start]), self.image,
                              self.text])
        self.redraw()

    def redraw(self) -> None:
        args = (self.family.value, self.executor.value, self.start.value)
        draw_flights(self.figure, self.families, *args)
        self.image.value = figure_png(self.figure)
        self.text.value = f"<code>{self.families.summary(*args)}</code>"

