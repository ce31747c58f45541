"""Inverse dynamics: the generalized forces that produce a motion, frame by frame.

τ = M(q) q̈ + b(q, q̇) + g(q) − τ_limit(q, q̇): the model's coordinate limit forces are kept (as
OpenSim does for forces it is not told to exclude; muscles are excluded), mapped onto the free
coordinates through the couplers. Speeds and accelerations come from the coordinates as OpenSim's
InverseDynamicsTool makes them (``smoothing="opensim"``: padding, its Butterworth low-pass and a
quintic spline, see ``smoothing.py``) or from a cubic smoothing spline whose smoothing is chosen
by generalized cross-validation (``smoothing="spline"``)."""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np
import pandas as pd

from ..dynamics import Dynamics, compile_dynamics
from ..errors import InputError
from ..model import Model
from ..native import native_or_warn
from ..native.batch import map_frames
from ..native.simd import machine_code
from ..validation.motion import as_motion, motion_coordinates
from ..validation.sampling import check_times
from ..validation.tables import source_of
from .smoothing import MIN_FRAMES, differentiate


def inverse_dynamics(model: Model, motion: pd.DataFrame | str | Path, *,
                     lowpass_hz: float | None = 6.0, smoothing: str = "opensim",
                     dynamics: Dynamics | None = None, jit: bool = False,
                     check_range: bool = True) -> pd.DataFrame:
    """Generalized forces per frame (index time, s; columns ``<coordinate>_moment`` in N·m or
    ``<coordinate>_force`` in N) for ``motion``: a coordinates table (``io.read_storage``, degrees
    where it says so) or the path of a ``.mot``/``.sto``, checked as
    :mod:`brachium.validation.motion` says (``check_range=False``: frames beyond the
    coordinates' ranges are taken as they are). ``jit``: the dynamics as machine code (see
    :func:`motion_states`); ``attrs["backend"]`` says which code ran."""
    motion = as_motion(motion)
    states = motion_states(model, motion, lowpass_hz=lowpass_hz, smoothing=smoothing,
                           dynamics=dynamics, jit=jit, check_range=check_range)
    index = pd.Index(states.times, name="time")
    result = pd.DataFrame(states.tau, index=index, columns=_labels(model, states.coordinates))
    result.attrs.update(name="Inverse Dynamics", in_degrees=False, backend=states.backend)
    return result


@dataclass(frozen=True)
class MotionStates:
    """A motion made ready for inverse dynamics and load sharing: ``q`` (N, C) all model
    coordinates (free ones smoothed), ``qdot``, ``qddot`` and ``tau`` (N, n) of the free
    ``coordinates``; ``backend``: the code that computed ``tau`` (``"simd"``: four-lane machine
    code, ``"vm"``: CasADi's virtual machine)."""

    times: np.ndarray
    coordinates: tuple[str, ...]
    q: np.ndarray
    qdot: np.ndarray
    qddot: np.ndarray
    tau: np.ndarray
    backend: str = "vm"


def motion_states(model: Model, motion: pd.DataFrame | str | Path, *,
                  lowpass_hz: float | None = 6.0, smoothing: str = "opensim",
                  dynamics: Dynamics | None = None, jit: bool = False,
                  check_range: bool = True) -> MotionStates:
    """Smoothed coordinates, their derivatives and the generalized forces τ = M q̈ + b + g −
    τ_limit of the free coordinates, per frame of ``motion``; ``jit``: τ by machine code
    (four frames per instruction where AVX2 is available)."""
    motion = as_motion(motion)
    q_full = motion_coordinates(model, motion, check_range=check_range)
    dynamics = dynamics or compile_dynamics(model)
    columns = [model.coordinate_index(n) for n in dynamics.coordinates]
    times = motion.index.to_numpy(float)
    source = source_of(motion, "motion")
    q, qdot, qddot = _derivatives(times, q_full[:, columns], lowpass_hz, smoothing, source)
    batch = native_or_warn(_native_inverse(model), "inverse dynamics") if jit else None
    if batch is not None:
        tau, backend = batch(q, qdot, qddot)[0], "simd"
    else:
        tau, backend = _inverse(dynamics, model, q, qdot, qddot), "vm"
    q_full[:, columns] = q
    return MotionStates(times, tuple(dynamics.coordinates), q_full, qdot, qddot, tau, backend)


def _inverse(dynamics: Dynamics, model: Model, q, qdot, qddot) -> np.ndarray:
    tau = map_frames(dynamics.inverse, q, qdot, qddot)[0][:, :, 0]
    if model.limit_forces:
        tau -= map_frames(dynamics.limit_forces, q, qdot)[0][:, :, 0]
    return tau


@functools.lru_cache(maxsize=16)
def _native_inverse(model: Model):
    """τ(q, q̇, q̈) less the limit forces as four-lane machine code, or None without AVX2."""
    dynamics = compile_dynamics(model)
    q, qdot, qddot = (ca.SX.sym(name, len(dynamics.coordinates)) for name in ("q", "qdot", "qddot"))
    tau = dynamics.inverse(q, qdot, qddot) - dynamics.limit_forces(q, qdot)
    return machine_code(ca.Function("inverse_dynamics_batch", [q, qdot, qddot], [tau]))


@functools.lru_cache(maxsize=64)
def _labels(model: Model, coordinates: tuple[str, ...]) -> pd.Index:
    """The result's column labels (an index is immutable: results of one model share it)."""
    return pd.Index([generalized_force_label(model, name) for name in coordinates])


def generalized_force_label(model: Model, coordinate: str) -> str:
    """OpenSim's column name: ``<coordinate>_moment`` (rotational) or ``_force``."""
    rotational = model.coordinate(coordinate).motion_type == "rotational"
    return f"{coordinate}_{'moment' if rotational else 'force'}"


def _derivatives(times, q, lowpass_hz, smoothing, source):
    if smoothing == "opensim":
        return differentiate(times, q, lowpass_hz=lowpass_hz, what=source)
    if smoothing == "spline":
        from scipy.interpolate import make_smoothing_spline  # on first use: ~0.5 s to import
        times = check_times(times, source, minimum=MIN_FRAMES)
        splines = [make_smoothing_spline(times, column) for column in q.T]
        return tuple(np.column_stack([s(times, k) for s in splines]) for k in range(3))
    raise InputError(f"smoothing '{smoothing}': expected 'opensim' or 'spline'")
