"""Fitted muscle paths: per muscle, one polynomial of the coordinates it crosses whose value is
the muscle–tendon length (m) and whose negative gradient is its moment arms (m), fitted by least
squares to both at sampled postures — the kind of function OpenSim's ``PolynomialPathFitter``
fits and its ``FunctionBasedPath`` evaluates, so a fit can be written into an ``.osim`` file
that OpenSim and Moco use as it is.

A polynomial of order p in d coordinates has every term whose exponents sum to at most p, in
OpenSim's ``MultivariatePolynomialFunction`` order (exponent tuples ascending, the first
coordinate's power changing slowest). The errors are measured at postures of their own, not the
ones fitted.
"""

from __future__ import annotations

import json
import math
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..compile import crossed_coordinates
from ..errors import BrachiumWarning, InputError, ModelError
from ..io.atomic import write_atomic
from ..model import FunctionBasedPath, Model
from ..path.function_path import (
    function_path_geometry,
    polynomial_basis,
    polynomial_exponents,
    scaled_least_squares,
)
from ..results import Result
from ..validation.motion import as_motion, motion_coordinates
from ..validation.paths import input_file, output_file
from ..validation.postures import as_postures
from .geometry import lengths_and_moment_arms

CHECK_SHARE = 0.25
"""Postures drawn for measuring the errors, as a share of those fitted (at least 100)."""


class PathFitWarning(BrachiumWarning):
    """Fitted paths evaluated outside the coordinate ranges they were fitted over."""


@dataclass(frozen=True)
class FittedPath:
    """One muscle's fitted ``path`` (a :class:`~brachium.model.FunctionBasedPath`: the
    coordinates it crosses, the polynomial's order and coefficients, and the ranges (min, max)
    of each of its coordinates it was fitted over)."""

    muscle: str
    path: FunctionBasedPath

    @property
    def ranges(self) -> tuple[tuple[float, float], ...]:
        """(min, max) of each coordinate the polynomial was fitted over (rad or m)."""
        return self.path.ranges

    @property
    def coordinates(self) -> tuple[str, ...]:
        """The coordinates the polynomial takes (model names)."""
        return self.path.coordinates

    @property
    def order(self) -> int:
        """The polynomial's order."""
        return self.path.order

    @property
    def coefficients(self) -> tuple[float, ...]:
        """The polynomial's coefficients, in OpenSim's term order (m, coordinates in rad or m)."""
        return self.path.coefficients

    def evaluate(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lengths (N,) m and moment arms -dl/dx (N, d) at x (N, d), columns as
        ``coordinates``."""
        return function_path_geometry(self.path, x)


def fit_polynomial(x: np.ndarray, lengths: np.ndarray, arms: np.ndarray, order: int
                   ) -> np.ndarray:
    """Coefficients (T,) of the order-``order`` polynomial whose values best match ``lengths``
    (N,) and whose negative gradients best match ``arms`` (N, d) at x (N, d), all in the same
    least-squares sense (m); columns scaled to unit norm for the solve."""
    values, slopes = polynomial_basis(x, polynomial_exponents(x.shape[1], order))
    design = np.vstack([values, -slopes.transpose(1, 0, 2).reshape(-1, values.shape[1])])
    return scaled_least_squares(design, np.concatenate([lengths, arms.T.reshape(-1)]))


@dataclass(frozen=True)
class PathFit(Result):
    """Fitted paths of a model's muscles and the errors of each against the model's own
    paths (``errors``: muscle, coordinates, order, terms, RMS and largest errors of lengths
    and moment arms in mm, at postures not fitted). Saved with :meth:`save`, loaded with
    :meth:`load`, written into an ``.osim`` file with :meth:`write_osim`."""

    model_name: str
    paths: tuple[FittedPath, ...]
    errors: pd.DataFrame

    @property
    def success(self) -> bool:
        """Whether every muscle's errors are finite."""
        return bool(np.isfinite(self.errors[["length_rms_mm", "moment_arm_rms_mm"]]).all().all())

    @property
    def message(self) -> str:
        """The largest RMS errors, of lengths and of moment arms, and their muscles."""
        worst = self.errors.loc[self.errors["length_rms_mm"].idxmax()]
        arms = self.errors.loc[self.errors["moment_arm_rms_mm"].idxmax()]
        return (f"{len(self.paths)} muscle paths of {self.model_name} fitted: RMS errors up to "
                f"{worst.length_rms_mm:.3g} mm in length ({worst.muscle}) and "
                f"{arms.moment_arm_rms_mm:.3g} mm in moment arm ({arms.muscle})")

    def to_dataframe(self) -> pd.DataFrame:
        """The errors table, one row per muscle."""
        return self.errors

    def tables(self) -> dict[str, pd.DataFrame]:
        """``errors.csv`` for :meth:`write` (the fit itself: :meth:`save`)."""
        return {"errors": self.errors}

    def summary(self) -> dict:
        """The model's name and the number of muscles fitted."""
        return {"model": self.model_name, "muscles": len(self.paths)}

    def path(self, muscle: str) -> FittedPath:
        """The fitted path of ``muscle``."""
        for fitted in self.paths:
            if fitted.muscle == muscle:
                return fitted
        raise InputError(f"no fitted path for muscle '{muscle}' in the fit of "
                         f"{self.model_name}")

    def lengths_and_moment_arms(self, model: Model, q) -> tuple[np.ndarray, np.ndarray]:
        """Lengths (N, M) m and moment arms (N, M, C) m of the fitted paths at postures q
        (N, C) of ``model``, muscles and coordinates in model order; a :class:`PathFitWarning`
        names each coordinate used outside the range it was fitted over."""
        q = as_postures(model, q)
        lengths = np.full((len(q), len(model.muscles)), np.nan)
        arms = np.zeros((len(q), len(model.muscles), len(model.coordinates)))
        outside: dict[str, tuple[int, tuple[float, float]]] = {}
        for m, muscle in enumerate(model.muscle_names):
            fitted = self.path(muscle)
            columns = [model.coordinate_index(name) for name in fitted.coordinates]
            x = q[:, columns]
            for name, k, (lo, hi) in zip(fitted.coordinates, range(x.shape[1]), fitted.ranges,
                                         strict=True):
                count = int(((x[:, k] < lo - 1e-12) | (x[:, k] > hi + 1e-12)).sum())
                if count:
                    outside[name] = (max(count, outside.get(name, (0,))[0]), (lo, hi))
            lengths[:, m], arms[:, m, columns] = fitted.evaluate(x)
        for name, (count, (lo, hi)) in outside.items():
            warnings.warn(f"fitted paths of {self.model_name} used outside their range: "
                          f"{name} at {count:,} of {len(q):,} postures (fitted over "
                          f"{_shown(model, name, lo)} to {_shown(model, name, hi)})",
                          PathFitWarning, stacklevel=2)
        return lengths, arms

    def save(self, path: str | Path) -> Path:
        """The fit as JSON (atomically): paths and errors."""
        target = output_file(path, "fit file")
        document = {"model": self.model_name, "paths": [_as_dict(p) for p in self.paths],
                    "errors": self.errors.to_dict(orient="records")}
        return write_atomic(target, lambda out: json.dump(document, out, indent=1))

    @classmethod
    def load(cls, path: str | Path) -> PathFit:
        """A fit saved by :meth:`save`."""
        source = input_file(path, "fit file")
        try:
            document = json.loads(source.read_text())
            paths = tuple(FittedPath(p["muscle"], FunctionBasedPath(
                tuple(p["coordinates"]), int(p["order"]), tuple(map(float, p["coefficients"])),
                tuple(tuple(map(float, r)) for r in p["ranges"]))) for p in document["paths"])
            return cls(document["model"], paths, pd.DataFrame(document["errors"]))
        except (json.JSONDecodeError, KeyError, TypeError, ValueError, ModelError) as error:
            raise InputError(f"{source}: not a path fit saved by brachium ({error})") from None

    def write_osim(self, model: Model, source: str | Path, target: str | Path) -> Path:
        """``source`` (the ``.osim`` file of ``model``) with each fitted muscle's path replaced
        by an OpenSim ``FunctionBasedPath`` (a ``MultivariatePolynomialFunction`` of its
        coordinates), written atomically to ``target``."""
        source = input_file(source, "model file")
        tree = ET.parse(source)
        joint_of = {c.name: j.name for j in model.joints for c in j.coordinates}
        fitted = {p.muscle: p for p in self.paths}
        replaced = set()
        for element in tree.iter():
            if element.get("name") in fitted and element.find("GeometryPath") is not None:
                _replace_path(element, fitted[element.get("name")], joint_of)
                replaced.add(element.get("name"))
        missing = sorted(set(fitted) - replaced)
        if missing:
            raise InputError(f"{source}: no GeometryPath of muscle '{missing[0]}' to replace")
        ET.indent(tree)
        return write_atomic(output_file(target, "model file"),
                            lambda out: tree.write(out, encoding="unicode", xml_declaration=True))


def fit_paths(model: Model, *, order: int = 4, samples: int = 2000, postures=None,
              motion=None, spread: float = math.radians(10.0), seed: int = 0,
              jit: bool | None = None, paths: str = "model") -> PathFit:
    """Fit every muscle's path (:class:`PathFit`): a polynomial of order ``order`` in the
    coordinates it crosses, to the lengths and moment arms of the model's paths (repaired
    where impossible, :mod:`brachium.path_checks`), at ``samples`` postures drawn (``seed``)
    uniformly within the free coordinates' ranges; or around a ``motion`` (a table of
    coordinates, a ``.mot``/``.sto`` file or (N, C) postures): each draw a frame of it with
    every free coordinate moved uniformly within ``spread`` (rad or m) and kept in its range,
    as OpenSim's ``PolynomialPathFitter`` samples; or at ``postures`` (N, C) given. The errors
    are measured at postures of their own, drawn the same way (around ``postures`` where
    those are given). ``jit`` and ``paths`` (``"smooth"``: fit the shortest paths around the
    model's surfaces, not OpenSim's wrapping of them): as :func:`brachium.lengths_and_moment_arms`;
    postures where a smooth path was not found are left out of that muscle's fit."""
    if not model.muscles:
        raise InputError(f"model '{model.name}' has no muscles to fit")
    if not (isinstance(order, int) and 1 <= order <= 12):
        raise InputError(f"order={order!r}: use an integer from 1 to 12")
    if postures is not None and motion is not None:
        raise InputError("give postures or a motion to fit around, not both")
    if not (math.isfinite(spread) and spread >= 0):
        raise InputError(f"spread={spread!r}: a distance in rad (or m) >= 0")
    free = _free_coordinates(model)
    rng = np.random.default_rng(seed)
    around = None if motion is None else _motion_postures(model, motion)
    fitted_q = (_draw(model, free, samples, rng, around, spread) if postures is None
                else as_postures(model, postures, "postures"))
    ranges = {i: model.coordinates[i].range if postures is None and around is None else
              (float(fitted_q[:, i].min()), float(fitted_q[:, i].max())) for i in free}
    check_q = _draw(model, free, max(100, int(CHECK_SHARE * len(fitted_q))), rng,
                    around if postures is None else fitted_q, spread)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", BrachiumWarning)    # the model's own path warnings
        all_lengths, all_arms = lengths_and_moment_arms(model, np.vstack([fitted_q, check_q]),
                                                        jit=jit, paths=paths)
    n = len(fitted_q)
    lengths, arms, check_lengths, check_arms = (all_lengths[:n], all_arms[:n], all_lengths[n:],
                                                all_arms[n:])
    paths, rows = [], []
    for m, muscle in enumerate(model.muscle_names):
        crosses = crossed_coordinates(model, model.muscles[m])
        crossed = [i for i in free if model.coordinates[i].name in crosses]
        if not crossed:
            raise InputError(f"muscle '{muscle}' crosses none of the free coordinates: "
                             "nothing to fit (lock fewer, or leave the muscle out)")
        terms = math.comb(len(crossed) + order, order)
        if terms > (1 + len(crossed)) * len(fitted_q):
            raise InputError(f"muscle '{muscle}': {terms} terms of order {order} in "
                             f"{len(crossed)} coordinates need more than {len(fitted_q)} "
                             "postures")
        found = np.isfinite(lengths[:, m])
        x = fitted_q[found][:, crossed]
        coefficients = fit_polynomial(x, lengths[found, m], arms[found, m][:, crossed], order)
        path = FittedPath(muscle, FunctionBasedPath(
            tuple(model.coordinates[i].name for i in crossed), order, tuple(coefficients.tolist()),
            tuple(ranges[i] for i in crossed)))
        paths.append(path)
        checked = np.isfinite(check_lengths[:, m])
        rows.append(_errors(path, check_q[checked][:, crossed], check_lengths[checked, m],
                            check_arms[checked, m][:, crossed]))
    return PathFit(model.name, tuple(paths), pd.DataFrame(rows))


def _motion_postures(model: Model, motion) -> np.ndarray:
    """(N, C) postures of a motion: a table or file of coordinates, or postures as given."""
    if isinstance(motion, np.ndarray | list | tuple):
        return as_postures(model, motion, "motion")
    return motion_coordinates(model, as_motion(motion), source="motion")


def _draw(model: Model, free: list[int], n: int, rng, around: np.ndarray | None,
          spread: float) -> np.ndarray:
    """(n, C) postures: uniform within the free coordinates' ranges, or each around a random
    frame of ``around`` within ``spread``, kept in range; the others at their defaults (or the
    frame's values)."""
    lo, hi = np.array([model.coordinates[i].range for i in free]).reshape(-1, 2).T
    if around is None:
        q = np.tile([c.default_value for c in model.coordinates], (n, 1))
        q[:, free] = lo + (hi - lo) * rng.random((n, len(free)))
        return q
    q = around[rng.integers(len(around), size=n)].copy()
    q[:, free] = np.clip(q[:, free] + rng.uniform(-spread, spread, (n, len(free))), lo, hi)
    return q


def _free_coordinates(model: Model) -> list[int]:
    """Indices of the coordinates postures vary: independent and not locked."""
    independent = set(model.independent_coordinate_names)
    return [i for i, c in enumerate(model.coordinates) if c.name in independent and not c.locked]


def _errors(path: FittedPath, x, lengths, arms) -> dict:
    ours, our_arms = path.evaluate(x)
    length_gap, arm_gap = 1000 * (ours - lengths), 1000 * (our_arms - arms)
    return {"muscle": path.muscle, "coordinates": " ".join(path.coordinates),
            "order": path.order, "terms": len(path.coefficients),
            "length_rms_mm": float(np.sqrt(np.mean(length_gap**2))),
            "length_max_mm": float(np.abs(length_gap).max()),
            "moment_arm_rms_mm": float(np.sqrt(np.mean(arm_gap**2))) if arm_gap.size else 0.0,
            "moment_arm_max_mm": float(np.abs(arm_gap).max()) if arm_gap.size else 0.0}


def _as_dict(path: FittedPath) -> dict:
    return {"muscle": path.muscle, "coordinates": list(path.coordinates), "order": path.order,
            "coefficients": list(path.coefficients), "ranges": [list(r) for r in path.ranges]}


def _shown(model: Model, name: str, value: float) -> str:
    if model.coordinate(name).motion_type == "rotational":
        return f"{math.degrees(value):.4g} deg"
    return f"{value:.4g} m"


def _replace_path(muscle: ET.Element, path: FittedPath, joint_of: dict[str, str]) -> None:
    """Swap the muscle element's GeometryPath for the FunctionBasedPath of ``path``."""
    old = muscle.find("GeometryPath")
    new = ET.Element("FunctionBasedPath", {"name": "path"})          # OpenSim 4.5+: `path`
    ET.SubElement(new, "coordinate_paths").text = " ".join(
        f"/jointset/{joint_of[c]}/{c}" for c in path.coordinates)
    function = ET.SubElement(ET.SubElement(new, "length_function"),
                             "MultivariatePolynomialFunction")
    ET.SubElement(function, "coefficients").text = " ".join(repr(c) for c in path.coefficients)
    ET.SubElement(function, "dimension").text = str(len(path.coordinates))
    ET.SubElement(function, "order").text = str(path.order)
    muscle.insert(list(muscle).index(old), new)
    muscle.remove(old)
