"""Multibody dynamics of a model's free coordinates, from its body inertias and joint transforms.

The equations of motion come from the body poses that ``body_transforms`` gives as CasADi
expressions (so any CustomJoint, spline or coupler of a loaded model is included exactly, and
coupled coordinates follow their independent ones):

    M(q) q̈ + b(q, q̇) + g(q) = τ

with M the mass matrix, b the Coriolis and centrifugal terms, g the gravity terms and τ the
generalized forces (N·m for rotational, N for translational coordinates). In seed 000's notation
A(q) q̈ = B(q) q̇² + C(q) + M(q) F: A = M, B q̇² = −b, C = −g, M(q) F = τ.

Each body adds its share through the Jacobians of its mass centre's velocity (J_v, ground frame)
and of its angular velocity (J_ω, body frame): M += m J_vᵀJ_v + J_ωᵀ I J_ω and
b += m J_vᵀ (J̇_v q̇) + J_ωᵀ (I J̇_ω q̇ + ω × I ω), the velocity-product accelerations J̇ q̇ as
directional derivatives. That is the Lagrangian's result (the energy function checks it) without
differentiating the kinetic energy twice: 1,120 instead of 2,850 operations for arm26's q̈,
107 k instead of 467 k for MoBL-ARMS.

The free coordinates are the model's independent ones that are not locked; functions take and
return them in model order. The model's coordinate limit forces are compiled beside (they are
forces in τ, not part of the multibody terms), mapped onto the free coordinates through the
couplers.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from .kinematics import body_transforms, coordinate_values
from .limit_force import limit_force
from .model import GROUND, Model
from .native.cache import digest, remembered_function, source_digest


@dataclass(frozen=True)
class Dynamics:
    """Compiled dynamics (CasADi functions of the free coordinates ``coordinates``), each built
    when first asked for and kept serialized in the cache of compiled code
    (:func:`~.native.cache.remembered_function`): building them takes ~5 s on MoBL-ARMS,
    loading them a fraction of that. The functions:

    - ``mass_matrix``: q -> M (n, n); ``bias``: (q, q̇) -> b (n,); ``gravity``: q -> g (n,);
    - ``inverse``: (q, q̇, q̈) -> τ (n,); ``forward``: (q, q̇, τ) -> q̈ (n,);
    - ``energy``: (q, q̇) -> (kinetic, potential) (J);
    - ``limit_forces``: (q, q̇) -> generalized coordinate limit forces (n,)."""

    model: Model = field(repr=False, compare=False)
    coordinates: tuple[str, ...]

    mass_matrix = property(lambda self: self._function("mass_matrix"))
    bias = property(lambda self: self._function("bias"))
    gravity = property(lambda self: self._function("gravity"))
    inverse = property(lambda self: self._function("inverse"))
    forward = property(lambda self: self._function("forward"))
    energy = property(lambda self: self._function("energy"))
    limit_forces = property(lambda self: self._function("limit_forces"))

    def full_coordinates(self, model: Model, q_free) -> np.ndarray:
        """(N, C) model coordinate vectors from (N, n) free ones (others at their defaults)."""
        q_free = np.atleast_2d(q_free)
        q = np.tile([c.default_value for c in model.coordinates], (len(q_free), 1))
        q[:, [model.coordinate_index(n) for n in self.coordinates]] = q_free
        return q

    def _function(self, name: str) -> ca.Function:
        functions = self.__dict__.setdefault("_functions", {})
        if name not in functions:
            functions[name] = remembered_function(
                f"dynamics_{name}", _dynamics_key(self.model),
                lambda: _dynamics_function(name, self._terms),
                f"the {name.replace('_', ' ')} of {self.model.name}")
        return functions[name]

    @functools.cached_property
    def _terms(self) -> dict[str, ca.SX]:
        return _dynamics_terms(self.model, list(self.coordinates))


def free_coordinates(model: Model) -> list[str]:
    """The coordinates that move independently: independent and not locked."""
    independent = set(model.independent_coordinate_names)
    return [c.name for c in model.coordinates if c.name in independent and not c.locked]


def full_coordinate_vector(model: Model, names, q: ca.SX) -> ca.SX:
    """The model's coordinate vector (C) with the free coordinates ``names`` set to the
    symbols ``q`` and the others at their default values."""
    full = [ca.SX(c.default_value) for c in model.coordinates]
    for k, name in enumerate(names):
        full[model.coordinate_index(name)] = q[k]
    return ca.vertcat(*full)


@functools.lru_cache(maxsize=16)
def compile_dynamics(model: Model) -> Dynamics:
    """The equations of motion of ``model`` (see the module docstring); cached per model."""
    return Dynamics(model, tuple(free_coordinates(model)))


def _dynamics_key(model: Model) -> str:
    """What a model's dynamics depend on: bodies, joints, couplers, limit forces, gravity and
    brachium's source."""
    return digest(repr((model.bodies, model.joints, model.couplers, model.limit_forces,
                        model.gravity)), source_digest())


def _dynamics_terms(model: Model, names: list[str]) -> dict[str, ca.SX]:
    """The symbols and expressions the functions of :class:`Dynamics` are made of."""
    n = len(names)
    q, qdot, qddot, tau = (ca.SX.sym(s, n) for s in ("q", "qdot", "qddot", "tau"))
    kinetic, potential = _energies(model, names, q, qdot)
    mass, bias, gravity = _body_terms(model, names, q, qdot)
    return {"q": q, "qdot": qdot, "qddot": qddot, "tau": tau, "kinetic": kinetic,
            "potential": potential, "M": mass, "b": bias, "g": gravity,
            "limit": _limit_forces(model, names, q, qdot)}


def _dynamics_function(name: str, t: dict[str, ca.SX]) -> ca.Function:
    """One function of :class:`Dynamics` from the terms ``t``."""
    q, qdot = t["q"], t["qdot"]
    if name == "mass_matrix":
        inputs, outputs = {"q": q}, {"M": t["M"]}
    elif name == "bias":
        inputs, outputs = {"q": q, "qdot": qdot}, {"b": t["b"]}
    elif name == "gravity":
        inputs, outputs = {"q": q}, {"g": t["g"]}
    elif name == "inverse":
        inputs = {"q": q, "qdot": qdot, "qddot": t["qddot"]}
        outputs = {"tau": ca.mtimes(t["M"], t["qddot"]) + t["b"] + t["g"]}
    elif name == "forward":
        inputs = {"q": q, "qdot": qdot, "tau": t["tau"]}
        outputs = {"qddot": ca.solve(t["M"], t["tau"] - t["b"] - t["g"])}
    elif name == "energy":
        inputs, outputs = {"q": q, "qdot": qdot}, {"kinetic": t["kinetic"],
                                                   "potential": t["potential"]}
    else:
        inputs, outputs = {"q": q, "qdot": qdot}, {"tau": t["limit"]}
    label = {"inverse": "inverse_dynamics", "forward": "forward_dynamics"}.get(name, name)
    return ca.Function(label, list(inputs.values()), list(outputs.values()), list(inputs),
                       list(outputs), {"cse": True})


def _limit_forces(model: Model, names, q: ca.SX, qdot: ca.SX) -> ca.SX:
    """Each limit force on its coordinate's value and speed, as a generalized force on the free
    coordinates: J^T F with J = d(coordinate)/dq (a coupled coordinate through its coupler)."""
    values = coordinate_values(model, full_coordinate_vector(model, names, q))
    total = ca.SX.zeros(len(names))
    for force in model.limit_forces:
        value = values[force.coordinate]
        gradient = ca.gradient(ca.SX(value), q)
        total += gradient * limit_force(force, value, ca.dot(gradient, qdot))
    return total


def _body_terms(model: Model, names: list[str], q: ca.SX, qdot: ca.SX
                ) -> tuple[ca.SX, ca.SX, ca.SX]:
    """(M, b, g) of the free coordinates: each body's share through its velocity Jacobians
    (see the module docstring)."""
    n = len(names)
    mass, bias, gravity = ca.SX.zeros(n, n), ca.SX.zeros(n), ca.SX.zeros(n)
    for body, center, omega in _body_motions(model, names, q, qdot):
        jv, jw = ca.jacobian(center, q), ca.jacobian(omega, qdot)
        inertia = _inertia_matrix(body.inertia)
        velocity_product = ca.jtimes(ca.mtimes(jv, qdot), q, qdot)
        spin_product = ca.jtimes(omega, q, qdot)
        mass += body.mass * ca.mtimes(jv.T, jv) + ca.mtimes([jw.T, inertia, jw])
        bias += body.mass * ca.mtimes(jv.T, velocity_product) + ca.mtimes(
            jw.T, ca.mtimes(inertia, spin_product) + ca.cross(omega, ca.mtimes(inertia, omega)))
        gravity -= body.mass * ca.mtimes(jv.T, ca.DM(model.gravity))
    return mass, bias, gravity


def _energies(model: Model, names: list[str], q: ca.SX, qdot: ca.SX) -> tuple[ca.SX, ca.SX]:
    """Kinetic and potential energy (J) of all bodies, as expressions of the free q, q̇."""
    kinetic, potential = ca.SX(0), ca.SX(0)
    for body, center, omega in _body_motions(model, names, q, qdot):
        kinetic += 0.5 * body.mass * ca.sumsqr(ca.jtimes(center, q, qdot))
        kinetic += 0.5 * ca.mtimes([omega.T, _inertia_matrix(body.inertia), omega])
        potential -= body.mass * ca.dot(ca.DM(model.gravity), center)
    return kinetic, potential


def _body_motions(model: Model, names: list[str], q: ca.SX, qdot: ca.SX):
    """Per body with mass or inertia: (body, mass centre in ground (m), angular velocity in the
    body frame (rad/s, linear in q̇))."""
    poses = body_transforms(model, full_coordinate_vector(model, names, q))
    for body in model.bodies:
        if body.name == GROUND or (body.mass == 0 and not any(body.inertia)):
            continue
        pose = poses[body.name]
        rotation_rate = ca.reshape(ca.jtimes(ca.vec(pose.R), q, qdot), 3, 3)
        spin = ca.mtimes(pose.R.T, rotation_rate)             # skew(omega) in the body frame
        yield body, pose.apply(ca.DM(body.mass_center)), ca.vertcat(spin[2, 1], spin[0, 2],
                                                                    spin[1, 0])


def _inertia_matrix(inertia) -> ca.DM:
    """OpenSim's (Ixx, Iyy, Izz, Ixy, Ixz, Iyz) about the mass centre, body frame (kg m^2)."""
    xx, yy, zz, xy, xz, yz = inertia
    return ca.DM([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
