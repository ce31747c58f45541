"""A model reduced to the coordinates a movement uses: every other independent coordinate locked
at its default value, only the muscles that cross a free coordinate kept (seed 000 on a whole-arm
model: the elbow and forearm free, the muscles that cross them), and optionally their paths
replaced by fitted polynomials of the free coordinates (:func:`brachium.fit_paths`), smooth for
the optimizer where the wrapping paths have corners."""

from __future__ import annotations

from dataclasses import replace

from ..analysis.path_fit import PathFit, fit_paths
from ..compile import crossed_coordinates
from ..errors import InputError
from ..model import Model


def with_free_coordinates(model: Model, free: list[str]) -> Model:
    """``model`` with only the coordinates ``free`` unlocked (each independent, not locked)
    and only the muscles whose paths cross at least one of them."""
    independent = set(model.independent_coordinate_names)
    for name in free:
        if name not in independent or model.coordinate(name).locked:
            raise InputError(f"'{name}' is not a free coordinate of model '{model.name}'")
    locked = model.with_locked([c.name for c in model.coordinates
                                if c.name in independent and c.name not in free and not c.locked])
    muscles = tuple(m for m in locked.muscles if set(free) & crossed_coordinates(model, m))
    if not muscles:
        raise InputError(f"no muscle of model '{model.name}' crosses {', '.join(free)}")
    return replace(locked, muscles=muscles)


def with_fitted_paths(model: Model, fit: PathFit) -> Model:
    """``model`` with each muscle's path replaced by its fitted polynomial."""
    return replace(model, muscles=tuple(replace(m, path=fit.path(m.name).path)
                                        for m in model.muscles))


def fitted(model: Model, order: int, samples: int = 300, seed: int = 0, paths: str = "model"
           ) -> tuple[Model, PathFit]:
    """(``model`` on fitted paths, the fit): each muscle's path (``paths``: the model's, or
    ``"smooth"``) fitted over the ranges of the model's free coordinates."""
    fit = fit_paths(model, order=order, samples=samples, seed=seed, paths=paths)
    return with_fitted_paths(model, fit), fit
