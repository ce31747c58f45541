"""Which curve module evaluates a muscle: the ``curves`` dataclass type picks the family."""

from __future__ import annotations

from types import ModuleType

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


def clamp_activation(muscle: Muscle, activation):
    """Thelen muscles use max(a, minimum_activation) as OpenSim does; others use a as given."""
    from .. import mathops as mo

    if isinstance(muscle.curves, Thelen2003Curves):
        return mo.clip(activation, muscle.minimum_activation, 1.0)
    return mo.clip(activation, 0.0, 1.0)
