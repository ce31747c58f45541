"""Motion: filtering and differentiation of coordinates, inverse kinematics, inverse dynamics and
muscle-driven forward simulation."""

from .forward import SimulationResult, simulate
from .inverse_dynamics import inverse_dynamics
from .inverse_kinematics import InverseKinematicsResult, inverse_kinematics

__all__ = ["InverseKinematicsResult", "SimulationResult", "inverse_dynamics",
           "inverse_kinematics", "simulate"]
