"""Every drawing of the package, on matplotlib's object API (no pyplot, no GUI backend), one
module per subject:

- :mod:`.world`: the hex map of section 4.1, a path with its power circles, a gust of wind;
- :mod:`.flight`: flights over the map (an exact plan, a trajectory step by step, several
  flights, the simulator's picture with its per-step metrics);
- :mod:`.channel`: the channel of section 2.1 (eqs. (1)-(6));
- :mod:`.features`: the features of eq. (11);
- :mod:`.training`: apprenticeship learning's training (Figs. 6-9: the hyper distance of one
  fit, the reward per training episode and its moving average, the training metrics);
- :mod:`.section4`: the results of section 4 from an experiment (Figs. 6, 10-13, the
  optimality gaps, the learners' regret);
- :mod:`.trees`: behavioural cloning's decision tree (section 3.5);
- :mod:`.labels`: the metrics' and channels' labels and scales (the methods' labels and colours
  are the registry's, :mod:`uavirl_edu.evaluation.methods`).

Each drawing function takes an ``ax`` (or a ``Figure``) and returns what it added. A chapter
writes ``from uavirl_edu.plots import draw_world, plot_step_metric``; each name is imported on
first use (PEP 562), so drawing the map does not load the evaluation or scikit-learn.
"""

from __future__ import annotations

from .._internal.lazy import lazy_exports

__all__ = ["draw_world", "draw_path", "draw_gust", "power_radius_m", "plot_los_probability",
           "plot_path_loss", "plot_power_sweep", "feature_bars", "plot_features_along",
           "draw_plan", "check_frame", "draw_trajectory_frame", "draw_trajectories",
           "draw_flight_figure", "moving_average", "plot_moving_average", "plot_hyper_distance",
           "plot_episode_returns", "draw_training_curve", "plot_reward_convergence",
           "plot_training_metric", "plot_step_metric", "plot_regret", "plot_hyper_distance_runs",
           "plot_paths", "plot_optimality_gaps", "GustFlown", "plot_gust_paths", "action_label",
           "plot_accuracy_by_depth", "draw_tree", "METRIC_SCALE", "METRIC_LABELS",
           "METRIC_SHORT", "PANEL_METRICS", "CHANNEL_LABELS"]

_EXPORTS = {
    "draw_world": "world",
    "draw_path": "world",
    "draw_gust": "world",
    "power_radius_m": "world",
    "plot_los_probability": "channel",
    "plot_path_loss": "channel",
    "plot_power_sweep": "channel",
    "feature_bars": "features",
    "plot_features_along": "features",
    "draw_plan": "flight",
    "check_frame": "flight",
    "draw_trajectory_frame": "flight",
    "draw_trajectories": "flight",
    "draw_flight_figure": "flight",
    "moving_average": "training",
    "plot_moving_average": "training",
    "plot_hyper_distance": "training",
    "plot_episode_returns": "training",
    "draw_training_curve": "training",
    "plot_reward_convergence": "training",
    "plot_training_metric": "training",
    "plot_step_metric": "section4",
    "plot_regret": "section4",
    "plot_hyper_distance_runs": "section4",
    "plot_paths": "section4",
    "plot_optimality_gaps": "section4",
    "GustFlown": "section4",
    "plot_gust_paths": "section4",
    "action_label": "trees",
    "plot_accuracy_by_depth": "trees",
    "draw_tree": "trees",
    "METRIC_SCALE": "labels",
    "METRIC_LABELS": "labels",
    "METRIC_SHORT": "labels",
    "PANEL_METRICS": "labels",
    "CHANNEL_LABELS": "labels",
}

__getattr__, __dir__ = lazy_exports(__name__, globals(), _EXPORTS, submodules=True)
