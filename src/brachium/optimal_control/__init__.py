"""Optimal control of muscle-driven models by direct collocation (seed 000's ballistic
movement and general problems)."""

from .minimum_time import minimum_time
from .problem import OptimalControlProblem
from .solution import Solution
from .transcription import require_success, solve

__all__ = ["OptimalControlProblem", "Solution", "minimum_time", "require_success", "solve"]
