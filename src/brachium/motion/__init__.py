"""Motion: filtering and differentiation of coordinates, inverse kinematics, inverse dynamics and
muscle-driven forward simulation."""

from .forward import SimulationResult, simulate
from .inverse_dynamics import inverse_dynamics
from .inverse_kinematics import InverseKinematicsResult, inverse_kinematics
from .muscle_ode import MuscleDrivenODE, compliant_muscles, muscle_driven_ode

__all__ = ["InverseKinematicsResult", "MuscleDrivenODE", "SimulationResult", "compliant_muscles",
           "inverse_dynamics", "inverse_kinematics", "muscle_driven_ode", "simulate"]
