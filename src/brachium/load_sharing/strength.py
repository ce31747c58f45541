"""Muscle strength for static optimization: the force a muscle produces at full activation with a
rigid tendon at the frame's muscle–tendon length and lengthening speed.

This is what OpenSim's StaticOptimization calls each muscle's optimal force when
``use_muscle_physiology`` is on (``calcInextensibleTendonActiveFiberForce(state, 1)``): the fibre
spans the path less the tendon slack length, lengthens at the path's speed times cos(pennation),
and its active force F_o f_L f_V cos(alpha) is the strength; a fibre at or below its minimum length
has none. The passive fibre force along the tendon, F_o f_P cos(alpha), is returned beside it
(OpenSim's static optimization leaves it out). One difference: OpenSim's Millard muscle
evaluates the pennation angle at the normalised fibre length here (a slip in its code); we use the
fibre length, which is the same for unpennated muscles. :func:`compliant_tendon_strength` is
the compliant-tendon alternative (isometric equilibrium at full and at no activation).
"""

from __future__ import annotations

import functools

import casadi as ca
import numpy as np

from .. import mathops as mo
from ..errors import ModelError, SolverError
from ..model import Muscle
from ..muscle import degroote2016, millard2012, thelen2003
from ..muscle.equilibrium import solve_isometric_equilibrium
from ..muscle.families import curve_family, minimum_fiber_length
from ..muscle.pennation import fiber_length_from_projection, pennation_angle
from ..native import native_or_warn
from ..native.batch import map_frames
from ..native.cache import digest, source_digest
from ..native.mode import jit_choice
from ..native.simd import recalled_machine_code, remembered_machine_code

STRENGTH_INDEX = "strength_index"


def compliant_tendon_strength(muscles: list[Muscle], mt_length) -> tuple[np.ndarray, np.ndarray]:
    """(active strength, passive force) in N, (N, M), of compliant-tendon muscles in isometric
    equilibrium: the tendon force at full activation less that at activation 0 (the muscle's
    floor where it has one), and the latter."""
    ones = np.ones(np.shape(mt_length))
    full = solve_isometric_equilibrium(muscles, mt_length, ones)
    rest = solve_isometric_equilibrium(muscles, mt_length, 0 * ones)
    for state, level in ((full, "1"), (rest, "0")):
        if not state.converged.all():
            frame = int(np.argmax(~state.converged.all(axis=1)))
            raise SolverError(f"frame {frame}: isometric equilibrium at activation {level} "
                             f"failed: " + "; ".join(state.failures([m.name for m in muscles])))
    return full.tendon_force - rest.tendon_force, rest.tendon_force


def rigid_tendon_strength(muscles: list[Muscle], mt_length, mt_speed, *,
                          jit: bool | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(active strength, passive force) in N, both (N, M), from muscle–tendon lengths (m) and
    lengthening speeds (m/s), each (N, M): one mapped call of :func:`_strength_function`, or
    with ``jit`` its four-lane machine code where AVX2 is available (compiled once, cached);
    by default that code where the cache has it (:mod:`brachium.native.mode`)."""
    shape = np.shape(mt_length)
    choice = jit_choice(jit)
    if choice is None:
        native = recalled_machine_code(STRENGTH_INDEX, _strength_key(tuple(muscles)))
    else:
        native = (native_or_warn(_native_strength(tuple(muscles)), "muscle strength")
                  if choice else None)
    if native is not None:
        active, passive = native(np.reshape(mt_length, (-1, shape[-1])),
                                 np.reshape(mt_speed, (-1, shape[-1])))
        return active.reshape(shape), passive.reshape(shape)
    active, passive = map_frames(_strength_function(tuple(muscles)), mt_length, mt_speed)
    return active.reshape(shape), passive.reshape(shape)


@functools.lru_cache(maxsize=16)
def _native_strength(muscles: tuple[Muscle, ...]):
    """Machine code of :func:`_strength_function`, found again from the muscles alone by a later
    process (building the expressions of Millard curves takes seconds on MoBL-ARMS)."""
    return remembered_machine_code(STRENGTH_INDEX, _strength_key(muscles),
                                   lambda: _strength_function(muscles))


@functools.lru_cache(maxsize=16)
def _strength_key(muscles: tuple[Muscle, ...]) -> str:
    return digest(repr(muscles), source_digest())


@functools.lru_cache(maxsize=16)
def _strength_function(muscles: tuple[Muscle, ...]) -> ca.Function:
    """(l^MT (M), v^MT (M)) -> (active strength (M), passive force (M)), in N."""
    length, speed = ca.SX.sym("mt_length", len(muscles)), ca.SX.sym("mt_speed", len(muscles))
    pairs = [_one(m, length[j], speed[j]) for j, m in enumerate(muscles)]
    return ca.Function("rigid_tendon_strength", [length, speed],
                       [ca.vertcat(*(a for a, _ in pairs)), ca.vertcat(*(p for _, p in pairs))])


def _one(muscle: Muscle, mt_length, mt_speed):
    """Active strength and passive force of one muscle (symbolic or numeric)."""
    family = curve_family(muscle)
    if family is thelen2003:
        curves, force_velocity = muscle.curves, thelen2003.force_velocity
    elif family is millard2012:
        curves, force_velocity = millard2012.build(muscle.curves, True), millard2012.force_velocity
    elif family is degroote2016:
        curves, force_velocity = muscle.curves, lambda v, _: degroote2016.force_velocity(v)
    else:
        raise ModelError(f"muscle '{muscle.name}': rigid-tendon strength is defined for "
                         "Thelen2003, Millard2012 and DeGrooteFregly2016 muscles; use "
                         "strength='max_isometric'")
    fiber = fiber_length_from_projection(mt_length - muscle.tendon_slack_length,
                                         muscle.fiber_width)
    cos_alpha = mo.cos(pennation_angle(fiber, muscle.fiber_width,
                                       muscle.maximum_pennation_angle))
    lceN = fiber / muscle.optimal_fiber_length
    vN = mt_speed * cos_alpha / family.velocity_unit(muscle)
    engaged = fiber > minimum_fiber_length(muscle)
    active = (muscle.max_isometric_force * family.active_force_length(lceN, curves)
              * force_velocity(vN, curves) * cos_alpha)
    passive = muscle.max_isometric_force * family.passive_force_length(lceN, curves) * cos_alpha
    return mo.where(engaged, active, 0.0), mo.where(engaged, passive, 0.0)
