"""Schutte (1993) muscle, as OpenSim 4.6's ``Schutte1993Muscle_Deprecated`` evaluates it.

Schutte LM. Using musculoskeletal models to explore strategies for improving performance in
electrical stimulation-induced leg cycle ergometry. PhD thesis, Stanford University, 1992; the
SIMM muscle of Delp's models (here the wrist model of Gonzalez, Buchanan & Delp 1997).
Parameters: :class:`~brachium.model.Schutte1993Curves`. The force-length curves are functions
read from the model file (normally SimmSplines): active and passive force against normalised
fibre length, tendon force against tendon strain (tendon length / slack length - 1).

As OpenSim: active and passive force are used as max(f, 0); the tendon carries no force at
negative strain; without a passive curve in the file the passive force is
exp(8 (l - 1)) / exp(4); activation is used as given (no floor; ``min_control`` only bounds the
excitation); pennation has constant thickness and no maximum angle (up to 90 degrees at
l^M = l_o sin(alpha_o)). Its fibre velocity comes from Schutte's damped, inverted
force-velocity relation (constants kv = 0.15, slope 0.13, fmax 1.4) in units of l_o per
``time_scale`` seconds; ``max_contraction_velocity`` is not used.

OpenSim's own isometric solve (``computeIsometricForce``) stops once fibre and tendon force
agree within 0.01 N; brachium's solve is far tighter, so the two differ by up to that much.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .. import mathops as mo
from ..model import Muscle, Schutte1993Curves

ACTIVATION_FLOOR = False
RIGID_TENDON_SLACK_AT_MINIMUM = False
FAST_SYMBOLIC = False  # one frame's equilibrium by NumPy (not built symbolically)
FV_KV, FV_SLOPE, FV_FMAX = 0.15, 0.13, 1.4     # Schutte's force-velocity constants
PASSIVE_SHAPE, PASSIVE_OFFSET = 8.0, 4.0       # exp(8 (l - 1)) / exp(4)


@dataclass(frozen=True)
class ExponentialPassive:
    """OpenSim's passive force when the file gives no passive curve: exp(8 (l - 1)) / exp(4)."""

    n_arguments: int = 1

    def __call__(self, lceN):
        return mo.exp(PASSIVE_SHAPE * (lceN - 1.0)) / math.exp(PASSIVE_OFFSET)


@dataclass(frozen=True, eq=False)
class _PerMuscle:
    """One function per muscle column (last axis), each distinct function evaluated once on
    the columns that share it."""

    groups: tuple

    @staticmethod
    def of(functions: list) -> _PerMuscle:
        columns: dict = {}
        for j, f in enumerate(functions):
            columns.setdefault(f, []).append(j)
        return _PerMuscle(tuple((f, np.array(c)) for f, c in columns.items()))

    def __call__(self, x):
        x = np.asarray(x, float)
        out = np.empty(x.shape)
        for f, columns in self.groups:
            out[..., columns] = f(x[..., columns])
        return out


@dataclass(frozen=True, eq=False)
class _Stack:
    active_force_length_curve: _PerMuscle
    passive_force_length_curve: _PerMuscle
    tendon_force_length_curve: _PerMuscle
    damping: np.ndarray


def stack(muscles: list[Muscle]) -> _Stack:
    """The curves of K muscles, for solves over (N, K) arrays."""
    curves = [m.curves for m in muscles]
    return _Stack(_PerMuscle.of([c.active_force_length_curve for c in curves]),
                  _PerMuscle.of([_passive(c) for c in curves]),
                  _PerMuscle.of([c.tendon_force_length_curve for c in curves]),
                  np.array([c.damping for c in curves]))


def _passive(p: Schutte1993Curves):
    curve = p.passive_force_length_curve
    return ExponentialPassive() if curve is None else curve


def minimum_normalized_fiber_length(p: Schutte1993Curves) -> float:
    """No floor of the model's own (the fibre may shorten to the muscle's width)."""
    return 0.0


def velocity_unit(muscle: Muscle) -> float:
    """m/s per unit of normalised fibre velocity: l_o per time_scale seconds."""
    return muscle.optimal_fiber_length / muscle.curves.time_scale


def active_force_length(lceN, p):
    return mo.fmax(p.active_force_length_curve(lceN), 0.0)


def passive_force_length(lceN, p):
    curve = p.passive_force_length_curve if isinstance(p, _Stack) else _passive(p)
    return mo.fmax(curve(lceN), 0.0)


def tendon_force_length(strain, p):
    """The tendon curve at strain >= 0, else 0 (not clipped above 0: as OpenSim)."""
    return mo.where(strain < 0.0, 0.0 * strain, p.tendon_force_length_curve(mo.fmax(strain, 0.0)))


def tendon_force_length_derivative(strain, p: Schutte1993Curves):
    """d f_T / d strain, exact (CasADi differentiation of the tendon function); one muscle."""
    slope = _derivative(p.tendon_force_length_curve)
    if mo.is_symbolic(strain):
        return mo.where(strain < 0.0, 0.0 * strain, slope(mo.fmax(strain, 0.0)))
    strain = np.asarray(strain, float)
    flat = np.maximum(strain, 0.0).reshape(1, -1)
    values = np.asarray(slope.map(flat.shape[1])(flat)).reshape(strain.shape)
    return np.where(strain < 0.0, 0.0, values)


@functools.lru_cache(maxsize=64)
def _derivative(function) -> ca.Function:
    x = ca.SX.sym("x")
    return ca.Function("slope", [x], [ca.jacobian(function(x), x)])


def fiber_velocity(activation, fal, force, p):
    """Normalised fibre velocity (l_o per time_scale s; < 0 shortening) at which the damped
    force-velocity relation carries ``force`` (fibre force beyond the passive force, used as
    max(force, 0), as OpenSim): Schutte's closed form, one branch for shortening
    (force < a f_L), one for lengthening."""
    d, afl = p.damping, activation * fal
    f = mo.fmax(force, 0.0)
    c_short = FV_KV * (f - afl) / d
    b_short = -FV_KV * (f / FV_KV + afl + d) / d
    short = (-b_short - mo.sqrt(mo.fmax(b_short**2 - 4 * c_short, 0.0))) / 2.0
    c_long = -(FV_SLOPE * FV_KV / (d * (FV_KV + 1))) * (f - afl)
    b_long = -(f / d - FV_FMAX * afl / d - FV_SLOPE * FV_KV / (FV_KV + 1))
    long = (-b_long + mo.sqrt(mo.fmax(b_long**2 - 4 * c_long, 0.0))) / 2.0
    return mo.where(f < afl, short, long)
