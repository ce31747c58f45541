"""The muscle-driven ODE of a model (seed 000 eq. 1–3) as CasADi functions: what forward
simulation integrates and optimal control collocates.

States x = (q, q̇ of the free coordinates, activations, fibre lengths of the compliant-tendon
muscles); controls u = (excitations, actuator controls[, normalised fibre velocities]).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import casadi as ca

from ..compile import compile_model
from ..dynamics import compile_dynamics, free_coordinates, full_coordinate_vector
from ..errors import ModelError
from ..model import Model
from ..muscle.activation import activation_rate
from ..muscle.contraction import fiber_force_residual, fiber_velocity, rigid_tendon_force, tendon_force
from ..muscle.families import curve_family

FIRST_ORDER_ACTIVATION = ("thelen2003", "millard2012", "degroote2016", "thelen2003_deprecated")
"""Curve families whose activation forward simulation and optimal control support."""


@dataclass(frozen=True)
class MuscleDrivenODE:
    """ẋ = rhs(x, u) of one model, built once per model and setting.

    ``rhs``: (x, u) -> ẋ; ``tendon``: x -> tendon forces (N, one per muscle); ``state_names``:
    OpenSim-style labels of x (``q``, ``q_u``, ``<muscle>.activation``,
    ``<muscle>.fiber_length``); ``residual`` (implicit form only): (x, u) -> the compliant
    muscles' fibre force balance, to be held at zero; ``compliant``: indices of the muscles
    with a fibre-length state; ``coordinates``: the free coordinates, in x's order."""

    rhs: ca.Function
    tendon: ca.Function
    state_names: list[str]
    residual: ca.Function | None = None
    compliant: tuple[int, ...] = ()
    coordinates: tuple[str, ...] = ()


@functools.lru_cache(maxsize=8)
def muscle_driven_ode(model: Model, excitation_floor: bool = True, actuators: tuple = (),
                      implicit: bool = False) -> MuscleDrivenODE:
    """The ODE of ``model`` as CasADi functions (built once per model and activation setting):
    x = (q, q̇, activations, fibre lengths of the compliant-tendon muscles), u = (excitations,
    actuator controls). ``implicit`` (optimal control): u also holds each compliant muscle's
    normalised fibre velocity, the fibre lengths' derivative, and ``residual`` its force
    balance (:func:`fiber_force_residual`), to be held at zero."""
    check_supported(model)
    names = free_coordinates(model)
    n, m, c = len(names), len(model.muscles), len(compliant_muscles(model))
    x, u = ca.SX.sym("x", 2 * n + m + c), ca.SX.sym("u", _controls(model, actuators, implicit))
    q = x[:n]
    lengths = (compile_model(model).lengths(full_coordinate_vector(model, names, q)) if m
               else ca.SX(0, 1))
    xdot, tendon, residual = equations(model, excitation_floor, actuators, implicit, x, u,
                                       lengths, ca.jacobian(lengths, q))
    opts = {"cse": True}
    labels = state_names(model)
    if implicit:
        residual = ca.Function("fiber_force_balance", [x, u], [residual], opts)
    return MuscleDrivenODE(ca.Function("rhs", [x, u], [xdot], opts),
                           ca.Function("tendon", [x], [tendon], opts), labels, residual,
                           tuple(compliant_muscles(model)), tuple(names))


def _controls(model: Model, actuators: tuple, implicit: bool) -> int:
    """Number of controls: excitations, actuator controls, (implicit) fibre velocities."""
    return len(model.muscles) + len(actuators) + (len(compliant_muscles(model)) if implicit else 0)


def equations(model, excitation_floor, actuators, implicit, x, u, lengths, jacobian):
    """(ẋ, tendon forces (N), fibre force balance or None) of states ``x`` and controls ``u``,
    given the muscle-tendon ``lengths`` (m) and their Jacobian dl/dq (``jacobian``, M x N)."""
    dynamics = compile_dynamics(model)
    compliant = compliant_muscles(model)
    n, m, k = len(dynamics.coordinates), len(model.muscles), len(actuators)
    q, qdot, a, lm = x[:n], x[n:2 * n], x[2 * n:2 * n + m], x[2 * n + m:]
    speeds = ca.mtimes(jacobian, qdot)
    fibre = {i: lm[j] for j, i in enumerate(compliant)}
    tendon = _column([tendon_force(mu, lengths[i], fibre[i]) if i in fibre else
                      rigid_tendon_force(mu, a[i], lengths[i], speeds[i])
                      for i, mu in enumerate(model.muscles)])
    tau = -ca.mtimes(jacobian.T, tendon) + dynamics.limit_forces(q, qdot)
    for j, (_, coordinate, force) in enumerate(actuators):
        tau[dynamics.coordinates.index(coordinate)] += force * u[m + j]
    qddot = dynamics.forward(q, qdot, tau)
    adot = _column([activation_rate(mu, u[i], a[i], excitation_floor)
                    for i, mu in enumerate(model.muscles)])
    muscles = [model.muscles[i] for i in compliant]
    velocity = u[m + k:]
    residual = None
    if implicit:
        lmdot = _column([velocity[j] * curve_family(mu).velocity_unit(mu)
                         for j, mu in enumerate(muscles)])
        residual = _column([fiber_force_residual(mu, a[i], lengths[i], fibre[i], velocity[j])
                            for j, (i, mu) in enumerate(zip(compliant, muscles, strict=True))])
    else:
        lmdot = _column([fiber_velocity(mu, a[i], lengths[i], fibre[i])
                         for i, mu in zip(compliant, muscles, strict=True)])
    return ca.vertcat(qdot, qddot, adot, lmdot), tendon, residual


def check_supported(model: Model) -> None:
    """A :class:`~brachium.errors.ModelError` naming the first muscle whose curves the ODE does
    not cover."""
    for muscle in model.muscles:
        if curve_family(muscle).__name__.rsplit(".", 1)[-1] not in FIRST_ORDER_ACTIVATION:
            raise ModelError(f"muscle '{muscle.name}': forward simulation supports Thelen2003 "
                             "(also OpenSim 2.x's), Millard2012 and DeGrooteFregly2016 muscles "
                             "only")


def state_names(model: Model) -> list[str]:
    """OpenSim-style labels of the states x, without building anything: the free coordinates,
    their speeds (``<coordinate>_u``), ``<muscle>.activation`` and, for the compliant muscles,
    ``<muscle>.fiber_length``."""
    names = free_coordinates(model)
    return (names + [f"{c}_u" for c in names] + [f"{mu.name}.activation" for mu in model.muscles]
            + [f"{model.muscles[i].name}.fiber_length" for i in compliant_muscles(model)])


def compliant_muscles(model: Model) -> list[int]:
    """Indices of the muscles with a fibre-length state (compliant tendon)."""
    return [i for i, mu in enumerate(model.muscles) if not mu.ignore_tendon_compliance]


def _column(entries) -> ca.SX:
    return ca.vertcat(ca.SX(0, 1), *entries)
