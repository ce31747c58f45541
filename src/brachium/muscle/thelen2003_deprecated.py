"""Thelen (2003) muscle curves as OpenSim 2.x's ``Thelen2003Muscle`` evaluates them (kept in
OpenSim 3.x as ``Thelen2003Muscle_Deprecated``); the reference outputs of OpenSim's arm26
tutorials were made with it. Parameters: :class:`~brachium.model.Thelen2003DeprecatedCurves`.

Where it differs from OpenSim 4.6's ``Thelen2003Muscle`` (:mod:`.thelen2003`):

* tendon: toe strain 0.609 e0, toe force 0.333333 and linear stiffness 1.712/e0 as rounded
  constants, plus 0.001 (1 + strain) at every strain (the tendon never goes fully slack);
* passive fibre force exp(k (l - 1)/e0M) / exp(k), not shifted to zero below optimal length,
  linear beyond l = 1 + e0M;
* fibre velocity: the passive force is subtracted from the tendon force and the rest inverted
  against a·f_L with a damping term in the denominator, activation floored at 1e-6 there only,
  extrapolated linearly below zero force and above 0.95 Flen a f_L (secants over 1e-6);
* maximum contraction velocity Vmax0 + a (Vmax - Vmax0) optimal fibre lengths per s;
* activation: da/dt = (u - a)/τ, τ = τ_act if u >= a else τ_deact, no floor
  (:func:`~.activation.activation_rate_thelen_deprecated`).

Active force-length and pennation (constant height, up to 90°) are as in 4.6. Normalisation as
in :mod:`.thelen2003`; velocities in units of Vmax·l_o.
"""

from __future__ import annotations

import math

import numpy as np

from .. import mathops as mo
from ..model import Thelen2003DeprecatedCurves

ACTIVATION_FLOOR = False         # activation is used as it is (within [0, 1])
RIGID_TENDON_SLACK_AT_MINIMUM = False
FAST_SYMBOLIC = True  # one frame's equilibrium by a CasADi function (closed-form curves)
TOE_SHAPE = 3.0
TOE_FORCE = 0.333333
TOE_STRAIN = 0.609               # x FmaxTendonStrain
LINEAR_STIFFNESS = 1.712         # / FmaxTendonStrain
SLACK_STIFFNESS = 0.001          # normalised force per unit (1 + strain), at every strain
EPSILON = 1e-6                   # activation floor in the velocity, and the secants' width
EXTRAPOLATION = 0.95             # x Flen a f_L: lengthening force beyond which it is linear


def minimum_normalized_fiber_length(p) -> float:
    """No floor of the family's own: only the pennation limit bounds the fibre length."""
    return 0.0


def velocity_unit(muscle) -> float:
    """m/s per unit of normalised fibre velocity (Vmax·l_o)."""
    return muscle.curves.Vmax * muscle.optimal_fiber_length


def active_force_length(lceN, p: Thelen2003DeprecatedCurves):
    """f_L = exp(-(l - 1)² / KshapeActive)."""
    return mo.exp(-((lceN - 1.0) ** 2) / p.KshapeActive)


def passive_force_length(lceN, p: Thelen2003DeprecatedCurves):
    """exp(k (l - 1)/e0M) / exp(k) up to l = 1 + e0M (where it is 1), then linear with slope
    k/e0M; e^-k at l = 1."""
    k, e0 = p.KshapePassive, p.FmaxMuscleStrain
    curved = mo.exp(k * (mo.fmin(lceN, 1.0 + e0) - 1.0) / e0) / np.exp(k)
    return mo.where(lceN > 1.0 + e0, 1.0 + k / e0 * (lceN - 1.0 - e0), curved)


def tendon_force_length(strain, p: Thelen2003DeprecatedCurves):
    """f_T(ε): 0 for ε <= 0, exponential toe to 0.609 e0, then linear; plus 0.001 (1 + ε)."""
    e_toe, k_lin = TOE_STRAIN * p.FmaxTendonStrain, LINEAR_STIFFNESS / p.FmaxTendonStrain
    toe_arg = mo.clip(strain, 0.0, e_toe)
    toe = TOE_FORCE * (mo.exp(TOE_SHAPE * toe_arg / e_toe) - 1.0) / (math.exp(TOE_SHAPE) - 1.0)
    return (mo.where(strain > e_toe, k_lin * (strain - e_toe) + TOE_FORCE, toe)
            + SLACK_STIFFNESS * (1.0 + strain))


def tendon_force_length_derivative(strain, p: Thelen2003DeprecatedCurves):
    e_toe, k_lin = TOE_STRAIN * p.FmaxTendonStrain, LINEAR_STIFFNESS / p.FmaxTendonStrain
    toe_arg = mo.clip(strain, 0.0, e_toe)
    toe = (TOE_FORCE / (math.exp(TOE_SHAPE) - 1.0) * TOE_SHAPE / e_toe
           * mo.exp(TOE_SHAPE * toe_arg / e_toe))
    return mo.where(strain > e_toe, k_lin, mo.where(strain > 0.0, toe, 0.0)) + SLACK_STIFFNESS


def fiber_velocity(activation, fal, force, p: Thelen2003DeprecatedCurves):
    """Normalised fibre velocity (units of Vmax·l_o, negative = shortening) from the force
    ``force`` = f_T / cos α - f_P that the contractile element carries, at activation a."""
    afl = mo.fmax(activation, EPSILON) * fal
    c = (2.0 + 2.0 / p.Af) / (p.Flen - 1.0)

    def shortening(f):
        return (f - afl) / (afl + f / p.Af + p.damping)

    def lengthening(f):
        return (f - afl) / (c * (afl * p.Flen - f) + p.damping)

    top = EXTRAPOLATION * afl * p.Flen
    v0, v_eps = shortening(0.0 * force), shortening(0.0 * force + EPSILON)
    below = v0 + force * (v_eps - v0) / EPSILON
    v_top = lengthening(top)
    step = EPSILON * afl * p.Flen
    above = v_top + (force - top) * (lengthening(top + step) - v_top) / step
    v_short = shortening(mo.clip(force, 0.0, afl))
    v_long = lengthening(mo.clip(force, afl, top))
    v = mo.where(force < 0.0, below, mo.where(force < afl, v_short,
                                              mo.where(force < top, v_long, above)))
    return v * _speed_scale(activation, p)


def _speed_scale(activation, p: Thelen2003DeprecatedCurves):
    """Vmax(a)/Vmax: Vmax0 + a (Vmax - Vmax0) below full activation."""
    vmax = mo.where(activation < 1.0, p.Vmax0 + activation * (p.Vmax - p.Vmax0), p.Vmax)
    return vmax / p.Vmax
