"""Fast mode: ``UAVIRL_FAST=1`` shrinks every training budget under test, skipping nothing."""

from __future__ import annotations

import os

__all__ = ["fast_mode"]


def fast_mode() -> bool:
    """True when the environment variable ``UAVIRL_FAST`` is ``"1"``."""
    return os.environ.get("UAVIRL_FAST") == "1"
