"""Muscle-driven forward simulation (seed 000 eq. 1–3): excitation → activation → contraction →
skeletal dynamics, integrated with a stiff, error-controlled method.

States: free coordinates q (rad, m), their speeds, and per muscle its activation and fibre
length (m; compliant tendon). Excitations are functions of time, tables (linear between
samples; a table must cover the simulated span, it is never extrapolated) or a ``.sto`` of
controls; muscles' excitations lie in 0..1. Initial fibre lengths default to isometric
equilibrium (zero fibre velocity) at the initial posture and activations. Coordinate limit
forces act where the model has them.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import casadi as ca
import numpy as np
import pandas as pd

from ..compile import compile_model
from ..dynamics import compile_dynamics, free_coordinates
from ..errors import InputError, SolverError
from ..io.storage import read_storage, write_storage
from ..model import Model
from ..muscle.equilibrium import solve_isometric_equilibrium
from ..native.batch import map_frames
from ..native.staged_geometry import staged_geometry
from ..path_checks import PathChecks, path_tables, trajectory_checks, with_path_message
from ..results import Result
from ..validation.excitations import check_excitation_table, check_excitation_values
from ..validation.paths import input_file
from ..validation.postures import check_ranges
from . import cvodes_adams, dormand_prince
from .muscle_ode import (
    check_supported,
    compliant_muscles,
    equations,
    muscle_driven_ode,
    state_names,
)

Excitations = Callable[[float], np.ndarray] | pd.DataFrame | str | Path


@dataclass(frozen=True)
class SimulationResult(Result):
    """``states`` per output time (OpenSim's column names: coordinates, ``<c>_u``,
    ``<m>.activation``, ``<m>.fiber_length``); ``muscles``: tendon force (N) per muscle, computed
    from the states when first asked for; ``message``: the integrator's report; ``backend``:
    ``"compiled-loop"`` (the integrator's loop and the right-hand side in C), ``"native"``
    (CasADi's or SciPy's integrator on the compiled right-hand side) or ``"vm"`` (on CasADi's
    virtual machine)."""

    states: pd.DataFrame
    success: bool
    report: str
    """The integrator's report."""
    tendon_forces: Callable[[np.ndarray], np.ndarray] = field(repr=False, compare=False)
    """States (K, S) -> tendon forces (K, M), N."""
    backend: str = "vm"
    model: Model | None = field(default=None, repr=False, compare=False)

    @functools.cached_property
    def path_checks(self) -> PathChecks | None:
        """Muscle paths that were impossible at output times (used as computed: the integrator
        cannot change them; :func:`~brachium.path_checks.trajectory_checks`), computed when
        first asked for (on a large model, the geometry's first build)."""
        return None if self.model is None else trajectory_checks(self.model, self.states)

    @property
    def message(self) -> str:
        """The integrator's report, then any impossible paths along the states."""
        return with_path_message(self.report, self.path_checks)

    @functools.cached_property
    def muscles(self) -> pd.DataFrame:
        columns = [name.replace(".activation", ".tendon_force") for name in self.states.columns
                   if name.endswith(".activation")]
        forces = self.tendon_forces(self.states.to_numpy())
        return pd.DataFrame(forces.reshape(len(self.states), -1), index=self.states.index,
                            columns=columns)

    def to_dataframe(self) -> pd.DataFrame:
        return self.states

    def tables(self) -> dict[str, pd.DataFrame]:
        return {"states": self.states, "muscles": self.muscles, **path_tables(self.path_checks)}

    def to_sto(self, path: str | Path) -> Path:
        """Write the states as an OpenSim ``.sto`` (radians)."""
        return write_storage(self.states, path, name="states", in_degrees=False)


def simulate(model: Model, excitations: Excitations, *, t_end: float, t_start: float = 0.0,
             initial: dict | None = None, step: float = 0.01, rtol: float = 1e-6,
             atol: float = 1e-8, method: str = "adams", excitation_floor: bool = True,
             jit: bool | None = None, reserves: dict[str, tuple[str, float]] | None = None
             ) -> SimulationResult:
    """Integrate from ``t_start`` to ``t_end`` (s); results every ``step`` s. ``initial`` may set
    ``q`` and ``qdot`` (free coordinates, rad), ``activation`` (per muscle) and ``fiber_length``
    (per compliant-tendon muscle, m); missing values: default coordinates, zero speeds, the
    excitation at ``t_start`` (floored at the minimum activation) and isometric equilibrium.

    ``method``: ``"adams"`` (CVODES, variable-order Adams with fixed-point iteration: no
    Jacobian, so it steps through the kinks that wrap onsets put in moment arms), ``"bdf"``
    (CVODES BDF with the exact Jacobian, for stiff models; where it fails the run is repeated
    with ``"adams"``), or a SciPy ``solve_ivp`` method (``"BDF"``, ``"LSODA"``, ``"RK45"``...);
    ``"RK45"`` with ``jit=True`` takes SciPy's Dormand–Prince steps in machine code
    (:mod:`.dormand_prince`: explicit, for non-stiff runs; where the right-hand side fails at a
    trial stage the step is shortened). With CVODES and the compiled RK45, excitations are
    exactly piecewise linear between the output times and a table's samples; a callable is
    sampled at the output times (SciPy methods call it at every step).
    ``excitation_floor=False`` integrates activation as OpenSim 4.6 does (excitation not
    clamped at the minimum activation; see ``activation_rate_thelen``). ``jit=True`` compiles
    the right-hand side to machine code (about a minute for arm26, once; cached on disk);
    ``jit=False`` keeps CasADi's virtual machine; the default takes the compiled right-hand side
    where the cache holds it for this model and these settings (:mod:`brachium.native.mode`;
    ``brachium cache warm MODEL --forward``).
    ``reserves``: coordinate actuators, ``{name: (coordinate, optimal force)}``, each adding
    control × optimal force (N·m or N, control unbounded) to a free coordinate; their controls
    come after the muscles' (a callable returns them last, a table names them)."""
    times = _output_times(t_start, t_end, step)
    for label, value in (("rtol", rtol), ("atol", atol)):
        if not (np.isfinite(value) and value > 0):
            raise InputError(f"{label} must be a positive number, got {value}")
    if method not in CVODES_METHODS + SCIPY_METHODS:
        raise InputError(f"method '{method}': expected one of {CVODES_METHODS + SCIPY_METHODS}")
    actuators = _reserve_actuators(model, reserves or {})
    excite, knots = _excitation_function(model, excitations, [name for name, _, _ in actuators],
                                         (t_start, t_end))
    first = excite(t_start)                     # checks the excitations before building
    _check_initial(model, initial or {})
    check_supported(model)
    jit = _use_compiled(jit, model, excitation_floor, actuators)
    compiled = _native(model, excitation_floor, actuators) if jit else None
    x0 = _initial_state(model, first[:len(model.muscles)], initial or {}, compiled)
    run = (model, excitation_floor, actuators, jit, rtol, atol)
    if method in CVODES_METHODS:
        y, success, message, backend = _cvodes(run, method, excite, knots, x0, times)
    elif method == "RK45" and jit:
        y, success, message = _compiled_rk45(run, excite, knots, x0, times)
        backend = "compiled-loop"
    else:
        y, success, message = _scipy(run, method, excite, x0, times)
        backend = "native" if jit else "vm"
    states = pd.DataFrame(y, index=pd.Index(times[:len(y)], name="time"), columns=state_names(model))
    return SimulationResult(states, success, message,
                            functools.partial(_tendon_forces, model, excitation_floor, actuators,
                                              jit), backend, model)


def _output_times(t_start: float, t_end: float, step: float) -> np.ndarray:
    """The output times t_start, t_start + step, ... up to t_end (s)."""
    for label, value in (("t_start", t_start), ("t_end", t_end), ("step", step)):
        if not np.isfinite(value):
            raise InputError(f"{label} must be a finite number of seconds, got {value}")
    if t_end <= t_start:
        raise InputError(f"t_end ({t_end:g} s) must be after t_start ({t_start:g} s)")
    if not step > 0:
        raise InputError(f"step must be > 0 s, got {step:g}")
    if step > t_end - t_start:
        raise InputError(f"step {step:g} s is longer than the simulation ({t_end - t_start:g} s)")
    count = int((t_end - t_start) / step) + 1
    if count > MAX_OUTPUT_TIMES:
        raise InputError(f"step {step:g} s makes {count:,} output times from {t_start:g} to "
                         f"{t_end:g} s; at most {MAX_OUTPUT_TIMES:,}")
    return np.arange(t_start, t_end + step / 2, step)


MAX_OUTPUT_TIMES = 1_000_000
"""Output times a simulation may have (a typo in ``step`` must not hang)."""


def _use_compiled(jit: bool | None, model: Model, excitation_floor: bool, actuators: tuple
                  ) -> bool:
    """Whether the run takes the compiled right-hand side: as ``jit`` says (where a compiler
    is there), by default where the cache already holds it."""
    from ..native import compiler
    from ..native.mode import jit_choice

    choice = jit_choice(jit)
    if choice is None:
        return compiler() is not None and _cached_library(model, excitation_floor, actuators)
    return choice and _native_available()


def _native_available() -> bool:
    """Whether a C compiler is there for ``jit=True`` (else a warning and the VM)."""
    from ..native import compiler, jit_fallback

    if compiler() is not None:
        return True
    jit_fallback("the forward simulation", "no C compiler (gcc, cc or clang) on PATH")
    return False


CVODES_METHODS = ("adams", "bdf")
SCIPY_METHODS = ("BDF", "Radau", "LSODA", "RK45", "RK23", "DOP853")


def _cvodes(run, method, excite, knots, x0, times):
    """States at ``times`` by CVODES, excitations piecewise linear on the output times and
    knots; Adams on a compiled right-hand side driven from C (:mod:`.cvodes_adams`) where it
    can be, else by CasADi's integrator; BDF falls back to Adams where it fails; where Adams
    fails, it goes on one interval at a time (restarted at each output time), and where that
    fails too, the states up to the last output time reached. (states (K, S), success: reached
    ``times[-1]``, message, backend)."""
    grid, pieces = _control_pieces(excite, knots, times)
    rows = np.searchsorted(grid, times[1:])
    model, floor, actuators, jit, rtol, atol = run
    backend = "native" if jit else "vm"
    if jit and method == "adams" and _compiled_loop_available():
        out, failure = cvodes_adams.integrate(_native_library(model, floor, actuators), grid,
                                              pieces, x0, rtol, atol, MAX_STEPS)
        if failure is None:
            return (np.vstack([x0, out[rows - 1]]), True,
                    f"CVODES adams: reached t = {times[-1]:g} s (compiled loop)", "compiled-loop")
        return (*_restarted(run, grid, pieces, x0, rows), backend)   # CasADi's would fail too
    try:
        out = np.array(_integrator(run, method, tuple(grid))(x0=x0, u=pieces)["xf"]).T
    except RuntimeError as error:
        if method == "bdf":
            y, success, message, backend = _cvodes(run, "adams", excite, knots, x0, times)
            return y, success, f"CVODES BDF failed ({_reason(error)}); Adams: {message}", backend
        return (*_restarted(run, grid, pieces, x0, rows), backend)
    return (np.vstack([x0, out[rows - 1]]), True, f"CVODES {method}: reached t = {times[-1]:g} s",
            backend)


def _compiled_loop_available() -> bool:
    """Whether CasADi's CVODES plugin is there for the compiled Adams loop (else a warning, and
    CasADi's integrator on the compiled right-hand side)."""
    if cvodes_adams.available():
        return True
    from ..native import jit_fallback

    jit_fallback("Adams", "CasADi's CVODES plugin libraries (" + ", ".join(cvodes_adams.PLUGIN)
                 + ") with the SUNDIALS 2.x interface were not found",
                 "CasADi's integrator on the compiled right-hand side (slower)")
    return False


def _control_pieces(excite, knots, times) -> tuple[np.ndarray, np.ndarray]:
    """The output times and knots within them (s), and the excitations as u = c0 + c1 t on
    each interval between them, linear between their samples: (grid, (c0; c1) per interval)."""
    from scipy.interpolate import interp1d

    grid = np.union1d(times, knots[(knots > times[0]) & (knots < times[-1])])
    values = (excite(grid) if isinstance(excite, interp1d)     # a table: all times at once
              else np.array([excite(t) for t in grid]))
    slope = np.diff(values, axis=0) / np.diff(grid)[:, None]
    return grid, np.hstack([values[:-1] - slope * grid[:-1, None], slope]).T


def _compiled_rk45(run, excite, knots, x0, times):
    """Compiled Dormand–Prince (:mod:`.dormand_prince`): (states, success, message)."""
    model, floor, actuators, _, rtol, atol = run
    grid, pieces = _control_pieces(excite, knots, times)
    return dormand_prince.integrate(_native_library(model, floor, actuators), grid, pieces, x0,
                                    times, rtol, atol, MAX_STEPS)


def _restarted(run, grid, pieces, x0, rows):
    """:func:`_cvodes_stepwise` as (states at the output times ``grid[rows]`` reached, success,
    message)."""
    y, message = _cvodes_stepwise(run, grid, pieces, x0)
    return np.vstack([x0, y[rows[rows <= len(y)] - 1]]), len(y) == len(grid) - 1, message


def _cvodes_stepwise(run, grid, pieces, x0):
    """Adams over one grid interval at a time, until one fails: (states at the grid times
    reached after the first, message)."""
    step = _integrator(run, "adams", None)
    x, reached = x0, []
    for k in range(len(grid) - 1):
        try:
            x = np.array(step(x0=x, p=[grid[k], grid[k + 1] - grid[k]], u=pieces[:, k])["xf"])
        except RuntimeError as error:
            return (np.array(reached).reshape(-1, len(x0)),
                    f"CVODES Adams stopped between t = {grid[k]:g} and {grid[k + 1]:g} s "
                    f"({_reason(error)}): the motion may be stuck at a kink of a muscle path "
                    "(wrap onset); results up to there")
        reached.append(x.ravel())
    return np.array(reached), (f"CVODES Adams: reached t = {grid[-1]:g} s one interval at a "
                               "time (restarted at each output time)")


def _reason(error: RuntimeError) -> str:
    return str(error).strip().splitlines()[-1].split(": ", 1)[-1]


MAX_STEPS = 2000
"""Steps allowed per output interval (CVODES, the compiled RK45)."""


@functools.lru_cache(maxsize=16)
def _integrator(run, method: str, grid: tuple | None) -> ca.Function:
    """CVODES over ``grid`` (s) with controls u = c0 + c1 t on each interval; ``grid`` None:
    over one interval [p0, p0 + p1] (time scaled to [0, 1])."""
    model, floor, actuators, jit, rtol, atol = run
    system = muscle_driven_ode(model, floor, actuators)
    n_x, n_u = system.rhs.nnz_in(0), system.rhs.nnz_in(1)
    symbol = ca.MX.sym if jit else ca.SX.sym
    rhs = _native_rhs(model, floor, actuators) if jit else system.rhs
    x, t, u, p = symbol("x", n_x), symbol("t"), symbol("u", 2 * n_u), symbol("p", 2)
    options = {"reltol": rtol, "abstol": atol, "max_num_steps": MAX_STEPS,
               "disable_internal_warnings": True,
               "linear_multistep_method": method,
               "nonlinear_solver_iteration": "functional" if method == "adams" else "newton"}
    if grid is None:
        time = p[0] + p[1] * t
        dae = {"t": t, "x": x, "u": u, "p": p,
               "ode": p[1] * rhs(x, u[:n_u] + u[n_u:] * time)}
        return ca.integrator("forward_step", "cvodes", dae, 0.0, 1.0, options)
    dae = {"t": t, "x": x, "u": u, "ode": rhs(x, u[:n_u] + u[n_u:] * t)}
    return ca.integrator("forward", "cvodes", dae, grid[0], list(grid[1:]), options)


def _scipy(run, method, excite, x0, times):
    """States at ``times`` by SciPy's ``solve_ivp`` (partial where it stops early)."""
    from scipy.integrate import solve_ivp

    model, floor, actuators, jit, rtol, atol = run
    system = muscle_driven_ode(model, floor, actuators)
    rhs = _native_rhs(model, floor, actuators) if jit else system.rhs
    options = {}
    if method in ("BDF", "Radau", "LSODA") and not jit:
        exact = _jacobian(model, floor, actuators)
        options["jac"] = lambda t, x: np.array(exact(x, excite(t)))
    solution = solve_ivp(lambda t, x: np.array(rhs(x, excite(t))).ravel(),
                         (times[0], times[-1]), x0, method=method, t_eval=times, rtol=rtol,
                         atol=atol, **options)
    return solution.y.T, bool(solution.success), solution.message


def _reserve_actuators(model: Model, reserves: dict) -> tuple[tuple[str, str, float], ...]:
    free = free_coordinates(model)
    for name, (coordinate, _) in reserves.items():
        if coordinate not in free:
            raise InputError(f"reserve '{name}': '{coordinate}' is not a free coordinate of "
                             f"model '{model.name}' ({free})")
    return tuple((name, coordinate, float(force)) for name, (coordinate, force) in reserves.items())


@functools.lru_cache(maxsize=8)
def _jacobian(model: Model, excitation_floor: bool, actuators: tuple) -> ca.Function:
    """d rhs / dx for SciPy's implicit methods (CVODES derives its own)."""
    rhs = muscle_driven_ode(model, excitation_floor, actuators).rhs
    x, u = ca.SX.sym("x", rhs.nnz_in(0)), ca.SX.sym("u", rhs.nnz_in(1))
    return ca.Function("rhs_jacobian", [x, u], [ca.jacobian(rhs(x, u), x)], {"cse": True})


def _native_rhs(model: Model, excitation_floor: bool, actuators: tuple):
    """(x, u) -> ẋ, compiled (:func:`_native`)."""
    compiled = _native(model, excitation_floor, actuators)
    return lambda x, u: compiled(x, u)[0]


@functools.lru_cache(maxsize=8)
def _native(model: Model, excitation_floor: bool, actuators: tuple) -> ca.Function:
    """(x, u) -> (ẋ, tendon forces (N), muscle-tendon lengths (m)) as compiled C, wraps and
    later wrap passes behind branches (:mod:`..staged_geometry`); the tendon forces give a
    ``jit=True`` run's output table, the lengths its initial equilibrium (neither depends on
    u)."""
    library = _native_library(model, excitation_floor, actuators)
    return ca.external("rhs", str(library), {"enable_fd": True})


@functools.lru_cache(maxsize=8)
def _native_library(model: Model, excitation_floor: bool, actuators: tuple) -> Path:
    """The shared library of :func:`_native`'s function ``rhs``; a later process finds it from
    the model and settings without building the expressions (:func:`.native.cache.remembered`)."""
    from ..native.cache import recorded_library, remembered

    def build():
        library = _build_native_library(model, excitation_floor, actuators)
        return library, {"entry": library.stem}

    return remembered(RHS_INDEX, _rhs_key(model, excitation_floor, actuators),
                      lambda record: recorded_library(record["entry"]), build)


def _cached_library(model: Model, excitation_floor: bool, actuators: tuple) -> bool:
    """Whether the cache holds :func:`_native_library` for this model and these settings."""
    from ..native.cache import recalled, recorded_library

    return recalled(RHS_INDEX, _rhs_key(model, excitation_floor, actuators),
                    lambda record: recorded_library(record["entry"])) is not None


RHS_INDEX = "rhs_index"


def _rhs_key(model: Model, excitation_floor: bool, actuators: tuple) -> str:
    from ..native.cache import digest, source_digest

    return digest(repr((model, excitation_floor, actuators)), source_digest())


def _build_native_library(model: Model, excitation_floor: bool, actuators: tuple) -> Path:
    from ..native import native_library

    system = muscle_driven_ode(model, excitation_floor, actuators)
    x_mx, u_mx = ca.MX.sym("x", system.rhs.nnz_in(0)), ca.MX.sym("u", system.rhs.nnz_in(1))
    if not model.muscles:
        return native_library(ca.Function("rhs", [x_mx, u_mx], [system.rhs(x_mx, u_mx),
                                                                 ca.MX(0, 1), ca.MX(0, 1)]))
    names = free_coordinates(model)
    shape = (len(model.muscles), len(names))
    x, u = ca.SX.sym("x", x_mx.shape[0]), ca.SX.sym("u", u_mx.shape[0])
    lengths, jacobian = ca.SX.sym("l", shape[0]), ca.SX.sym("dl_dq", *shape)
    xdot, tendon, _ = equations(model, excitation_floor, actuators, False, x, u, lengths,
                                 jacobian)
    given = ca.Function("rhs_of_geometry", [x, u, lengths, jacobian], [xdot, tendon],
                        {"cse": True})
    geometry = staged_geometry(model, names)(x_mx[:len(names)])
    return native_library(ca.Function("rhs", [x_mx, u_mx],
                                      [*given(x_mx, u_mx, *geometry), geometry[0]]))


def _tendon_forces(model: Model, excitation_floor: bool, actuators: tuple, jit: bool,
                   y: np.ndarray) -> np.ndarray:
    """Tendon forces (K, M), N, at the states ``y`` (K, S): by the compiled right-hand side's
    second output where ``jit``, else by the virtual machine."""
    if not (jit and len(y) and model.muscles):
        return map_frames(muscle_driven_ode(model, excitation_floor, actuators).tendon, y)[0][:, :, 0]
    compiled = _native(model, excitation_floor, actuators).map(len(y))
    return np.array(compiled(y.T, np.zeros((compiled.size1_in(1), len(y))))[1]).T


def _excitation_function(model: Model, excitations: Excitations, reserves=(),
                         span: tuple[float, float] | None = None
                         ) -> tuple[Callable[[float], np.ndarray], np.ndarray]:
    """The excitations as f(t) -> (muscles + reserves,), and a table's sample times (s); a
    table must cover ``span`` (s; None: its own), and every value is checked
    (:mod:`brachium.validation.excitations`)."""
    muscles, reserves = model.muscle_names, list(reserves)
    if callable(excitations) and not isinstance(excitations, pd.DataFrame):
        def checked(t):
            try:
                value = np.asarray(excitations(t), float).ravel()
            except (TypeError, ValueError) as error:
                raise InputError(f"excitations({t:g}) did not give numbers ({error})") from None
            return check_excitation_values(t, value, muscles, reserves)
        return checked, np.zeros(0)
    table = (read_storage(input_file(excitations, "excitations"))
             if isinstance(excitations, str | Path) else excitations)
    table = check_excitation_table(table, muscles, reserves, span)
    from scipy.interpolate import interp1d

    values, knots = table[muscles + reserves].to_numpy(float), table.index.to_numpy(float)
    return interp1d(knots, values, axis=0, bounds_error=False,
                    fill_value=(values[0], values[-1]), assume_sorted=True), knots


def _initial_state(model, excitation, initial, compiled: ca.Function | None = None
                   ) -> np.ndarray:
    """x0 of ``simulate``: ``initial``'s values, defaults for the rest (fibre lengths by
    isometric equilibrium, with the muscle-tendon lengths from ``compiled``, :func:`_native`,
    where given)."""
    names = free_coordinates(model)
    muscles = model.muscles
    q = np.asarray(initial.get("q", [model.coordinate(c).default_value for c in names]), float)
    qdot = np.asarray(initial.get("qdot", np.zeros(len(names))), float)
    floor = np.array([mu.minimum_activation for mu in muscles])
    a = np.asarray(initial.get("activation", np.maximum(excitation, floor)), float)
    compliant = compliant_muscles(model)
    if "fiber_length" in initial or not compliant:
        lm = np.asarray(initial.get("fiber_length", []), float)
    else:
        lengths = _muscle_lengths(model, q, a, compiled)
        state = solve_isometric_equilibrium(list(muscles), lengths, a.reshape(1, -1),
                                            compiled=True)
        if not state.converged.all():
            raise SolverError("initial fibre equilibrium: "
                              + "; ".join(state.failures(model.muscle_names)))
        lm = state.fiber_length.ravel()[compliant]
    return np.concatenate([q, qdot, a, lm])


def _muscle_lengths(model, q, activation, compiled: ca.Function | None) -> np.ndarray:
    """Muscle-tendon lengths (1, M), m, at free coordinates ``q``: by ``compiled``'s third
    output (at any fibre lengths) where given, else by the virtual machine."""
    if compiled is None:
        full = compile_dynamics(model).full_coordinates(model, q)
        return np.array(compile_model(model).lengths(full[0])).reshape(1, -1)
    fibres = [model.muscles[i].optimal_fiber_length for i in compliant_muscles(model)]
    x = np.concatenate([q, np.zeros_like(q), activation, fibres])
    return compiled(x, np.zeros(compiled.size1_in(1)))[2].full().reshape(1, -1)


def _check_initial(model: Model, initial: dict) -> None:
    """``initial``'s keys and sizes, finite values, coordinates (given or default) within their
    ranges, activations in 0..1 and fibre lengths positive."""
    names = free_coordinates(model)
    sizes = {"q": len(names), "qdot": len(names), "activation": len(model.muscles),
             "fiber_length": len(compliant_muscles(model))}
    unknown = set(initial) - set(sizes)
    if unknown:
        raise InputError(f"initial: unknown key(s) {sorted(unknown)}; expected {list(sizes)}")
    for label, value in initial.items():
        if np.size(value) != sizes[label]:
            raise InputError(f"initial['{label}'] has {np.size(value)} values, expected "
                             f"{sizes[label]}")
        if not np.all(np.isfinite(np.asarray(value, float))):
            raise InputError(f"initial['{label}'] must be finite, got {np.asarray(value)}")
    q = np.asarray(initial.get("q", [model.coordinate(c).default_value for c in names]), float)
    full = np.array([c.default_value for c in model.coordinates])
    full[[model.coordinate_index(c) for c in names]] = q
    what = "initial['q']" if "q" in initial else "initial posture (the coordinates' default_value)"
    check_ranges(model, full[None, :], what)
    activation = np.asarray(initial.get("activation", []), float)
    if np.any((activation < 0) | (activation > 1)):
        j = int(np.argmax((activation < 0) | (activation > 1)))
        raise InputError(f"initial['activation'] of muscle '{model.muscle_names[j]}' is "
                         f"{activation[j]:g}; activations lie in 0..1")
    if np.any(np.asarray(initial.get("fiber_length", []), float) <= 0):
        raise InputError("initial['fiber_length'] must be > 0 m")
