"""Muscle-driven forward simulation (seed 000 eq. 1–3): excitation → activation → contraction →
skeletal dynamics, integrated with a stiff, error-controlled method.

States: free coordinates q (rad, m), their speeds, and per muscle its activation and fibre
length (m; compliant tendon). Excitations are functions of time, tables (linear between
samples, held at the ends) or a ``.sto`` of controls. Initial fibre lengths default to isometric
equilibrium (zero fibre velocity) at the initial posture and activations. Coordinate limit
forces act where the model has them.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np
import pandas as pd
from scipy.integrate import solve_ivp
from scipy.interpolate import interp1d

from ..compile import compile_model
from ..dynamics import compile_dynamics, free_coordinates, full_coordinate_vector
from ..errors import InputError, ModelError
from ..io.storage import read_storage, write_storage
from ..model import Model, Muscle
from ..muscle.activation import activation_rate_thelen
from ..muscle.contraction import fiber_velocity
from ..muscle.equilibrium import solve_isometric_equilibrium
from ..muscle.families import curve_family
from ..muscle.pennation import fiber_length_along_tendon

Excitations = Callable[[float], np.ndarray] | pd.DataFrame | str | Path
FIRST_ORDER_ACTIVATION = ("thelen2003", "millard2012")


@dataclass(frozen=True)
class SimulationResult:
    """``states`` per output time (OpenSim's column names: coordinates, ``<c>_u``,
    ``<m>.activation``, ``<m>.fiber_length``); ``muscles``: tendon force (N) per muscle;
    ``message``: the integrator's report."""

    states: pd.DataFrame
    muscles: pd.DataFrame
    success: bool
    message: str

    def to_sto(self, path: str | Path) -> Path:
        """Write the states as an OpenSim ``.sto`` (radians)."""
        return write_storage(self.states, path, name="states", in_degrees=False)


@dataclass(frozen=True)
class _System:
    rhs: ca.Function           # (x, u) -> dx/dt
    jacobian: ca.Function      # (x, u) -> d rhs / dx
    tendon: ca.Function        # x -> tendon forces (M)
    names: list[str]


def simulate(model: Model, excitations: Excitations, *, t_end: float, t_start: float = 0.0,
             initial: dict | None = None, step: float = 0.01, rtol: float = 1e-6,
             atol: float = 1e-8, method: str = "BDF", excitation_floor: bool = True,
             jit: bool = False, reserves: dict[str, tuple[str, float]] | None = None
             ) -> SimulationResult:
    """Integrate from ``t_start`` to ``t_end`` (s); results every ``step`` s. ``initial`` may set
    ``q`` and ``qdot`` (free coordinates, rad), ``activation`` and ``fiber_length`` (per muscle,
    m); missing values: default coordinates, zero speeds, the excitation at ``t_start`` (floored
    at the minimum activation) and isometric equilibrium. ``excitation_floor=False`` integrates
    activation as OpenSim 4.6 does (excitation not clamped at the minimum activation, so the
    activation state may fall below it; see ``activation_rate_thelen``). ``jit=True`` compiles
    the right-hand side to machine code (about a minute for arm26, once; cached on disk) and lets
    the integrator difference it for its Jacobian (compiling the exact Jacobian takes minutes).
    ``reserves``: coordinate actuators, ``{name: (coordinate, optimal force)}``, each adding
    control × optimal force (N·m or N, control unbounded) to a free coordinate; their controls
    come after the muscles' (a callable returns them last, a table names them)."""
    if t_end <= t_start:
        raise InputError(f"t_end ({t_end}) must be after t_start ({t_start})")
    actuators = _reserve_actuators(model, reserves or {})
    excite = _excitation_function(model, excitations, [name for name, _, _ in actuators])
    first = excite(t_start)                     # checks the excitations before building
    _check_initial(model, initial or {})
    system = _system(model, excitation_floor, actuators)
    x0 = _initial_state(model, first[:len(model.muscles)], initial or {})
    times = np.arange(t_start, t_end + step / 2, step)
    rhs = _native_rhs(model, excitation_floor, actuators) if jit else system.rhs
    jacobian = None if jit else (lambda t, x: np.array(system.jacobian(x, excite(t))))
    solution = solve_ivp(lambda t, x: np.array(rhs(x, excite(t))).ravel(),
                         (t_start, times[-1]), x0, method=method, t_eval=times, rtol=rtol,
                         atol=atol, jac=jacobian)
    states = pd.DataFrame(solution.y.T, index=pd.Index(solution.t, name="time"),
                          columns=system.names)
    tendon = np.array(system.tendon.map(len(solution.t))(solution.y)).T
    muscles = pd.DataFrame(tendon.reshape(len(solution.t), -1), index=states.index,
                           columns=[f"{m.name}.tendon_force" for m in model.muscles])
    return SimulationResult(states, muscles, bool(solution.success), solution.message)


def _reserve_actuators(model: Model, reserves: dict) -> tuple[tuple[str, str, float], ...]:
    free = free_coordinates(model)
    for name, (coordinate, _) in reserves.items():
        if coordinate not in free:
            raise InputError(f"reserve '{name}': '{coordinate}' is not a free coordinate of "
                             f"model '{model.name}' ({free})")
    return tuple((name, coordinate, float(force)) for name, (coordinate, force) in reserves.items())


@functools.lru_cache(maxsize=8)
def _system(model: Model, excitation_floor: bool = True, actuators: tuple = ()) -> _System:
    """The ODE of ``model`` as CasADi functions (built once per model and activation setting)."""
    for muscle in model.muscles:
        if curve_family(muscle).__name__.rsplit(".", 1)[-1] not in FIRST_ORDER_ACTIVATION:
            raise ModelError(f"muscle '{muscle.name}': forward simulation supports Thelen2003 and "
                             "Millard2012 muscles (first-order activation dynamics) only")
        if muscle.ignore_tendon_compliance:
            raise ModelError(f"muscle '{muscle.name}': rigid-tendon muscles are not supported by "
                             "forward simulation yet")
    dynamics = compile_dynamics(model)
    names = free_coordinates(model)
    n, m = len(names), len(model.muscles)
    x, u = ca.SX.sym("x", 2 * n + 2 * m), ca.SX.sym("u", m + len(actuators))
    q, qdot, a, lm = x[:n], x[n:2 * n], x[2 * n:2 * n + m], x[2 * n + m:]
    full_q = full_coordinate_vector(model, names, q)
    lengths = compile_model(model).lengths(full_q) if m else ca.SX(0, 1)
    muscles = list(enumerate(model.muscles))
    tendon = _column([_tendon_force(mu, lengths[i], lm[i]) for i, mu in muscles])
    tau = -ca.mtimes(ca.jacobian(lengths, q).T, tendon) + dynamics.limit_forces(q, qdot)
    for k, (_, coordinate, force) in enumerate(actuators):
        tau[names.index(coordinate)] += force * u[m + k]
    qddot = dynamics.forward(q, qdot, tau)
    adot = _column([activation_rate_thelen(u[i], a[i], mu.activation_time_constant,
                                           mu.deactivation_time_constant, mu.minimum_activation,
                                           excitation_floor)
                    for i, mu in muscles])
    lmdot = _column([fiber_velocity(mu, a[i], lengths[i], lm[i]) for i, mu in muscles])
    rhs = ca.vertcat(qdot, qddot, adot, lmdot)
    opts = {"cse": True}
    labels = (names + [f"{c}_u" for c in names] + [f"{mu.name}.activation" for mu in model.muscles]
              + [f"{mu.name}.fiber_length" for mu in model.muscles])
    return _System(ca.Function("rhs", [x, u], [rhs], opts),
                   ca.Function("rhs_jacobian", [x, u], [ca.jacobian(rhs, x)], opts),
                   ca.Function("tendon", [x], [tendon], opts),
                   labels)


@functools.lru_cache(maxsize=8)
def _native_rhs(model: Model, excitation_floor: bool, actuators: tuple) -> ca.Function:
    from ..native import native

    return native(_system(model, excitation_floor, actuators).rhs)


def _column(entries) -> ca.SX:
    return ca.vertcat(ca.SX(0, 1), *entries)


def _tendon_force(muscle: Muscle, mt_length, fiber_length):
    family = curve_family(muscle)
    width = muscle.optimal_fiber_length * np.sin(muscle.pennation_angle_at_optimal)
    along = fiber_length_along_tendon(fiber_length, width)
    strain = (mt_length - along) / muscle.tendon_slack_length - 1.0
    return muscle.max_isometric_force * family.tendon_force_length(strain, muscle.curves)


def _excitation_function(model: Model, excitations: Excitations, reserves=()
                         ) -> Callable[[float], np.ndarray]:
    names = model.muscle_names + list(reserves)
    if callable(excitations) and not isinstance(excitations, pd.DataFrame):
        def checked(t):
            value = np.asarray(excitations(t), float).ravel()
            if value.shape != (len(names),):
                raise InputError(f"excitations({t}) gave {value.shape[0]} values for "
                                 f"{len(names)} muscles and reserves {names}")
            return value
        return checked
    table = excitations if isinstance(excitations, pd.DataFrame) else read_storage(excitations)
    missing = [n for n in names if n not in table.columns]
    if missing:
        raise InputError(f"excitations: no column for muscle(s) or reserve(s) {missing} (columns "
                         f"{list(table.columns)})")
    values = table[names].to_numpy(float)
    return interp1d(table.index.to_numpy(float), values, axis=0, bounds_error=False,
                    fill_value=(values[0], values[-1]), assume_sorted=True)


def _initial_state(model, excitation, initial) -> np.ndarray:
    names = free_coordinates(model)
    muscles = model.muscles
    q = np.asarray(initial.get("q", [model.coordinate(c).default_value for c in names]), float)
    qdot = np.asarray(initial.get("qdot", np.zeros(len(names))), float)
    floor = np.array([mu.minimum_activation for mu in muscles])
    a = np.asarray(initial.get("activation", np.maximum(excitation, floor)), float)
    if "fiber_length" in initial or not muscles:
        lm = np.asarray(initial.get("fiber_length", []), float)
    else:
        full = compile_dynamics(model).full_coordinates(model, q)
        lengths = np.array(compile_model(model).lengths(full[0])).reshape(1, -1)
        state = solve_isometric_equilibrium(list(muscles), lengths, a.reshape(1, -1))
        if not state.converged.all():
            raise InputError("initial state: " + "; ".join(state.failures(model.muscle_names)))
        lm = state.fiber_length.ravel()
    return np.concatenate([q, qdot, a, lm])


def _check_initial(model: Model, initial: dict) -> None:
    sizes = {"q": len(free_coordinates(model)), "qdot": len(free_coordinates(model)),
             "activation": len(model.muscles), "fiber_length": len(model.muscles)}
    unknown = set(initial) - set(sizes)
    if unknown:
        raise InputError(f"initial: unknown key(s) {sorted(unknown)}; expected {list(sizes)}")
    for label, value in initial.items():
        if np.size(value) != sizes[label]:
            raise InputError(f"initial['{label}'] has {np.size(value)} values, expected "
                             f"{sizes[label]}")

