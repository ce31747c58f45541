"""Contraction dynamics: fibre velocity from the force balance F^M cos(alpha) = F^T.

Given activation, muscle-tendon length and fibre length (the state), the tendon force fixes the
fibre force; the force-velocity relation then gives the fibre velocity. Works on floats, arrays
and CasADi symbols (for forward simulation and optimal control). A rigid tendon has no fibre
state: :func:`rigid_tendon_force` gives its force from the path's length and speed.
"""

from __future__ import annotations

from .. import mathops as mo
from ..errors import ModelError
from ..model import Muscle
from . import degroote2016, millard2012
from .families import clamp_activation, curve_family, minimum_fiber_length
from .pennation import fiber_length_along_tendon, fiber_length_from_projection, pennation_angle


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


def fiber_force_residual(muscle: Muscle, activation, mt_length, fiber_length,
                         normalized_velocity):
    """(F^T − F^M cos α) / F_o of a De Groote-Fregly muscle with a compliant tendon, at fibre
    velocity ``normalized_velocity`` (units of v_max·l_o): zero where the fibre is in
    equilibrium. The implicit form of the contraction dynamics, for optimal control (no
    inverse of the force-velocity curve, no division by activation)."""
    _require_degroote(muscle)
    alpha = pennation_angle(fiber_length, muscle.fiber_width, muscle.maximum_pennation_angle)
    lceN = fiber_length / muscle.optimal_fiber_length
    fiber = degroote2016.fiber_force(activation, lceN, normalized_velocity, muscle.curves)
    return tendon_force(muscle, mt_length, fiber_length) / muscle.max_isometric_force \
        - fiber * mo.cos(alpha)


def isometric_state_at_force(muscle: Muscle, mt_length, force):
    """(activation, fibre length in m) at which a De Groote-Fregly muscle with a compliant
    tendon holds tendon force ``force`` (N) isometrically at muscle-tendon length ``mt_length``
    (m): the tendon curve inverted, then the fibre's force balance at zero velocity."""
    _require_degroote(muscle)
    p = muscle.curves
    strain = degroote2016.tendon_strain(force / muscle.max_isometric_force, p)
    along = mt_length - muscle.tendon_slack_length * (1.0 + strain)
    lce = fiber_length_from_projection(along, muscle.fiber_width)
    alpha = pennation_angle(lce, muscle.fiber_width, muscle.maximum_pennation_angle)
    lceN = lce / muscle.optimal_fiber_length
    active = (force / muscle.max_isometric_force / mo.cos(alpha)
              - degroote2016.passive_force_length(lceN, p))
    return active / degroote2016.active_force_length(lceN, p), lce


def _require_degroote(muscle: Muscle) -> None:
    if curve_family(muscle) is not degroote2016:
        raise ModelError(f"muscle '{muscle.name}': compliant tendons in optimal control need "
                         "De Groote-Fregly muscles; use muscle.replace.degroote_muscles(model, "
                         "rigid_tendon=False)")


def tendon_force(muscle: Muscle, mt_length, fiber_length):
    """Tendon force (N) of a compliant tendon at the given muscle-tendon and fibre lengths (m)."""
    along = fiber_length_along_tendon(fiber_length, muscle.fiber_width)
    strain = (mt_length - along) / muscle.tendon_slack_length - 1.0
    return muscle.max_isometric_force * curve_family(muscle).tendon_force_length(strain,
                                                                                 muscle.curves)


def rigid_tendon_force(muscle: Muscle, activation, mt_length, mt_speed):
    """Tendon force (N) of a muscle with a rigid tendon of slack length: the fibre spans the rest
    of the path (m) and lengthens at the path's speed (m/s) times cos(pennation).

    Millard muscles as OpenSim's ``ignore_tendon_compliance``: a f_L f_V + f_P + damping, never
    compressive (OpenSim saturates the damping), none when the fibre is held at its minimum
    length (slack tendon). De Groote-Fregly muscles (OpenSim Moco's): a f_L f_V + f_P + damping.
    OpenSim has no rigid-tendon mode for its other muscles, so neither do we."""
    family = curve_family(muscle)
    if family not in (millard2012, degroote2016):
        raise ModelError(f"muscle '{muscle.name}': a rigid tendon is simulated for "
                         "Millard2012EquilibriumMuscle and DeGrooteFregly2016Muscle only "
                         "(OpenSim's other muscles have no rigid-tendon mode); set "
                         "ignore_tendon_compliance to false")
    l_min = minimum_fiber_length(muscle)
    spanned = fiber_length_from_projection(mt_length - muscle.tendon_slack_length,
                                           muscle.fiber_width)
    lce = mo.fmax(spanned, l_min)
    cos_alpha = mo.cos(pennation_angle(lce, muscle.fiber_width, muscle.maximum_pennation_angle))
    lceN = lce / muscle.optimal_fiber_length
    vN = mt_speed * cos_alpha / family.velocity_unit(muscle)
    if family is degroote2016:
        fiber = degroote2016.fiber_force(activation, lceN, vN, muscle.curves)
        return muscle.max_isometric_force * fiber * cos_alpha
    curves = millard2012.build(muscle.curves, True)
    a = clamp_activation(millard2012, muscle.minimum_activation, activation)
    fiber = (a * millard2012.active_force_length(lceN, curves)
             * millard2012.force_velocity(vN, curves)
             + millard2012.passive_force_length(lceN, curves) + float(curves.damping) * vN)
    force = muscle.max_isometric_force * mo.fmax(fiber, 0.0) * cos_alpha
    return mo.where(spanned > l_min, force, 0.0 * force)
