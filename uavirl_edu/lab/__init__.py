"""The lab kit: checked exercises for the chapters and their student versions.

``check("02-los-probability", answer)`` prints a verdict and a hint (:mod:`.checker`);
``python -m uavirl_edu lab student --out DIR`` writes the chapters with nbgrader's solution
regions removed (:mod:`.student`).
"""

from .checker import Exercise, Verdict, check, exercises, register

__all__ = ["Exercise", "Verdict", "check", "exercises", "register"]
