"""EMG-driven muscle forces (seed 001's F^EMG): excitation → activation dynamics → contraction
dynamics along the measured muscle–tendon lengths l^MT(t) of a motion.

Each muscle is integrated on its own, with l^MT and the excitation linear between the motion's
frames: states activation and fibre length (compliant tendon; initial fibre length by isometric
equilibrium at the first frame, initial activation the first excitation floored at the minimum
activation). Integrated by CVODES BDF with the exact Jacobian (the system is small and smooth in
time once l^MT is given). Thelen 2003 and Millard 2012 muscles with elastic tendons.
"""

from __future__ import annotations

import functools

import casadi as ca
import numpy as np
import pandas as pd

from ..compile import compile_model
from ..errors import InputError, ModelError
from ..io.storage import motion_coordinates
from ..model import Model, Muscle
from .activation import activation_rate_thelen
from .contraction import fiber_velocity, tendon_force
from .equilibrium import solve_isometric_equilibrium
from .families import curve_family


def emg_driven_forces(model: Model, motion: pd.DataFrame, excitations: pd.DataFrame, *,
                      rtol: float = 1e-6, atol: float = 1e-9) -> pd.DataFrame:
    """Tendon force (N) per frame of ``motion`` (coordinates table, as ``io.read_storage``
    gives it) for each muscle with a column in ``excitations`` (normalised EMG on the same
    frames, e.g. from ``emg.process_emg(..., times=motion.index)``)."""
    names = [m for m in model.muscle_names if m in excitations.columns]
    unknown = [c for c in excitations.columns if c not in model.muscle_names]
    if unknown:
        raise InputError(f"excitations: column(s) {unknown} are not muscles of model "
                         f"'{model.name}'")
    times = motion.index.to_numpy(float)
    if not np.array_equal(excitations.index.to_numpy(float), times):
        raise InputError("excitations must be given on the motion's frames (resample them with "
                         "emg.resample(table, motion.index))")
    q = motion_coordinates(model, motion)
    lengths = np.array(compile_model(model).lengths.map(len(times))(q.T)).T
    forces = {}
    for name in names:
        j = model.muscle_names.index(name)
        muscle = model.muscles[j]
        forces[name] = _driven(muscle, times, lengths[:, j], excitations[name].to_numpy(float),
                               rtol, atol)
    return pd.DataFrame(forces, index=pd.Index(times, name="time"))


def _driven(muscle: Muscle, times, mt_length, excitation, rtol, atol) -> np.ndarray:
    """Tendon force (N) at ``times`` of one muscle driven along ``mt_length`` (m)."""
    a0 = max(float(excitation[0]), muscle.minimum_activation)
    start = solve_isometric_equilibrium([muscle], [[mt_length[0]]], [[a0]])
    if not start.converged.all():
        raise InputError(f"muscle '{muscle.name}' at t = {times[0]:g} s: "
                         + "; ".join(start.failures([muscle.name])))
    rhs, force = _functions(muscle)
    slope = lambda v: np.diff(v) / np.diff(times)  # noqa: E731
    pieces = np.vstack([excitation[:-1] - slope(excitation) * times[:-1], slope(excitation),
                        mt_length[:-1] - slope(mt_length) * times[:-1], slope(mt_length)])
    x0 = [a0, float(start.fiber_length[0, 0])]
    try:
        states = np.array(_integrator(muscle, tuple(times), rtol, atol)(x0=x0, u=pieces)["xf"])
    except RuntimeError as error:
        raise InputError(f"muscle '{muscle.name}': integration failed ({error})") from None
    states = np.column_stack([x0, states])
    return np.array(force.map(len(times))(states, mt_length[None, :])).ravel()


@functools.lru_cache(maxsize=64)
def _functions(muscle: Muscle) -> tuple[ca.Function, ca.Function]:
    """rhs(x = (a, l^M), e, l^MT) and tendon force(x, l^MT) of one muscle (CasADi)."""
    if curve_family(muscle).__name__.rsplit(".", 1)[-1] not in ("thelen2003", "millard2012"):
        raise ModelError(f"muscle '{muscle.name}': EMG-driven forces support Thelen2003 and "
                         "Millard2012 muscles only")
    if muscle.ignore_tendon_compliance:
        raise ModelError(f"muscle '{muscle.name}': EMG-driven forces need a compliant tendon")
    x, e, lmt = ca.SX.sym("x", 2), ca.SX.sym("e"), ca.SX.sym("lmt")
    adot = activation_rate_thelen(e, x[0], muscle.activation_time_constant,
                                  muscle.deactivation_time_constant, muscle.minimum_activation)
    rhs = ca.vertcat(adot, fiber_velocity(muscle, x[0], lmt, x[1]))
    return (ca.Function("driven_rhs", [x, e, lmt], [rhs]),
            ca.Function("driven_force", [x, lmt], [tendon_force(muscle, lmt, x[1])]))


@functools.lru_cache(maxsize=64)
def _integrator(muscle: Muscle, times: tuple, rtol: float, atol: float) -> ca.Function:
    """CVODES BDF over ``times`` with e and l^MT linear in t on each interval."""
    rhs, _ = _functions(muscle)
    x, t, u = ca.SX.sym("x", 2), ca.SX.sym("t"), ca.SX.sym("u", 4)
    dae = {"t": t, "x": x, "u": u, "ode": rhs(x, u[0] + u[1] * t, u[2] + u[3] * t)}
    return ca.integrator("driven", "cvodes", dae, times[0], list(times[1:]),
                         {"reltol": rtol, "abstol": atol, "max_num_steps": 20000})
