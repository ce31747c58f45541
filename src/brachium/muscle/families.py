"""Which curve module evaluates a muscle: the ``curves`` dataclass type picks the family.

A family module provides ``ACTIVATION_FLOOR`` (activation used as max(a, minimum_activation)),
``RIGID_TENDON_SLACK_AT_MINIMUM`` (a rigid-tendon fibre held at its floor carries no force),
``active_force_length(lceN, p)``, ``passive_force_length(lceN, p)``,
``tendon_force_length(strain, p)``, ``tendon_force_length_derivative(strain, p)``,
``fiber_velocity(activation, fal, force, p)`` (normalised), ``velocity_unit(muscle)`` (m/s per
normalised velocity) and ``minimum_normalized_fiber_length(p)``; p is a muscle's ``curves`` or
what :func:`stack_curves` makes of several. A family whose curves cannot be stacked field by
field (per-muscle curve objects) also provides ``stack(muscles)``.
"""

from __future__ import annotations

from types import ModuleType, SimpleNamespace

import numpy as np

from .. import mathops as mo
from ..errors import ModelError
from ..model import (
    DeGrooteFregly2016Curves,
    Millard2012Curves,
    Muscle,
    Schutte1993Curves,
    Thelen2003Curves,
    Thelen2003DeprecatedCurves,
)
from . import (
    degroote2016,
    millard2012,
    pennation,
    schutte1993,
    thelen2003,
    thelen2003_deprecated,
)

FAMILIES: dict[type, ModuleType] = {
    Thelen2003Curves: thelen2003,
    DeGrooteFregly2016Curves: degroote2016,
    Millard2012Curves: millard2012,
    Schutte1993Curves: schutte1993,
    Thelen2003DeprecatedCurves: thelen2003_deprecated,
}


def curve_family(muscle: Muscle) -> ModuleType:
    """The module with ``active_force_length``, ``passive_force_length`` and
    ``tendon_force_length`` for this muscle's curves."""
    family = FAMILIES.get(type(muscle.curves))
    if family is None:
        raise ModelError(f"muscle '{muscle.name}': {muscle.curves.kind} force curves are not "
                         "implemented yet; its path (lengths, moment arms) is available")
    return family


def stack_curves(family: ModuleType, muscles: list[Muscle]):
    """The curves of muscles of one family as one parameter object for (N, K) arrays: the
    family's ``stack`` where it has one, else each curve field as an array of shape (K,)."""
    if hasattr(family, "stack"):
        return family.stack(muscles)
    fields = muscles[0].curves.__dataclass_fields__
    return SimpleNamespace(**{name: np.array([getattr(m.curves, name) for m in muscles])
                              for name in fields})


def minimum_fiber_length(muscle: Muscle) -> float:
    """Shortest admissible fibre length (m): the pennation limit, the family's own floor
    (Millard: min_norm_active_fiber_length x l_o), and never below 1e-6 l_o."""
    lo = muscle.optimal_fiber_length
    pennation_limit = float(pennation.minimum_fiber_length(lo, muscle.pennation_angle_at_optimal,
                                                           muscle.maximum_pennation_angle))
    floor = curve_family(muscle).minimum_normalized_fiber_length(muscle.curves) * lo
    return max(pennation_limit, floor, 1e-6 * lo)


def clamp_activation(family: ModuleType, minimum_activation, activation):
    """Activation as the family uses it: within [minimum_activation, 1] where the family has an
    activation floor (Thelen, Millard, as OpenSim), else within [0, 1]. Works on arrays and
    symbols."""
    floor = minimum_activation if family.ACTIVATION_FLOOR else 0.0
    return mo.clip(activation, floor, 1.0)
