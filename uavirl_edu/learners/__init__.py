"""Policy learners of section 3: Q-learning with linear function approximation and a DQN.

The names are imported on first use (PEP 562): the DQN loads torch, which the flat MDP, the
bases and Q-learning do not need.
"""

from __future__ import annotations

from .._internal.lazy import lazy_exports

__all__ = ["ALGORITHM_2", "DQN", "PAPER_DQN", "QLearningLFA"]

__getattr__, __dir__ = lazy_exports(__name__, globals(), {
    "DQN": "dqn", "PAPER_DQN": "dqn", "ALGORITHM_2": "qlearning_lfa",
    "QLearningLFA": "qlearning_lfa"})
