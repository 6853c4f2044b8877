"""uavirl_edu: apprenticeship learning via IRL for a cellular-connected UAV, for teaching.

Reproduces "Joint Path Planning and Power Allocation of a Cellular-Connected UAV using
Apprenticeship Learning via Deep Inverse Reinforcement Learning" as a tested package.
"""

import gymnasium as _gym

from ._fast import fast_mode
from .baselines import RandomPolicy, ShortestPathPolicy
from .bc import BehavioralCloning
from .config import (CHANNELS, MODEL_PRESETS, PRESETS, RADIO_MODELS, EnvironmentPreset,
                     SimConfig)
from .env import MDPTables, UAVEnv, decode_action, encode_action
from .evaluation import ExperimentConfig, ExperimentResult, run_experiment
from .expert import DEFAULT_EXPERT_WEIGHTS, OptimalExpert, Plan, demonstrate, paper_cost
from .features import FEATURE_NAMES, FeatureTable, feature_table
from .irl import ApprenticeshipLearning, feature_expectation, max_margin_weights, projection_weights
from .policies import Policy
from .regret import Regret
from .trajectories import Trajectory, load_trajectories, rollout, save_trajectories
from .world import MOVE_NAMES, MOVES, UAV, BaseStation, HexGrid, UserEquipment, World

__all__ = [
    "CHANNELS", "PRESETS", "EnvironmentPreset", "SimConfig", "MODEL_PRESETS", "RADIO_MODELS",
    "MDPTables", "UAVEnv", "decode_action", "encode_action",
    "FEATURE_NAMES", "FeatureTable", "feature_table",
    "MOVE_NAMES", "MOVES", "UAV", "BaseStation", "HexGrid", "UserEquipment", "World",
    "RandomPolicy", "ShortestPathPolicy", "Policy", "Trajectory", "rollout", "fast_mode",
    "ApprenticeshipLearning", "feature_expectation", "max_margin_weights", "projection_weights",
    "DEFAULT_EXPERT_WEIGHTS", "OptimalExpert", "Plan", "demonstrate", "paper_cost",
    "save_trajectories", "load_trajectories",
    "ExperimentConfig", "ExperimentResult", "run_experiment",
    "BehavioralCloning",
    "Regret",
]
__version__ = "0.1.0"

if "UAVIRL-v0" not in _gym.registry:
    _gym.register(id="UAVIRL-v0", entry_point="uavirl_edu.env:UAVEnv")
if "UAVIRL-ReferenceCode-v0" not in _gym.registry:  # the authors' code's model
    _gym.register(id="UAVIRL-ReferenceCode-v0", entry_point="uavirl_edu.env:UAVEnv",
                  kwargs={"config": SimConfig.from_model_preset("reference-code")})
