"""ipywidgets controls (no Qt, no Tk): thin adapters over plain controller functions."""

from .app import POLICIES, SimulatorApp, SimulatorController, TrainingBudget
from .bc_controls import BCDepthExplorer, BCDepthView
from .evaluation_controls import EvaluationControls, EvaluationControlsApp
from .model_compare import ModelComparison, ModelComparisonApp
from .playback import draw_trajectory_frame, trajectory_animation, trajectory_html
from .expert_explorer import ExpertExplorer, ExpertExplorerView
from .irl_controls import IRLBudget, IRLRunner, IRLRunnerView
from .irl_families import RewardFamilies, RewardFamiliesView
from .recorder import DemonstrationRecorder, RecorderApp, suggested_power_mw
from .world_explorer import (ChannelExplorer, ChannelExplorerView, WorldExplorer,
                             WorldExplorerView)

__all__ = ["POLICIES", "SimulatorApp", "SimulatorController", "TrainingBudget",
           "draw_trajectory_frame", "trajectory_animation", "trajectory_html",
           "ModelComparison", "ModelComparisonApp",
           "WorldExplorer", "WorldExplorerView", "ChannelExplorer", "ChannelExplorerView",
           "DemonstrationRecorder", "RecorderApp", "suggested_power_mw",
           "ExpertExplorer", "ExpertExplorerView",
           "IRLBudget", "IRLRunner", "IRLRunnerView", "RewardFamilies", "RewardFamiliesView",
           "BCDepthExplorer", "BCDepthView",
           "EvaluationControls", "EvaluationControlsApp"]
