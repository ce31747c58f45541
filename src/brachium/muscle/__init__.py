"""Hill-type musculotendon mechanics: curve families, pennation, activation, equilibrium."""

from .activation import activation_rate_gonzalez, activation_rate_thelen
from .contraction import fiber_velocity
from .equilibrium import MuscleState, solve_isometric_equilibrium
from .families import curve_family

__all__ = ["MuscleState", "activation_rate_gonzalez", "activation_rate_thelen", "curve_family",
           "fiber_velocity", "solve_isometric_equilibrium"]
