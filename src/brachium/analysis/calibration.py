"""Parameter determination (seed 000): fit optimal fibre length, tendon slack length and peak
isometric force of chosen muscles so the model's isometric torque-angle curves match measured
ones, keeping every fitted muscle's normalised fibre length within limits over the protocols.

Bounded least squares (scipy ``least_squares``) on parameter multipliers. Residuals are
(model - measured) / peak |measured| per protocol, so protocols weigh alike, plus a penalty on
fibre lengths outside the limits. The error reported per protocol is the RMS in N·m and the
normalised E = RMS / peak |measured torque| of that protocol (the paper's normalisation is not
stated; this is ours).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..compile import compile_model
from ..errors import InputError
from ..model import Model
from ..muscle.equilibrium import solve_isometric_equilibrium
from ..results import Result
from ..validation.paths import input_file
from .geometry import evaluate_geometry
from .protocols import Protocol

PARAMETERS = ("optimal_fiber_length", "tendon_slack_length", "max_isometric_force")
FIBER_PENALTY = 10.0
REQUIRED_COLUMNS = ("protocol", "angle_deg", "torque_Nm")


@dataclass(frozen=True)
class TorqueCurve:
    """Measured maximum isometric torque (N·m) of one protocol at angles (deg)."""

    protocol: Protocol
    angles_deg: np.ndarray
    torque: np.ndarray


@dataclass(frozen=True)
class CalibrationResult(Result):
    """The fitted model, a parameter table, RMS errors before/after (N·m) and normalised E per
    protocol, fibre-length range of the fitted muscles after the fit, and solver status."""

    model: Model
    parameters: pd.DataFrame
    errors: pd.DataFrame
    fiber_length_range: tuple[float, float]
    success: bool
    message: str
    curves: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]  # angle, data, before, after

    def to_dataframe(self) -> pd.DataFrame:
        """The fitted parameters, one row per muscle."""
        return self.parameters

    def tables(self) -> dict[str, pd.DataFrame]:
        return {"fitted_parameters": self.parameters, "errors": self.errors}

    def figures(self, folder: Path) -> list[Path]:
        from ..plots import plot_calibration

        return [plot_calibration(self.curves, folder / "calibration.png")]

    def summary(self) -> dict:
        low, high = self.fiber_length_range
        return {"normalized_fiber_length_range": [low, high]}


def parse_protocol(text: str, model: Model, known: dict[str, Protocol]) -> Protocol:
    """A built-in protocol name, or ``coordinate+`` / ``coordinate-`` optionally followed by
    ``@other=deg,other=deg`` (fixed coordinates), e.g. ``elbow_flexion+@pro_sup=-90``."""
    if text in known:
        return known[text]
    head, _, fixed = text.partition("@")
    if head[-1:] not in "+-" or head[:-1] not in model.coordinate_names:
        raise InputError(f"protocol '{text}': not a built-in protocol ({sorted(known)}) nor "
                         "'coordinate+' / 'coordinate-' with an optional '@coord=deg,...'")
    values = {}
    for item in filter(None, fixed.split(",")):
        name, sep, value = item.partition("=")
        try:
            values[name] = float(value)
        except ValueError:
            raise InputError(f"protocol '{text}': '{item}' must be coordinate=degrees") from None
        if name not in model.coordinate_names:
            raise InputError(f"protocol '{text}': '{name}' is not a coordinate of model "
                             f"'{model.name}' ({model.coordinate_names})")
    coordinate = head[:-1]
    return Protocol(text, coordinate, 1 if head[-1] == "+" else -1, coordinate, (), values)


def read_torque_curves(path: str | Path, model: Model, known: dict[str, Protocol]) -> list[TorqueCurve]:
    """Measured curves from a CSV with columns protocol, angle_deg, torque_Nm; errors name the
    file, row (as a spreadsheet numbers it) and column."""
    path = input_file(path, "torque data")
    try:
        table = pd.read_csv(path, dtype=str)
    except (OSError, UnicodeDecodeError, pd.errors.ParserError,
            pd.errors.EmptyDataError) as err:
        raise InputError(f"{path}: cannot read torque data ({err})") from None
    if table.empty:
        raise InputError(f"{path}: no rows of torque data")
    missing = [c for c in REQUIRED_COLUMNS if c not in table.columns]
    if missing:
        raise InputError(f"{path}: missing column(s) {missing}; need {list(REQUIRED_COLUMNS)}")
    for column in ("angle_deg", "torque_Nm"):
        values = pd.to_numeric(table[column], errors="coerce")
        bad = np.flatnonzero(~np.isfinite(values.to_numpy(float)))
        if bad.size:
            raise InputError(f"{path}: row {bad[0] + 2}, column '{column}': "
                             f"'{table[column].iloc[bad[0]]}' is not a number")
        table[column] = values
    curves = []
    for name, rows in table.groupby("protocol", sort=False):
        try:
            protocol = parse_protocol(str(name), model, known)
        except InputError as err:
            raise InputError(f"{path}: row {rows.index[0] + 2}, column 'protocol': {err}") from None
        lo, hi = np.degrees(model.coordinate(protocol.sweep).range)
        outside = rows[(rows.angle_deg < lo - 1e-9) | (rows.angle_deg > hi + 1e-9)]
        if len(outside):
            row = outside.index[0]
            raise InputError(f"{path}: row {row + 2}, column 'angle_deg': {outside.angle_deg.iloc[0]:g}"
                             f" deg is outside {protocol.sweep}'s range {lo:g}..{hi:g} deg")
        curves.append(TorqueCurve(protocol, rows.angle_deg.to_numpy(float),
                                  rows.torque_Nm.to_numpy(float)))
    return curves


class _Problem:
    """Geometry fixed once; muscle forces recomputed for each trial parameter set."""

    def __init__(self, model, curves, muscles, force, limits):
        self.model, self.curves, self.limits = model, curves, limits
        self.index = [model.muscle_names.index(m) for m in muscles]
        self.force = force
        compiled = compile_model(model)
        self.blocks = []
        for curve in curves:
            q = curve.protocol.postures(model, curve.angles_deg)
            lengths, arms = evaluate_geometry(compiled, q)
            arm = arms[:, :, model.coordinate_index(curve.protocol.coordinate)]
            acting = curve.protocol.direction * arm > 0
            self.blocks.append((lengths, np.where(acting, arm, 0.0)))
        self.lengths = np.vstack([b[0] for b in self.blocks])
        self.fixed = solve_isometric_equilibrium(list(model.muscles), self.lengths, 1.0).tendon_force
        self.initial = [model.muscles[i] for i in self.index]
        self.scale = [max(np.abs(c.torque).max(), 1e-9) for c in curves]

    @property
    def n_parameters(self) -> int:
        n = len(self.index)
        return 2 * n + (1 if self.force == "proportional" else n)

    def muscles(self, x):
        n = len(self.index)
        force = np.full(n, x[2 * n]) if self.force == "proportional" else x[2 * n:]
        return [dataclasses.replace(m, optimal_fiber_length=m.optimal_fiber_length * x[j],
                                    tendon_slack_length=m.tendon_slack_length * x[n + j],
                                    max_isometric_force=m.max_isometric_force * force[j])
                for j, m in enumerate(self.initial)]

    def evaluate(self, x):
        """Model torque per curve and fitted fibre lengths (N_total, n)."""
        muscles = self.muscles(x)
        state = solve_isometric_equilibrium(muscles, self.lengths[:, self.index], 1.0)
        forces = self.fixed.copy()
        forces[:, self.index] = state.tendon_force
        torques, start = [], 0
        for lengths, arm in self.blocks:
            stop = start + len(lengths)
            torques.append((forces[start:stop] * arm).sum(axis=1))
            start = stop
        return torques, state.normalized_fiber_length

    def residuals(self, x):
        torques, lceN = self.evaluate(x)
        fit = [(t - c.torque) / s for t, c, s in zip(torques, self.curves, self.scale, strict=True)]
        lo, hi = self.limits
        penalty = FIBER_PENALTY * np.concatenate([np.maximum(lceN - hi, 0).ravel(),
                                                  np.maximum(lo - lceN, 0).ravel()])
        return np.concatenate(fit + [penalty])


def calibrate(model: Model, curves: list[TorqueCurve], muscles: list[str], *,
              force: str = "proportional", bounds: float = 0.5,
              fiber_length_limits: tuple[float, float] = (0.5, 1.5)) -> CalibrationResult:
    """Fit l_o^M, l_s^T and F_o of ``muscles`` to the measured ``curves``.

    force: "proportional" scales every fitted muscle's F_o by one factor (ratios, i.e. PCSA,
    kept) or "free" (one factor per muscle). bounds: each multiplier stays within 1 ± bounds."""
    from scipy.optimize import least_squares  # on first use: importing scipy costs ~0.5 s
    unknown = [m for m in muscles if m not in model.muscle_names]
    if unknown or not muscles:
        raise InputError(f"muscles to fit: unknown {unknown} (model has {model.muscle_names})")
    if force not in ("proportional", "free"):
        raise InputError(f"force must be 'proportional' or 'free', got '{force}'")
    if not 0 < bounds < 1:
        raise InputError(f"bounds must lie between 0 and 1 (each parameter within 1 ± bounds "
                         f"of its value), got {bounds:g}")
    if not curves:
        raise InputError("no torque curves to fit")
    problem = _Problem(model, curves, muscles, force, fiber_length_limits)
    x0 = np.ones(problem.n_parameters)
    solution = least_squares(problem.residuals, x0, bounds=(1 - bounds, 1 + bounds),
                             x_scale=0.1, diff_step=1e-4, ftol=1e-12, xtol=1e-12, gtol=1e-12)
    return _result(model, problem, x0, solution)


def _result(model, problem, x0, solution) -> CalibrationResult:
    fitted = problem.muscles(solution.x)
    muscles = list(model.muscles)
    for i, m in zip(problem.index, fitted, strict=True):
        muscles[i] = m
    new_model = dataclasses.replace(model, muscles=tuple(muscles))
    rows = [(m0.name, p, getattr(m0, p), getattr(m1, p))
            for m0, m1 in zip(problem.initial, fitted, strict=True) for p in PARAMETERS]
    parameters = pd.DataFrame(rows, columns=["muscle", "parameter", "initial", "fitted"])
    before, _ = problem.evaluate(x0)
    after, lceN = problem.evaluate(solution.x)
    errors, curves = [], {}
    for c, b, a, s in zip(problem.curves, before, after, problem.scale, strict=True):
        rms_b, rms_a = (float(np.sqrt(np.mean((t - c.torque) ** 2))) for t in (b, a))
        errors.append((c.protocol.name, rms_b, rms_a, rms_b / s, rms_a / s))
        curves[c.protocol.name] = (c.angles_deg, c.torque, b, a)
    table = pd.DataFrame(errors, columns=["protocol", "rms_before_Nm", "rms_after_Nm",
                                          "E_before", "E_after"])
    return CalibrationResult(new_model, parameters, table, (float(lceN.min()), float(lceN.max())),
                             bool(solution.success), str(solution.message), curves)
