"""The authors' public code's model, importable as ``uavirl_edu.reference_code``.

It lives in :mod:`uavirl_edu.models.reference_code`, beside the paper's model
(:mod:`uavirl_edu.models.paper`); this module re-exports its public names.
"""

from .models.reference_code import (DEMO_CELLS, DEMO_MU, DEMO_POWERS_MW, FEATURE_GAMMA,
                                    FEATURE_HIGH, FEATURE_LOW, FEATURE_NAMES, POWERS_MW,
                                    REFERENCE_CODE_EXPERT_WEIGHTS, SUCCESS_VALUE, TD_GAMMA,
                                    ReferenceCodeFeatures, ReferenceCodeRadio, channel_gain,
                                    demonstration_actions, feature_values, interference_bounds,
                                    interference_mw, throughput)

__all__ = ["POWERS_MW", "SUCCESS_VALUE", "FEATURE_GAMMA", "TD_GAMMA", "FEATURE_NAMES",
           "FEATURE_LOW", "FEATURE_HIGH", "DEMO_CELLS", "DEMO_POWERS_MW", "DEMO_MU",
           "REFERENCE_CODE_EXPERT_WEIGHTS", "channel_gain", "throughput", "interference_mw",
           "interference_bounds", "feature_values", "demonstration_actions",
           "ReferenceCodeRadio", "ReferenceCodeFeatures"]
