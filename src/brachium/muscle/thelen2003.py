"""Thelen (2003) muscle curves, as OpenSim 4.6's ``Thelen2003Muscle`` evaluates them.

Thelen DG. Adjustment of muscle mechanics model parameters to simulate dynamic contractions in
older adults. J Biomech Eng 125:70-77, 2003. Parameters: :class:`~brachium.model.Thelen2003Curves`.
All lengths are normalised (fibre by optimal fibre length, tendon strain by slack length),
forces by max isometric force, fibre velocity by max_contraction_velocity x optimal fibre length.

Departures from the paper, all as in OpenSim: the tendon toe-region constants are derived in
closed form so that force and stiffness are continuous at the toe strain (not the rounded 0.609);
the force-velocity curve is inverted (velocity from force) and extrapolated linearly outside
0 < F < fv_linear_extrap_threshold·Flen·a·f_L; its maximum shortening velocity scales with
activation as (0.25 + 0.75 a).
"""

from __future__ import annotations

import math

import numpy as np

from .. import mathops as mo
from ..model import Thelen2003Curves

ACTIVATION_FLOOR = True  # activation is used as max(a, minimum_activation), as in OpenSim
RIGID_TENDON_SLACK_AT_MINIMUM = False  # rigid tendon, fibre at its floor: fibre force
FAST_SYMBOLIC = True  # one frame's equilibrium by a CasADi function (closed-form curves)
TOE_SHAPE = 3.0          # kToe
TOE_FORCE = 0.33         # normalised force at the end of the toe region


def minimum_normalized_fiber_length(p) -> float:
    """No floor of the family's own: only the pennation limit bounds the fibre length."""
    return 0.0


def velocity_unit(muscle) -> float:
    """m/s per unit of normalised fibre velocity."""
    return muscle.max_contraction_velocity * muscle.optimal_fiber_length


def active_force_length(lceN, p: Thelen2003Curves):
    """f_L = exp(-(l - 1)² / KshapeActive); f_L(1) = 1, > 0 everywhere."""
    return mo.exp(-((lceN - 1.0) ** 2) / p.KshapeActive)


def active_force_length_derivative(lceN, p: Thelen2003Curves):
    return -2.0 * (lceN - 1.0) / p.KshapeActive * active_force_length(lceN, p)


def passive_force_length(lceN, p: Thelen2003Curves):
    """f_P = (exp(Kpe (l - 1)/e0M) - 1)/(exp(Kpe) - 1) for l > 1, else 0; f_P(1 + e0M) = 1."""
    kpe, e0 = p.KshapePassive, p.FmaxMuscleStrain
    stretched = mo.fmax(lceN, 1.0)
    return (mo.exp(kpe * (stretched - 1.0) / e0) - 1.0) / (np.exp(kpe) - 1.0)


def passive_force_length_derivative(lceN, p: Thelen2003Curves):
    kpe, e0 = p.KshapePassive, p.FmaxMuscleStrain
    slope = kpe / e0 * mo.exp(kpe * (mo.fmax(lceN, 1.0) - 1.0) / e0) / (np.exp(kpe) - 1.0)
    return mo.where(lceN > 1.0, slope, 0.0)


def toe_strain(p: Thelen2003Curves) -> float:
    """Strain at the end of the exponential toe region (≈ 0.609 FmaxTendonStrain)."""
    e3 = math.exp(TOE_SHAPE)
    return 99.0 * p.FmaxTendonStrain * e3 / (166.0 * e3 - 67.0)


def tendon_stiffness_linear(p: Thelen2003Curves) -> float:
    """Slope of the linear region (normalised force per unit strain)."""
    return (1.0 - TOE_FORCE) / (p.FmaxTendonStrain - toe_strain(p))


def tendon_force_length(strain, p: Thelen2003Curves):
    """f_T(ε): 0 for ε <= 0, exponential toe to ε_toe, then linear; f_T(FmaxTendonStrain) = 1."""
    e_toe, k_lin = toe_strain(p), tendon_stiffness_linear(p)
    toe_arg = mo.clip(strain, 0.0, e_toe)
    toe = TOE_FORCE / (math.exp(TOE_SHAPE) - 1.0) * (mo.exp(TOE_SHAPE * toe_arg / e_toe) - 1.0)
    return mo.where(strain > e_toe, k_lin * (strain - e_toe) + TOE_FORCE, toe)


def tendon_force_length_derivative(strain, p: Thelen2003Curves):
    e_toe, k_lin = toe_strain(p), tendon_stiffness_linear(p)
    toe_arg = mo.clip(strain, 0.0, e_toe)
    toe = (TOE_FORCE / (math.exp(TOE_SHAPE) - 1.0) * TOE_SHAPE / e_toe
           * mo.exp(TOE_SHAPE * toe_arg / e_toe))
    return mo.where(strain > e_toe, k_lin, mo.where(strain > 0.0, toe, 0.0))


def fiber_velocity(activation, fal, force, p: Thelen2003Curves):
    """Normalised fibre velocity (negative = shortening) from the active force multiplier
    F = a·f_L·f_V (Thelen eq. 6-7, OpenSim form with linear extrapolation)."""
    afl = activation * fal
    k = 0.25 + 0.75 * activation
    c = (2.0 + 2.0 / p.Af) / (p.Flen - 1.0)
    threshold = p.fv_linear_extrap_threshold * afl * p.Flen

    def regular(f):
        b = mo.where(f <= afl, afl + f / p.Af, c * (afl * p.Flen - f))
        db = mo.where(f <= afl, 1.0 / p.Af, -c)
        return k * (f - afl) / b, k / b - k * (f - afl) * db / b**2

    anchor = mo.where(force <= 0.0, 0.0 * force, threshold)
    v0, slope = regular(anchor)
    inside = (force > 0.0) * (force < threshold)
    v_inside, _ = regular(mo.clip(force, 0.0, threshold))
    return mo.where(inside, v_inside, v0 + slope * (force - anchor))


def force_velocity(vN, p: Thelen2003Curves):
    """f_V(v) at full activation: the inverse of :func:`fiber_velocity` with a = 1, in closed
    form (OpenSim's ``calcfvInv`` solves the same by Newton to 1e-6): hyperbolic for shortening,
    Thelen's lengthening branch up to fv_linear_extrap_threshold·Flen, linear beyond as the
    inverted curve is; 0 for shortening faster than the maximum (OpenSim clamps there too)."""
    c = (2.0 + 2.0 / p.Af) / (p.Flen - 1.0)
    threshold = p.fv_linear_extrap_threshold * p.Flen
    v_threshold = (threshold - 1.0) / (c * (p.Flen - threshold))
    slope_top = (c * (p.Flen - threshold)) ** 2 / (c * (p.Flen - 1.0))    # dφ/dv at threshold
    short, longer = mo.fmin(vN, 0.0), mo.fmax(vN, 0.0)
    shortening = (1.0 + short) / (1.0 - short / p.Af)
    lengthening = (1.0 + c * p.Flen * longer) / (1.0 + c * longer)
    above = threshold + slope_top * (vN - v_threshold)
    return mo.where(vN < -1.0, 0.0 * vN, mo.where(vN <= 0.0, shortening,
                                                  mo.where(vN < v_threshold, lengthening, above)))
