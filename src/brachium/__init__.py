"""brachium: musculoskeletal modelling of the human upper limb.

Models are frozen data (:mod:`brachium.model`), read from OpenSim files or built in; they are
compiled once into CasADi functions; analyses take the model and NumPy arrays (frames first,
radians) and return arrays or result objects with ``to_dataframe()``.
"""

try:
    import casadi as _casadi  # noqa: F401
except ImportError as _error:
    import sys as _sys

    if "opensim" in _sys.modules:
        raise ImportError("casadi cannot load after opensim: OpenSim 4.6 bundles its own CasADi "
                          "under the same library name; run `brachium opensim-compat` once "
                          "(docs/opensim.md)") from _error
    raise

from .analysis import (
    IsometricStrength,
    lengthening_velocities,
    lengths_and_moment_arms,
    max_isometric_moment,
    moment_arms,
    muscle_tendon_lengths,
)
from .analysis.calibration import CalibrationResult, TorqueCurve, calibrate, read_torque_curves
from .analysis.geometric_moment_arm import geometric_moment_arms
from .analysis.geometry import PathGeometry
from .analysis.path_fit import PathFit, fit_paths
from .analysis.protocols import Protocol, run_protocol
from .builtin import PROTOCOLS
from .compile import compile_model
from .dynamics import compile_dynamics
from .errors import InputError, ModelError, OsimError
from .limit_force import coordinate_limit_forces
from .load_sharing import Glenoid, joint_reaction_forces, static_optimization
from .loading import load_model
from .model import Model
from .motion import inverse_dynamics, inverse_kinematics, simulate
from .muscle.driven import emg_driven_forces
from .path_checks import PathChecks, PathWarning, check_paths

__version__ = "0.1.0"

__all__ = [
    "PROTOCOLS", "CalibrationResult", "Glenoid", "InputError", "IsometricStrength", "Model",
    "ModelError", "OsimError", "PathChecks", "PathFit", "PathGeometry", "PathWarning",
    "Protocol", "TorqueCurve", "calibrate", "check_paths", "compile_dynamics", "compile_model",
    "coordinate_limit_forces", "emg_driven_forces", "fit_paths", "geometric_moment_arms",
    "inverse_dynamics",
    "inverse_kinematics", "joint_reaction_forces", "lengthening_velocities",
    "lengths_and_moment_arms", "load_model", "max_isometric_moment", "moment_arms",
    "muscle_tendon_lengths", "read_torque_curves", "run_protocol", "simulate",
    "static_optimization",
]
