"""Contraction dynamics: fibre velocity from the force balance F^M cos(alpha) = F^T.

Given activation, muscle-tendon length and fibre length (the state), the tendon force fixes the
fibre force; the force-velocity relation then gives the fibre velocity. Works on floats, arrays
and CasADi symbols (for forward simulation and optimal control).
"""

from __future__ import annotations

from .. import mathops as mo
from ..model import Muscle
from .families import clamp_activation, curve_family, minimum_fiber_length
from .pennation import pennation_angle


def fiber_velocity(muscle: Muscle, activation, mt_length, fiber_length):
    """d(l^M)/dt in m/s (negative = shortening) at the given state (lengths in m).

    Thelen muscles use OpenSim's inverted, extrapolated force-velocity curve, Millard muscles
    its damped (or, without damping, inverted) curve, Schutte muscles Schutte's closed form; a
    fibre at its minimum length cannot shorten further (velocity clamped at 0 there)."""
    family = curve_family(muscle)
    a = clamp_activation(family, muscle.minimum_activation, activation)
    l_min = minimum_fiber_length(muscle)
    lce = mo.fmax(fiber_length, l_min)
    alpha = pennation_angle(lce, muscle.fiber_width, muscle.maximum_pennation_angle)
    lceN = lce / muscle.optimal_fiber_length
    strain = (mt_length - lce * mo.cos(alpha)) / muscle.tendon_slack_length - 1.0
    tendon = family.tendon_force_length(strain, muscle.curves)
    fal = family.active_force_length(lceN, muscle.curves)
    active = tendon / mo.cos(alpha) - family.passive_force_length(lceN, muscle.curves)
    vN = family.fiber_velocity(a, fal, active, muscle.curves)
    vN = mo.where((fiber_length <= l_min) * (vN <= 0), 0.0 * vN, vN)
    return vN * family.velocity_unit(muscle)
