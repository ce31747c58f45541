"""Analyses on a model: geometry over postures, isometric strength."""

from .geometric_moment_arm import geometric_moment_arms
from .geometry import (
    lengthening_velocities,
    lengths_and_moment_arms,
    moment_arms,
    muscle_tendon_lengths,
)
from .protocols import Protocol, ProtocolResult, run_protocol
from .strength import IsometricStrength, max_isometric_moment

__all__ = [
    "IsometricStrength", "Protocol", "ProtocolResult", "geometric_moment_arms",
    "lengthening_velocities", "lengths_and_moment_arms", "max_isometric_moment", "moment_arms",
    "muscle_tendon_lengths", "run_protocol",
]
