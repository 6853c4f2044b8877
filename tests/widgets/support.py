"""What the widget tests share besides fixtures: the tiny training budget, frame counting."""

from __future__ import annotations

import re

TINY_BUDGET = dict(bc_demonstrations=4, bc_wind=0.3, qlearning_episodes=60, dqn_episodes=30,
                   irl_max_iter=1)
"""Training budgets small enough for tests (the learned policies are not checked for quality
here; their own tests do that)."""


def n_frames(html: str) -> int:
    """The number of frames of a matplotlib ``to_jshtml`` animation."""
    return int(re.search(r"frames = new Array\((\d+)\)", html).group(1))
