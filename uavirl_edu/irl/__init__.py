"""Inverse reinforcement learning, sections 3.1-3.2 and beyond: the apprenticeship loop of
Algorithm 1, the choice of w (the max-margin QP of eqs. (17)-(22), or projection) and
maximum-entropy IRL with its soft values and its checks of the demonstrations.
"""

from __future__ import annotations

from .._internal.lazy import lazy_exports

__all__ = ["ApprenticeshipLearning", "feature_expectation", "max_margin_weights",
           "projection_weights", "MaxEntIRL"]

__getattr__, __dir__ = lazy_exports(__name__, globals(), {
    "ApprenticeshipLearning": "apprenticeship", "feature_expectation": "apprenticeship",
    "max_margin_weights": "weights", "projection_weights": "weights",
    "MaxEntIRL": "maxent"}, submodules=True)
