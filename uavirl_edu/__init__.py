"""uavirl_edu: apprenticeship learning via IRL for a cellular-connected UAV, for teaching.

Reproduces "Joint Path Planning and Power Allocation of a Cellular-Connected UAV using
Apprenticeship Learning via Deep Inverse Reinforcement Learning" as a tested package.
"""

from __future__ import annotations

import gymnasium as _gym

from ._internal.lazy import lazy_exports

__all__ = [
    "CHANNELS", "PRESETS", "EnvironmentPreset", "SimConfig", "MODEL_PRESETS", "RADIO_MODELS",
    "MDPTables", "UAVEnv", "decode_action", "encode_action",
    "FEATURE_NAMES", "FeatureTable", "feature_table",
    "MOVE_NAMES", "MOVES", "UAV", "BaseStation", "HexGrid", "UserEquipment", "World",
    "RandomPolicy", "ShortestPathPolicy", "Policy", "ScriptedPolicy", "Trajectory", "rollout",
    "fast_mode",
    "ApprenticeshipLearning", "feature_expectation", "max_margin_weights", "projection_weights",
    "DEFAULT_EXPERT_WEIGHTS", "OptimalExpert", "Plan", "demonstrate", "paper_cost",
    "save_trajectories", "load_trajectories",
    "ExperimentConfig", "ExperimentResult", "run_experiment",
    "BehavioralCloning",
    "Regret",
    "MarkovObservation", "OBSERVATIONS", "observation_table",
]
__version__ = "0.1.0"

_EXPORTS = {
    "fast_mode": "_internal.fast",
    "RandomPolicy": "sim.policies",
    "ShortestPathPolicy": "baselines",
    "BehavioralCloning": "bc",
    "CHANNELS": "sim.config",
    "MODEL_PRESETS": "sim.config",
    "PRESETS": "sim.config",
    "RADIO_MODELS": "sim.config",
    "EnvironmentPreset": "sim.config",
    "SimConfig": "sim.config",
    "MDPTables": "sim.env",
    "UAVEnv": "sim.env",
    "decode_action": "sim.env",
    "encode_action": "sim.env",
    "ExperimentConfig": "evaluation",
    "ExperimentResult": "evaluation",
    "run_experiment": "evaluation",
    "DEFAULT_EXPERT_WEIGHTS": "sim.models.paper",
    "OptimalExpert": "expert",
    "Plan": "expert",
    "demonstrate": "expert",
    "paper_cost": "expert",
    "FEATURE_NAMES": "sim.models.base",
    "FeatureTable": "sim.models.base",
    "feature_table": "sim.features",
    "ApprenticeshipLearning": "irl.apprenticeship",
    "feature_expectation": "irl.apprenticeship",
    "max_margin_weights": "irl.weights",
    "projection_weights": "irl.weights",
    "Policy": "sim.policies",
    "ScriptedPolicy": "sim.policies",
    "Regret": "regret",
    "MarkovObservation": "sim.observations",
    "OBSERVATIONS": "sim.observations",
    "observation_table": "sim.observations",
    "Trajectory": "sim.trajectories",
    "load_trajectories": "sim.trajectories",
    "rollout": "sim.trajectories",
    "save_trajectories": "sim.trajectories",
    "MOVE_NAMES": "sim.world",
    "MOVES": "sim.world",
    "UAV": "sim.world",
    "BaseStation": "sim.world",
    "HexGrid": "sim.world",
    "UserEquipment": "sim.world",
    "World": "sim.world",
}
"""Where each name of ``__all__`` lives: imported on first use (PEP 562), so that
``import uavirl_edu`` stays light (the command line answers a bad argument at once)."""


__getattr__, __dir__ = lazy_exports(__name__, globals(), _EXPORTS, submodules=True)


if "UAVIRL-v0" not in _gym.registry:
    _gym.register(id="UAVIRL-v0", entry_point="uavirl_edu.sim.env:UAVEnv")
if "UAVIRL-ReferenceCode-v0" not in _gym.registry:  # the authors' code's model
    _gym.register(id="UAVIRL-ReferenceCode-v0", entry_point="uavirl_edu.sim.env:reference_code_env")
