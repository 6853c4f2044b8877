"""Policy learners of section 3: Q-learning with linear function approximation and a DQN."""

from .dqn import DQN
from .qlearning_lfa import QLearningLFA

__all__ = ["DQN", "QLearningLFA"]
