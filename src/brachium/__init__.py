"""brachium: musculoskeletal modelling of the human upper limb.

Models are frozen data (:mod:`brachium.model`), read from OpenSim files or built in; they are
compiled once into CasADi functions; analyses take the model and NumPy arrays (frames first,
radians) and return arrays or result objects with ``to_dataframe()``.
"""

from .analysis import (
    IsometricStrength,
    lengthening_velocities,
    lengths_and_moment_arms,
    max_isometric_moment,
    moment_arms,
    muscle_tendon_lengths,
)
from .compile import compile_model
from .errors import InputError, ModelError, OsimError
from .loading import load_model
from .model import Model

__version__ = "0.1.0"

__all__ = [
    "InputError", "IsometricStrength", "Model", "ModelError", "OsimError", "compile_model",
    "lengthening_velocities", "lengths_and_moment_arms", "load_model", "max_isometric_moment", "moment_arms",
    "muscle_tendon_lengths",
]
