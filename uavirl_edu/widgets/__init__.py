"""ipywidgets controls (no Qt, no Tk): thin adapters over plain controller functions.

Each name is imported on first use (PEP 562), so a panel that does not need torch does not
load it."""

from __future__ import annotations

from .._internal.lazy import lazy_exports

__all__ = ["policy_names", "irl_learners", "SimulatorApp", "SimulatorController",
           "trajectory_animation", "trajectory_html",
           "ModelComparison", "ModelComparisonApp",
           "WorldExplorer", "WorldExplorerView", "ChannelExplorer", "ChannelExplorerView",
           "DemonstrationRecorder", "RecorderApp", "suggested_power_mw",
           "ExpertExplorer", "ExpertExplorerView",
           "IRLRunner", "IRLRunnerView", "RewardFamilies", "RewardFamiliesView",
           "BCDepthExplorer", "BCDepthView",
           "EvaluationControls", "EvaluationControlsApp", "QLearningTrainer",
           "QLearningTrainerView", "DQNTrainer", "DQNTrainerView", "WindGust", "WindGustView",
           "WidgetView"]

_EXPORTS = {
    "policy_names": "simulator",
    "SimulatorApp": "app",
    "SimulatorController": "simulator",
    "BCDepthExplorer": "bc_controls",
    "BCDepthView": "bc_controls",
    "DQNTrainer": "dqn_controls",
    "DQNTrainerView": "dqn_controls",
    "EvaluationControls": "evaluation_controls",
    "EvaluationControlsApp": "evaluation_controls",
    "ModelComparison": "model_compare",
    "ModelComparisonApp": "model_compare",
    "QLearningTrainer": "qlearning_controls",
    "QLearningTrainerView": "qlearning_controls",
    "trajectory_animation": "playback",
    "trajectory_html": "playback",
    "ExpertExplorer": "expert_explorer",
    "ExpertExplorerView": "expert_explorer",
    "irl_learners": "irl_controls",
    "IRLRunner": "irl_controls",
    "IRLRunnerView": "irl_controls",
    "RewardFamilies": "irl_families",
    "RewardFamiliesView": "irl_families",
    "DemonstrationRecorder": "recorder",
    "RecorderApp": "recorder",
    "suggested_power_mw": "recorder",
    "WidgetView": "view",
    "WindGust": "wind_controls",
    "WindGustView": "wind_controls",
    "ChannelExplorer": "world_explorer",
    "ChannelExplorerView": "world_explorer",
    "WorldExplorer": "world_explorer",
    "WorldExplorerView": "world_explorer",
}

__getattr__, __dir__ = lazy_exports(__name__, globals(), _EXPORTS, submodules=True)
