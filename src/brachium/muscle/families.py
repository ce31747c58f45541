"""Which curve module evaluates a muscle: the ``curves`` dataclass type picks the family."""

from __future__ import annotations

from types import ModuleType

from .. import mathops as mo
from ..errors import ModelError
from ..model import DeGrooteFregly2016Curves, Muscle, Thelen2003Curves
from . import degroote2016, thelen2003

FAMILIES: dict[type, ModuleType] = {
    Thelen2003Curves: thelen2003,
    DeGrooteFregly2016Curves: degroote2016,
}


def curve_family(muscle: Muscle) -> ModuleType:
    """The module with ``active_force_length``, ``passive_force_length`` and
    ``tendon_force_length`` for this muscle's curves."""
    family = FAMILIES.get(type(muscle.curves))
    if family is None:
        raise ModelError(f"muscle '{muscle.name}': {muscle.curves.kind} force curves are not "
                         "implemented yet; its path (lengths, moment arms) is available")
    return family


def clamp_activation(family: ModuleType, minimum_activation, activation):
    """Activation as the family uses it: within [minimum_activation, 1] where the family has an
    activation floor (Thelen, as OpenSim), else within [0, 1]. Works on arrays and symbols."""
    floor = minimum_activation if family.ACTIVATION_FLOOR else 0.0
    return mo.clip(activation, floor, 1.0)
