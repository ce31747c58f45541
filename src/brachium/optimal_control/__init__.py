"""Optimal control of muscle-driven models by direct collocation (seed 000's ballistic
movement, seed 001's reaching tasks with the glenohumeral stability cone, general problems)."""

from .minimum_time import minimum_time
from .problem import OptimalControlProblem, PathConstraint
from .reaching import Reaching, reaching
from .reduced import with_fitted_paths, with_free_coordinates
from .solution import Solution
from .transcription import require_success, solve

__all__ = ["OptimalControlProblem", "PathConstraint", "Reaching", "Solution", "minimum_time",
           "reaching", "require_success", "solve", "with_fitted_paths", "with_free_coordinates"]
