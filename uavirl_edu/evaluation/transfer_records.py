"""What the transfer experiment records: each method's flight in each unseen world, scored
against that world's own exact expert.

The experiment (:mod:`uavirl_edu.evaluation.transfer`) recovers rewards in the paper's world
(Algorithm 1's stopping iteration, maximum causal entropy IRL) and fits behavioural cloning
there, then flies every method in worlds the demonstrations never saw
(:mod:`uavirl_edu.sim.world_families`). A :class:`Flight` is one method flown once from the
world's source; its ``gap`` is the optimality gap ``V*(source) - V_pi(source)`` under the
world's expert weights (eq. (14), the exact return), 0 for the world's expert.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..sim.config import SimConfig

__all__ = ["TRANSFER_LABELS", "TRANSFER_COLOURS", "TRANSFER_METHODS", "LEARNER_METHODS",
           "Flight", "WorldRecord"]

TRANSFER_LABELS = {
    "expert": "the new world's expert",
    "irl_planner": "IRL + exact planner",
    "maxent_planner": "MaxEnt IRL + exact planner",
    "irl_dqn_markov": "IRL + DQN, reads the cell",
    "maxent_dqn_markov": "MaxEnt IRL + DQN, reads the cell",
    "irl_qlearning_markov": "IRL + Q-learning, one-hot of the cell",
    "maxent_qlearning_markov": "MaxEnt IRL + Q-learning, one-hot of the cell",
    "bc": "behavioural cloning (paper world's tree)",
    "shortest_path": "shortest path",
    "random": "random",
}
"""Every flyer of the experiment and its label: the new world's exact expert (the yardstick),
the exact planner and the learners trained in the new world on each recovered reward
(Algorithm 1's stopping iteration, MaxEnt's), the paper world's behavioural cloning tree as it
is, and the two baselines."""

TRANSFER_METHODS = tuple(TRANSFER_LABELS)

TRANSFER_COLOURS = {
    "expert": "k", "irl_planner": "tab:purple", "maxent_planner": "tab:olive",
    "irl_dqn_markov": "darkred", "maxent_dqn_markov": "sienna", "irl_qlearning_markov": "navy",
    "maxent_qlearning_markov": "teal", "bc": "tab:green", "shortest_path": "tab:orange",
    "random": "tab:gray"}
"""Each flyer's matplotlib colour (the registry's, where the method is registered)."""

LEARNER_METHODS = ("irl_dqn_markov", "maxent_dqn_markov", "irl_qlearning_markov",
                   "maxent_qlearning_markov")
"""The flyers trained in each new world (on the first ``n_learner_worlds`` worlds only), with
the registry's ``dqn_markov`` and ``qlearning_markov`` learners (they read the cell)."""


@dataclass(frozen=True)
class Flight:
    """One method flown once in one unseen world, from its source.

    ``seed``: the paper-world run whose reward or tree it flies, or, for the baselines, the
    seed of their draws (None for the expert); ``gap``: the world expert's discounted return
    (eq. (14)) minus this flight's, both on the world's expert weights (0 for the expert;
    exact for a deterministic policy, one seeded draw of the baselines' powers); ``arrived``:
    whether the flight reached the destination within the hop limit; ``throughput_mbps`` and
    ``interference_mw``: the means over the flight's steps; ``cells``: the cells flown,
    source first.
    """

    method: str
    seed: int | None
    gap: float
    arrived: bool
    throughput_mbps: float
    interference_mw: float
    cells: tuple[int, ...]


@dataclass(frozen=True)
class WorldRecord:
    """Every flight in world ``index`` of ``family`` (its :class:`SimConfig` is ``config``);
    ``destination_ues``: the UEs that the BSs around the destination serve (those its
    transmissions interfere with, eq. (7))."""

    family: str
    index: int
    config: SimConfig
    destination_ues: int
    flights: tuple[Flight, ...]

    def of(self, method: str) -> tuple[Flight, ...]:
        """The flights of ``method``, one per seed (one for a method without a seed)."""
        return tuple(f for f in self.flights if f.method == method)
