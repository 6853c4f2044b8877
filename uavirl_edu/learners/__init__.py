"""Policy learners of section 3: Q-learning with linear function approximation and a DQN."""

from .dqn import DQN, PAPER_DQN
from .qlearning_lfa import ALGORITHM_2, QLearningLFA

__all__ = ["ALGORITHM_2", "DQN", "PAPER_DQN", "QLearningLFA"]
