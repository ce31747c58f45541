"""Optimal control of muscle-driven models by direct collocation (seed 000's ballistic
movement and general problems)."""

from .minimum_time import minimum_time
from .problem import OptimalControlProblem
from .reduced import with_fitted_paths, with_free_coordinates
from .solution import Solution
from .transcription import require_success, solve

__all__ = ["OptimalControlProblem", "Solution", "minimum_time", "require_success", "solve",
           "with_fitted_paths", "with_free_coordinates"]
