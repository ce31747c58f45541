"""EMG-driven muscle forces (seed 001's F^EMG): excitation → activation dynamics → contraction
dynamics along the measured muscle–tendon lengths l^MT(t) of a motion.

The muscles are independent and integrated together as one ODE, with l^MT and the excitation
linear between the motion's frames. States: activation and fibre length per muscle (compliant
tendon; initial fibre length by isometric equilibrium at the first frame, initial activation the
first excitation floored at the minimum activation). Integrated by CVODES BDF with the exact
Jacobian (small, and smooth in time once l^MT is given). Thelen 2003 and Millard 2012 muscles
with elastic tendons.
"""

from __future__ import annotations

import functools

import casadi as ca
import numpy as np
import pandas as pd

from ..analysis.geometry import evaluate_geometry
from ..compile import compile_model
from ..errors import InputError, ModelError, SolverError
from ..model import Model, Muscle
from ..validation.emg import check_normalised_emg
from ..validation.motion import motion_coordinates
from ..validation.tables import as_table, check_finite
from .activation import activation_rate
from .contraction import fiber_velocity, tendon_force
from .equilibrium import solve_isometric_equilibrium
from .families import curve_family


def emg_driven_forces(model: Model, motion: pd.DataFrame, excitations: pd.DataFrame, *,
                      rtol: float = 1e-6, atol: float = 1e-9, check_range: bool = True
                      ) -> pd.DataFrame:
    """Tendon force (N) per frame of ``motion`` (coordinates table, as ``io.read_storage``
    gives it) for each muscle with a column in ``excitations`` (normalised EMG, 0..1, on the
    same frames, e.g. from ``emg.process_emg(..., times=motion.index)``); impossible paths along
    the motion are repaired first (:mod:`brachium.path_checks`, one warning per muscle)."""
    q = motion_coordinates(model, motion, check_range=check_range)
    times = motion.index.to_numpy(float)
    excitations = as_table(excitations, "excitations")
    if not np.array_equal(excitations.index.to_numpy(float), times):
        raise InputError("excitations must be given on the motion's frames (resample them with "
                         "emg.resample(table, motion.index))")
    excitations = check_normalised_emg(model, excitations, times, "excitations")
    check_finite(excitations, "excitations")
    names = [m for m in model.muscle_names if m in excitations.columns]
    columns = [model.muscle_names.index(n) for n in names]
    lengths = evaluate_geometry(compile_model(model), q, with_moment_arms=False)[:, columns]
    muscles = tuple(model.muscles[j] for j in columns)
    forces = _driven(muscles, times, lengths, excitations[names].to_numpy(float), rtol, atol)
    return pd.DataFrame(forces, index=pd.Index(times, name="time"), columns=names)


def _driven(muscles: tuple[Muscle, ...], times, mt_length, excitation, rtol, atol):
    """Tendon forces (N, frames x muscles) of ``muscles`` driven along ``mt_length`` (m)."""
    a0 = np.maximum(excitation[0], [m.minimum_activation for m in muscles])
    start = solve_isometric_equilibrium(list(muscles), mt_length[:1], a0[None, :])
    if not start.converged.all():
        raise SolverError(f"EMG-driven muscles at t = {times[0]:g} s: "
                         + "; ".join(start.failures([m.name for m in muscles])))
    _, force = _functions(muscles)
    slope = lambda v: np.diff(v, axis=0) / np.diff(times)[:, None]  # noqa: E731
    pieces = np.hstack([excitation[:-1] - slope(excitation) * times[:-1, None], slope(excitation),
                        mt_length[:-1] - slope(mt_length) * times[:-1, None], slope(mt_length)]).T
    x0 = np.concatenate([a0, start.fiber_length[0]])
    try:
        states = np.array(_integrator(muscles, tuple(times), rtol, atol)(x0=x0, u=pieces)["xf"])
    except RuntimeError as error:
        raise SolverError(f"EMG-driven muscles {[m.name for m in muscles]}: integration failed "
                         f"({error})") from None
    states = np.column_stack([x0, states])
    return np.array(force.map(len(times))(states, mt_length.T)).T


@functools.lru_cache(maxsize=16)
def _functions(muscles: tuple[Muscle, ...]) -> tuple[ca.Function, ca.Function]:
    """rhs(x = (activations, fibre lengths), e, l^MT) and tendon forces(x, l^MT) (CasADi)."""
    for muscle in muscles:
        family = curve_family(muscle).__name__.rsplit(".", 1)[-1]
        if family not in ("thelen2003", "thelen2003_deprecated", "millard2012"):
            raise ModelError(f"muscle '{muscle.name}': EMG-driven forces support Thelen2003 "
                             "(also OpenSim 2.x's) and Millard2012 muscles only")
        if muscle.ignore_tendon_compliance:
            raise ModelError(f"muscle '{muscle.name}': EMG-driven forces need a compliant tendon")
    k = len(muscles)
    x, e, lmt = ca.SX.sym("x", 2 * k), ca.SX.sym("e", k), ca.SX.sym("lmt", k)
    a, lm = x[:k], x[k:]
    adot = [activation_rate(m, e[i], a[i]) for i, m in enumerate(muscles)]
    lmdot = [fiber_velocity(m, a[i], lmt[i], lm[i]) for i, m in enumerate(muscles)]
    tendon = [tendon_force(m, lmt[i], lm[i]) for i, m in enumerate(muscles)]
    return (ca.Function("driven_rhs", [x, e, lmt], [ca.vertcat(*adot, *lmdot)]),
            ca.Function("driven_force", [x, lmt], [ca.vertcat(*tendon)]))


@functools.lru_cache(maxsize=16)
def _integrator(muscles: tuple[Muscle, ...], times: tuple, rtol: float, atol: float
                ) -> ca.Function:
    """CVODES BDF over ``times`` with e and l^MT linear in t on each interval."""
    rhs, _ = _functions(muscles)
    k = len(muscles)
    x, t, u = ca.SX.sym("x", 2 * k), ca.SX.sym("t"), ca.SX.sym("u", 4 * k)
    e, lmt = u[:k] + u[k:2 * k] * t, u[2 * k:3 * k] + u[3 * k:] * t
    dae = {"t": t, "x": x, "u": u, "ode": rhs(x, e, lmt)}
    return ca.integrator("driven", "cvodes", dae, times[0], list(times[1:]),
                         {"reltol": rtol, "abstol": atol, "max_num_steps": 20000,
                          "disable_internal_warnings": True})
