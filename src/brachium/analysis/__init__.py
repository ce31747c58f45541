"""Analyses on a model: geometry over postures, isometric strength."""

from .geometry import (
    lengthening_velocities,
    lengths_and_moment_arms,
    moment_arms,
    muscle_tendon_lengths,
)
from .strength import IsometricStrength, max_isometric_moment

__all__ = ["IsometricStrength", "lengthening_velocities", "lengths_and_moment_arms",
           "max_isometric_moment", "moment_arms", "muscle_tendon_lengths"]
