"""Millard et al. (2013) muscle curves, as OpenSim 4.6's ``Millard2012EquilibriumMuscle`` builds
and evaluates them.

Millard M, Uchida T, Seth A, Delp SL. Flexing computational muscle: modeling and simulation of
musculotendon dynamics. J Biomech Eng 135(2):021005, 2013. Parameters:
:class:`~brachium.model.Millard2012Curves`. Each curve is a smooth segmented quintic Bézier curve
(:mod:`brachium.muscle.smooth_segmented`) whose control points follow from the parameters as
OpenSim's ``SmoothSegmentedFunctionFactory`` places them; a curve's "curviness" k in [0, 1] is
used as 0.1 + 0.8 k. Normalisation as in :mod:`brachium.muscle.thelen2003`; the tendon curve is
evaluated at normalised tendon length 1 + strain.

- active force-length: 5 corners through (l_min, f_min) -> steep ascending limb -> shallow
  ascending limb of the given slope -> plateau f = 1 at l = 1 (reached 0.05 below it) ->
  descending limb -> (l_max, f_min); constant f_min outside, f_L(1) = 1.
- passive (fibre) force-length: 2 corners from 0 at strain_at_zero_force to 1 at
  strain_at_one_norm_force; 0 below, linear with the end stiffness above.
- tendon force-length: toe region from 0 at strain 0 up to norm_force_at_toe_end, then linear
  with stiffness_at_one_norm_force (1 at strain_at_one_norm_force); 0 below strain 0.
- force-velocity: 4 corners through (-1, 0), (0, 1) with the isometric slope, (1, fmax_ecc).

Departures, as OpenSim does when it loads the muscle: with fiber_damping >= 0.001 or a rigid
tendon, the active curve's minimum_value and the force-velocity end slopes are set to 0; without
damping and with an elastic tendon (the classic Hill model), minimum_value is raised to at least
0.1 and each end slope to at least half its near-vmax slope (:func:`curves_in_use`). The fibre
may not be shorter than min_norm_active_fiber_length x l_o (nor than the pennation limit).

Evaluation works on NumPy arrays and, for one muscle, on CasADi symbols (fixed iteration counts).
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

import numpy as np

from .. import mathops as mo
from ..errors import ModelError
from ..model import (
    ActiveForceLengthCurve,
    FiberForceLengthCurve,
    ForceVelocityCurve,
    Millard2012Curves,
    Muscle,
    TendonForceLengthCurve,
)
from .smooth_segmented import SmoothSegmentedFunction, corner

ACTIVATION_FLOOR = True      # activation used as max(a, minimum_activation), as OpenSim
RIGID_TENDON_SLACK_AT_MINIMUM = True   # rigid tendon, fibre at its floor: no force (as OpenSim)
FAST_SYMBOLIC = False  # one frame's equilibrium by NumPy (splines: slow to build in CasADi, no faster)
FV_NEWTON_STEPS = 20         # damped fibre velocity, symbolic evaluation (OpenSim: at most 20)
FV_MAX_ITERATIONS = 100      # damped fibre velocity, numeric evaluation (safeguarded Newton)


def _curviness(k: float) -> float:
    """The corner fraction used for a curviness property k in [0, 1]."""
    return 0.1 + 0.8 * k


# -- curve construction (OpenSim's SmoothSegmentedFunctionFactory, from the paper's appendix) --
def active_force_length_curve(p: ActiveForceLengthCurve) -> SmoothSegmentedFunction:
    """The active force-length curve (normalised fibre length -> force multiplier)."""
    x0, x1, x3 = (p.min_norm_active_fiber_length, p.transition_norm_fiber_length,
                  p.max_norm_active_fiber_length)
    x2, floor, slope, c = 1.0, p.minimum_value, p.shallow_ascending_slope, _curviness(1.0)
    half_width = 0.05 * x2                       # the plateau is reached this far below l = 1
    xs = x2 - half_width
    y1 = 1.0 - slope * (xs - x1)                 # shallow limb's value at the transition
    x01, y01, dydx01 = x0 + 0.5 * (x1 - x0), 0.5 * y1, 1.25 * y1 / (x1 - x0)
    x1s, y1s = x1 + 0.5 * (xs - x1), y1 + 0.5 * (1.0 - y1)
    x23 = (x2 + half_width) + 0.5 * (x3 - (x2 + half_width))
    dydx23 = -1.0 / ((x3 - half_width) - (x2 + half_width))
    knots = [(x0, floor, 0.0), (x01, y01, dydx01), (x1s, y1s, slope), (x2, 1.0, 0.0),
             (x23, 0.5, dydx23), (x3, floor, 0.0)]
    return _through(knots, [c] * 5, floor, floor, 0.0, 0.0)


def force_velocity_curve(p: ForceVelocityCurve, inverse: bool = False) -> SmoothSegmentedFunction:
    """The force-velocity curve (normalised velocity -> multiplier), or with ``inverse`` its
    inverse (the same control points with x and y swapped)."""
    fmax = p.max_eccentric_velocity_force_multiplier
    slope_c, slope_near_c = p.concentric_slope_at_vmax, p.concentric_slope_near_vmax
    slope_e, slope_near_e = p.eccentric_slope_at_vmax, p.eccentric_slope_near_vmax
    y_near_c = 0.0 + 0.5 * slope_near_c * (-0.9 - -1.0) + 0.5 * slope_c * (-0.9 - -1.0)
    y_near_e = fmax + 0.5 * slope_near_e * (0.9 - 1.0) + 0.5 * slope_e * (0.9 - 1.0)
    knots = [(-1.0, 0.0, slope_c), (-0.9, y_near_c, slope_near_c), (0.0, 1.0, p.isometric_slope),
             (0.9, y_near_e, slope_near_e), (1.0, fmax, slope_e)]
    cc, ce = _curviness(p.concentric_curviness), _curviness(p.eccentric_curviness)
    curve = _through(knots, [cc, cc, ce, ce], 0.0, fmax, slope_c, slope_e)
    if not inverse:
        return curve
    return SmoothSegmentedFunction(curve.y_points, curve.x_points, curve.y0, curve.y1,
                                   curve.x0, curve.x1, 1.0 / curve.dydx0, 1.0 / curve.dydx1)


def fiber_force_length_curve(p: FiberForceLengthCurve) -> SmoothSegmentedFunction:
    """The passive fibre force-length curve (normalised fibre length -> force multiplier)."""
    k_low, k_iso, curviness = p.in_use()
    x_zero, x_iso = 1.0 + p.strain_at_zero_force, 1.0 + p.strain_at_one_norm_force
    dx = min(0.1 / k_iso, 0.1 * (x_iso - x_zero))
    x_low = x_zero + dx
    y_low = k_low * (x_low - (x_zero + 0.5 * (x_low - x_zero)))   # slope k_low from the foot
    c = _curviness(curviness)
    knots = [(x_zero, 0.0, 0.0), (x_low, y_low, k_low), (x_iso, 1.0, k_iso)]
    return _through(knots, [c, c], 0.0, 1.0, 0.0, k_iso)


def tendon_force_length_curve(p: TendonForceLengthCurve) -> SmoothSegmentedFunction:
    """The tendon force-length curve (normalised tendon length -> force multiplier)."""
    k_iso, f_toe, curviness = p.in_use()
    x_iso = 1.0 + p.strain_at_one_norm_force
    x_toe = (f_toe - 1.0) / k_iso + x_iso            # where the linear region starts
    x_foot = 1.0 + (x_toe - 1.0) / 10.0              # the toe's mean line meets zero force here
    y_mid = 0.5 * f_toe
    x_mid = (y_mid - 1.0) / k_iso + x_iso
    slope_mid = y_mid / (x_mid - x_foot)
    x_ctrl = x_foot + 0.5 * (x_mid - x_foot)
    c = _curviness(curviness)
    knots = [(1.0, 0.0, 0.0), (x_ctrl, slope_mid * (x_ctrl - x_foot), slope_mid),
             (x_toe, f_toe, k_iso)]
    return _through(knots, [c, c], 0.0, f_toe, 0.0, k_iso)


def _through(knots, curvinesses, y0, y1, dydx0, dydx1) -> SmoothSegmentedFunction:
    """Corners between consecutive (x, y, slope) knots."""
    corners = [corner(*a, *b, c) for a, b, c in zip(knots[:-1], knots[1:], curvinesses,
                                                    strict=True)]
    return SmoothSegmentedFunction.from_corners(corners, y0, y1, dydx0, dydx1)


# -- the curves a muscle uses -----------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class MillardCurveSet:
    """Built curves of one muscle, or of K muscles stacked (leading axis K); damping is the
    fibre damping in use (0 for the undamped model)."""

    active: SmoothSegmentedFunction
    passive: SmoothSegmentedFunction
    tendon: SmoothSegmentedFunction
    force_velocity: SmoothSegmentedFunction
    force_velocity_inverse: SmoothSegmentedFunction
    damping: np.ndarray


def curves_in_use(p: Millard2012Curves, rigid_tendon: bool = False) -> Millard2012Curves:
    """The parameters OpenSim uses after loading the muscle (see the module notes)."""
    active, fv = p.active_force_length_curve, p.force_velocity_curve
    if p.damped or rigid_tendon:
        active = dataclasses.replace(active, minimum_value=0.0)
        fv = dataclasses.replace(fv, concentric_slope_at_vmax=0.0, eccentric_slope_at_vmax=0.0)
    else:
        active = dataclasses.replace(active, minimum_value=max(active.minimum_value, 0.1))
        fv = dataclasses.replace(
            fv, concentric_slope_at_vmax=max(fv.concentric_slope_at_vmax,
                                             0.5 * fv.concentric_slope_near_vmax),
            eccentric_slope_at_vmax=max(fv.eccentric_slope_at_vmax,
                                        0.5 * fv.eccentric_slope_near_vmax))
    return dataclasses.replace(p, active_force_length_curve=active, force_velocity_curve=fv,
                               fiber_damping=p.fiber_damping if p.damped else 0.0)


@functools.lru_cache(maxsize=256)
def build(p: Millard2012Curves, rigid_tendon: bool = False) -> MillardCurveSet:
    """All curves of a muscle, built once per parameter set."""
    try:
        used = curves_in_use(p, rigid_tendon)
    except ModelError as err:
        raise ModelError(f"with OpenSim's load-time adjustments, {err}") from None
    fv = used.force_velocity_curve
    # the inverse curve needs finite end slopes: half the near-vmax slopes (as OpenSim)
    fv_for_inverse = dataclasses.replace(
        fv, concentric_slope_at_vmax=0.5 * fv.concentric_slope_near_vmax,
        eccentric_slope_at_vmax=0.5 * fv.eccentric_slope_near_vmax)
    return MillardCurveSet(active_force_length_curve(used.active_force_length_curve),
                           fiber_force_length_curve(used.fiber_force_length_curve),
                           tendon_force_length_curve(used.tendon_force_length_curve),
                           force_velocity_curve(fv), force_velocity_curve(fv_for_inverse, True),
                           np.array(used.fiber_damping))


def stack(muscles: list[Muscle]) -> MillardCurveSet:
    """The curves of K muscles as one set with a leading axis (K,), for vectorised solves."""
    sets = [build(m.curves, m.ignore_tendon_compliance) for m in muscles]
    return MillardCurveSet(*(SmoothSegmentedFunction.stack([getattr(s, name) for s in sets])
                             for name in ("active", "passive", "tendon", "force_velocity",
                                          "force_velocity_inverse")),
                           np.array([s.damping for s in sets]))


def _curves(p) -> MillardCurveSet:
    """A built set as given, or built from parameters (elastic tendon assumed)."""
    return p if isinstance(p, MillardCurveSet) else build(p)


# -- the family interface (see brachium.muscle.families) --------------------------------------
def minimum_normalized_fiber_length(p: Millard2012Curves) -> float:
    """The fibre may not be shorter than this (x l_o): the active curve's start."""
    return p.active_force_length_curve.min_norm_active_fiber_length


def velocity_unit(muscle: Muscle) -> float:
    """m/s per unit of normalised fibre velocity."""
    return muscle.max_contraction_velocity * muscle.optimal_fiber_length


def active_force_length(lceN, p):
    return _curves(p).active(lceN)


def active_force_length_derivative(lceN, p):
    return _curves(p).active.derivative(lceN)


def passive_force_length(lceN, p):
    return _curves(p).passive(lceN)


def passive_force_length_derivative(lceN, p):
    return _curves(p).passive.derivative(lceN)


def tendon_force_length(strain, p):
    return _curves(p).tendon(1.0 + strain)


def tendon_force_length_derivative(strain, p):
    return _curves(p).tendon.derivative(1.0 + strain)


def force_velocity(vN, p):
    """f_V(v), v normalised by max_contraction_velocity x l_o (< 0 shortening); f_V(0) = 1."""
    return _curves(p).force_velocity(vN)


def force_velocity_derivative(vN, p):
    return _curves(p).force_velocity.derivative(vN)


def force_velocity_inverse(fv, p):
    """OpenSim's approximate inverse of f_V: the inverse of the f_V curve whose end slopes are
    half the near-vmax slopes (finite, where f_V's own may be 0)."""
    return _curves(p).force_velocity_inverse(fv)


def fiber_velocity(activation, fal, force, p):
    """Normalised fibre velocity v at which a f_L f_V(v) + damping v equals the fibre force left
    after the elastic passive force (``force``, normalised).

    Undamped: v = f_V^-1(force / (a f_L)) on the inverse curve. Damped: the equation is
    increasing in v; solved by Newton steps from the undamped estimate, as OpenSim does (a
    fixed FV_NEWTON_STEPS on symbols; kept inside a bracket until converged on arrays). One
    muscle's curves (not a stack)."""
    curves = _curves(p)
    beta = float(curves.damping)
    if beta == 0.0:
        return curves.force_velocity_inverse(force / (activation * fal))
    guess_fv = force / (mo.fmax(activation, 0.01) * mo.fmax(fal, 0.01))
    guess = mo.clip(curves.force_velocity_inverse(guess_fv), -1.0, 1.0)
    afl = activation * fal
    if mo.is_symbolic(activation, fal, force):
        v = guess
        for _ in range(FV_NEWTON_STEPS):
            fv, dfv = curves.force_velocity.value_and_derivative(v)
            v = v - (afl * fv + beta * v - force) / (afl * dfv + beta)
        return v
    return _damped_velocity(curves, np.asarray(afl, float), np.asarray(force, float), beta,
                            np.asarray(guess, float))


def _damped_velocity(curves: MillardCurveSet, afl, force, beta, v):
    """Root of a f_L f_V(v) + beta v = force, bracketed: f_V <= 0 below -1 and >= 0 above 0."""
    lo = np.minimum(-1.0, force / beta) - 1.0
    hi = np.maximum(1.0, force / beta) + 1.0
    v = np.broadcast_to(v, np.broadcast_shapes(v.shape, force.shape, afl.shape)).copy()
    for _ in range(FV_MAX_ITERATIONS):
        fv, dfv = curves.force_velocity.value_and_derivative(v)
        g = afl * fv + beta * v - force
        active = np.abs(g) > 1e-13 * np.maximum(np.abs(force), 1.0)
        if not active.any():
            break
        hi, lo = np.where(g > 0, v, hi), np.where(g < 0, v, lo)
        step = v - g / (afl * dfv + beta)
        v = np.where(active, np.where((step > lo) & (step < hi), step, 0.5 * (lo + hi)), v)
    return v
