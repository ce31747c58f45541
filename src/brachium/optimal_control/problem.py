"""A muscle-driven optimal control problem: what to find, independent of how it is transcribed.

States x = (q, q̇, activations[, fibre lengths]) with OpenSim's names (``r_elbow_flex``,
``r_elbow_flex_u``, ``BIC.activation``, ``BIC.fiber_length``), controls u = excitations in
[0, 1] and, for each compliant-tendon muscle, its normalised fibre velocity
(``BIC.normalized_fiber_velocity``, in [−1, 1]) with the fibre's force balance held at every
node (implicit contraction dynamics, De Groote-Fregly muscles). The dynamics are those of
``brachium.simulate`` for the same model (``motion.muscle_ode.muscle_driven_ode``), so a solution replays by
forward simulation. Objectives: final time, control effort ∫ Σ u² dt, tracking of
coordinates; constraints: bounds, initial and final values, zero accelerations at either end,
and path constraints (:class:`PathConstraint`: bounds on functions of the states and controls at
every node, such as the glenohumeral stability cone).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..dynamics import free_coordinates
from ..errors import InputError
from ..model import Model
from ..motion.muscle_ode import compliant_muscles, muscle_driven_ode
from ..muscle import degroote2016
from ..muscle.families import curve_family, minimum_fiber_length
from ..validation.units import coordinate_value

SPEED_LIMIT = 50.0          # rad/s (or m/s): default bound on every speed
FIBER_LENGTH_RANGE = (0.2, 1.8)   # x optimal fibre length: the De Groote-Fregly curves' span
SCHEMES = ("trapezoidal", "hermite-simpson")


@dataclass(frozen=True)
class PathConstraint:
    """``lower`` <= ``function``(x, u) <= ``upper`` at every node, ``function`` a CasADi function
    of the states and controls (unscaled, as :class:`OptimalControlProblem` names them) with one
    output of ``len(labels)`` rows; ``labels`` name the rows in messages."""

    name: str
    function: ca.Function
    labels: tuple[str, ...]
    lower: float = -np.inf
    upper: float = 0.0

    def __post_init__(self):
        if self.function.nnz_out(0) != len(self.labels):
            raise InputError(f"path constraint '{self.name}': {self.function.nnz_out(0)} rows "
                             f"but {len(self.labels)} labels")
        if not self.lower <= self.upper:
            raise InputError(f"path constraint '{self.name}': lower {self.lower} above upper "
                             f"{self.upper}")


@dataclass(frozen=True)
class OptimalControlProblem:
    """``final_time``: a value (s) or (lower, upper) bounds (free final time). ``initial`` and
    ``final``: state values by name (unnamed states are free within their bounds).
    ``bounds``: state bounds by name, over the defaults (coordinate ranges, speeds within
    ±50, activations in [0, 1]). ``rest_acceleration``: q̈ = 0 at the start and the end.
    Objective: ``time_weight``·t_f + ``effort_weight``·∫ Σ e² dt + Σ ``tracking`` weight ·
    ∫ (y − y_ref(t))² dt, where ``tracking`` maps a state (a coordinate, an activation) or an
    excitation (by muscle name: EMG tracking) to (times, values, weight); the reference's time
    span is stretched onto [0, t_f]. ``path_constraints`` hold at every node."""

    model: Model
    final_time: float | tuple[float, float] = (0.01, 2.0)
    initial: dict[str, float] = field(default_factory=dict)
    final: dict[str, float] = field(default_factory=dict)
    bounds: dict[str, tuple[float, float]] = field(default_factory=dict)
    rest_acceleration: bool = False
    time_weight: float = 1.0
    effort_weight: float = 0.0
    tracking: dict[str, tuple] = field(default_factory=dict)
    nodes: int = 50
    scheme: str = "hermite-simpson"
    path_constraints: tuple[PathConstraint, ...] = ()

    @property
    def system(self):
        """The dynamics in implicit form (``motion.muscle_ode.muscle_driven_ode``)."""
        return muscle_driven_ode(self.model, implicit=True)

    @property
    def state_names(self) -> list[str]:
        return self.system.state_names

    @property
    def control_names(self) -> list[str]:
        """Excitations (by muscle name), then the compliant muscles' fibre velocities."""
        return list(self.model.muscle_names) + [
            f"{self.model.muscles[i].name}.normalized_fiber_velocity"
            for i in compliant_muscles(self.model)]

    def control_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) per control: excitations in [0, 1], fibre velocities in [−1, 1]."""
        m, c = len(self.model.muscles), len(compliant_muscles(self.model))
        return np.r_[np.zeros(m), -np.ones(c)], np.ones(m + c)

    def state_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) per state."""
        names = self.state_names
        lower, upper = np.full(len(names), -np.inf), np.full(len(names), np.inf)
        for i, name in enumerate(names):
            if name in self.model.coordinate_names:
                lower[i], upper[i] = self.model.coordinate(name).range
            elif name.endswith("_u"):
                lower[i], upper[i] = -SPEED_LIMIT, SPEED_LIMIT
            elif name.endswith(".activation"):
                lower[i], upper[i] = 0.0, 1.0
            else:                                      # fibre length
                muscle = self.model.muscle(name.removesuffix(".fiber_length"))
                lower[i] = max(minimum_fiber_length(muscle), FIBER_LENGTH_RANGE[0]
                               * muscle.optimal_fiber_length)
                upper[i] = FIBER_LENGTH_RANGE[1] * muscle.optimal_fiber_length
        for name, (lo, hi) in self.bounds.items():
            i = names.index(name)
            lower[i], upper[i] = lo, hi
        return lower, upper

    def check(self) -> None:
        """Clear errors before solving: unknown names, values outside bounds, impossible bounds,
        coordinates with no muscle to move them."""
        if self.scheme not in SCHEMES:
            raise InputError(f"scheme '{self.scheme}': expected one of {SCHEMES}")
        if self.nodes < 2:
            raise InputError(f"nodes must be >= 2, got {self.nodes}")
        for i in compliant_muscles(self.model):
            if curve_family(self.model.muscles[i]) is not degroote2016:
                raise InputError(f"muscle '{self.model.muscles[i].name}': compliant tendons "
                                 "are transcribed for De Groote-Fregly muscles; use "
                                 "muscle.replace.degroote_muscles(model, rigid_tendon=False)")
        names = self.state_names
        for what, values in (("initial", self.initial), ("final", self.final),
                             ("bounds", self.bounds)):
            unknown = [n for n in values if n not in names]
            if unknown:
                raise InputError(f"{what}: {unknown} are not states of model "
                                 f"'{self.model.name}' ({names})")
        _check_tracking(self.tracking, names + self.control_names, self.model.name)
        for constraint in self.path_constraints:
            shape = (constraint.function.nnz_in(0), constraint.function.nnz_in(1))
            if shape != (len(names), len(self.control_names)):
                raise InputError(f"path constraint '{constraint.name}' takes {shape} states and "
                                 f"controls; the problem has {len(names)} and "
                                 f"{len(self.control_names)}")
        lower, upper = self.state_bounds()
        bad = [n for n, lo, hi in zip(names, lower, upper, strict=True) if not lo <= hi]
        if bad:
            raise InputError(f"bounds of {bad}: lower above upper")
        for what, values in (("initial", self.initial), ("final", self.final)):
            for name, value in values.items():
                i = names.index(name)
                if not lower[i] <= value <= upper[i]:
                    raise InputError(f"{what} {name} = {_state_value(self.model, name, value)} "
                                     f"is outside its range [{_state_value(self.model, name, lower[i])}"
                                     f", {_state_value(self.model, name, upper[i])}]")
        t = self.final_time
        if isinstance(t, tuple) and not 0 < t[0] <= t[1]:
            raise InputError(f"final_time bounds {t}: need 0 < lower <= upper")
        if not isinstance(t, tuple) and not t > 0:
            raise InputError(f"final_time must be > 0, got {t}")
        _check_actuated(self.model, {**self.initial, **self.final})


def _state_value(model, name: str, value: float) -> str:
    """A state's value for messages: a rotational coordinate in rad with degrees beside."""
    if name in model.coordinate_names:
        return coordinate_value(model.coordinate(name), value)
    return f"{value:g}"


def _check_tracking(tracking: dict, names: list[str], model: str) -> None:
    for name, entry in tracking.items():
        if name not in names:
            raise InputError(f"tracking: '{name}' is not a state or a control of model "
                             f"'{model}' ({names})")
        times, values, weight = entry
        times, values = np.asarray(times, float), np.asarray(values, float)
        if times.ndim != 1 or times.shape != values.shape or len(times) < 2:
            raise InputError(f"tracking '{name}': times and values must be two 1-D arrays of "
                             f"the same length (>= 2), got {times.shape} and {values.shape}")
        if not np.all(np.diff(times) > 0) or not np.all(np.isfinite(values)):
            raise InputError(f"tracking '{name}': times must increase and values be finite")
        if not weight >= 0:
            raise InputError(f"tracking '{name}': weight must be >= 0, got {weight}")


def _check_actuated(model: Model, values: dict) -> None:
    """Every free coordinate that must move has a muscle with a moment arm about it somewhere
    (20 sampled postures: their paths are not the user's, so not checked or warned about)."""
    from ..analysis.geometry import raw_geometry
    from ..compile import compile_model, sample_postures

    arms = raw_geometry(compile_model(model), sample_postures(model, 20))[1]   # (N, M, C)
    for name in free_coordinates(model):
        if name in values and not np.any(np.abs(arms[:, :, model.coordinate_index(name)]) > 1e-9):
            raise InputError(f"no muscle of model '{model.name}' crosses coordinate '{name}'")
