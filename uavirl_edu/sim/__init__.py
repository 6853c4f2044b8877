"""The simulator of section 2: the hexagonal grid of cells with its base stations and ground
users, the channel (eqs. (1)-(4)), the rates and interference (eqs. (5)-(8)), the features
(eqs. (11)-(13)), the Gymnasium environment and the flat MDP every exact solver reads.
"""

from __future__ import annotations

from .._internal.lazy import lazy_exports

__all__ = ["SimConfig", "World", "UAVEnv", "FlatMDP", "FeatureTable", "feature_table",
           "Trajectory", "rollout", "Policy", "RandomPolicy", "ScriptedPolicy",
           "MarkovObservation", "unseen_worlds"]

__getattr__, __dir__ = lazy_exports(__name__, globals(), {
    "SimConfig": "config", "World": "world", "UAVEnv": "env", "FlatMDP": "mdp",
    "FeatureTable": "features", "feature_table": "features", "Trajectory": "trajectories",
    "rollout": "trajectories", "Policy": "policies", "RandomPolicy": "policies",
    "ScriptedPolicy": "policies", "MarkovObservation": "observations",
    "unseen_worlds": "world_families"}, submodules=True)
