"""Static optimization, standard (SLS) and EMG-assisted (EALS, seed 001), one QP per frame.

SLS: :mod:`.problem` at every frame. EALS: muscles with EMG have their force held within
(1 ± ε) F^EMG, F^EMG being the Hill model driven by the processed EMG along the motion's
muscle–tendon lengths (``muscle.driven``); ``epsilon="auto"`` takes the smallest ε (rounded up
to ``epsilon_tolerance``) at which every frame is feasible, computed exactly per frame by a
linear programme (``diagnosis.minimal_epsilon``), so ε − tolerance is infeasible at some frame.
Infeasible frames keep NaN and are reported by frame, time and cause; the others are kept.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import InputError
from ..model import Model
from ..motion.inverse_dynamics import MotionStates, motion_states
from ..muscle.driven import emg_driven_forces
from ..path_checks import PathWarning
from ..results import Result
from ..validation.emg import check_normalised_emg
from ..validation.motion import as_motion
from .diagnosis import FEASIBLE_WITHOUT_OTHERS, explain_infeasible, minimal_epsilon
from .joint_reaction import joint_reactions, reaction_terms
from .problem import LoadSharingProblem, build_problem
from .qp import STATUS, solve_frames
from .sensitivity import bound_sensitivity
from .stability import Glenoid, cone_constraints

EMG_MAX_GAP = 0.1     # s: longer runs of missing EMG release that muscle's EMG bounds there


@dataclass(frozen=True)
class FrameReport:
    """A frame without a solution (or with a warning): index, time (s) and what happened."""

    frame: int
    time: float
    message: str

    def __str__(self) -> str:
        return f"frame {self.frame} (t = {self.time:.6g} s): {self.message}"


@dataclass(frozen=True)
class StaticOptimizationResult(Result):
    """``forces`` (N; reserves N·m or N), ``activations`` (the unknown x: activation for
    cost="activation", f / F_o for cost="stress"), ``residuals`` (A x − b per generalized force,
    N·m or N), ``generalized_forces`` (inverse dynamics), ``emg_forces`` (F^EMG, EALS only), all
    indexed by time; ``epsilon`` (EALS), ``failures`` and ``warnings`` (FrameReport),
    ``problem`` (the arrays solved), the per-frame ``multipliers`` of the equations, the
    motion ``states`` used, and with ``emg_sd`` the first-order force changes
    ``sensitivity["plus"]``/``["minus"]`` (N) for the EMG raised / lowered by one SD."""

    forces: pd.DataFrame
    activations: pd.DataFrame
    residuals: pd.DataFrame
    generalized_forces: pd.DataFrame
    problem: LoadSharingProblem
    multipliers: np.ndarray
    epsilon: float | None = None
    emg_forces: pd.DataFrame | None = None
    epsilon_per_frame: np.ndarray | None = None
    failures: list[FrameReport] = field(default_factory=list)
    warnings: list[FrameReport] = field(default_factory=list)
    states: MotionStates | None = None
    sensitivity: dict[str, pd.DataFrame] = field(default_factory=dict)
    stability_ratio: pd.Series | None = None
    glenoid: Glenoid | None = None
    model: Model | None = field(default=None, repr=False, compare=False)
    backend: str = "vm"
    """What computed the geometry and dynamics: ``"simd"`` (four-lane machine code) or
    ``"vm"`` (CasADi's virtual machine)."""
    reaction_cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)
    """expressed_in → joint → reaction terms for ``states`` (a copy made with ``replace``
    starts empty, so changed states are never served stale terms)."""

    @property
    def solved(self) -> np.ndarray:
        return ~self.forces.isna().any(axis=1).to_numpy()

    @property
    def success(self) -> bool:
        """Every frame solved."""
        return not self.failures

    @property
    def message(self) -> str:
        text = (f"all {len(self.forces)} frames solved" if not self.failures else
                f"{len(self.failures)} of {len(self.forces)} frames failed; first: "
                f"{self.failures[0]}")
        if self.warnings:
            text += (f"; {len(self.warnings)} frame warning(s), first: {self.warnings[0]}")
        return text

    def to_dataframe(self) -> pd.DataFrame:
        """Muscle (and reserve) forces per frame, N (N·m for rotational reserves)."""
        return self.forces

    def tables(self) -> dict[str, pd.DataFrame]:
        """The tables :meth:`write` puts in the folder, by file stem (with figures beside)."""
        tables = {"forces": self.forces, "activations": self.activations,
                  "residuals": self.residuals, "inverse_dynamics": self.generalized_forces}
        if self.emg_forces is not None:
            tables["emg_forces"] = self.emg_forces
        if self.stability_ratio is not None:
            tables["stability_ratio"] = self.stability_ratio.to_frame()
        return tables

    def write(self, folder: str | Path, *, baseline: StaticOptimizationResult | None = None,
              joints: list[str] | None = None) -> list[Path]:
        """Tables, diagnostics, summary and figures (``report.write_load_sharing``) into
        ``folder``, all or nothing; an SLS ``baseline`` is drawn beside EALS, ``joints``
        adds their reaction loads."""
        from .report import write_load_sharing

        if self.model is None:
            raise InputError("this result has no model to write its figures with")
        return write_load_sharing(self, self.model, folder, baseline=baseline, joints=joints)

    def joint_reactions(self, model: Model, joints: list[str] | None = None, *,
                        expressed_in: str = "ground", forces: pd.DataFrame | None = None
                        ) -> pd.DataFrame:
        """Joint reaction loads (``joint_reaction.joint_reactions``) for these muscle forces
        (or ``forces``, e.g. with a sensitivity added)."""
        forces = self.forces if forces is None else forces
        return joint_reactions(model, self.states, forces[model.muscle_names].to_numpy(),
                               joints, expressed_in=expressed_in,
                               terms=self.reaction_cache.setdefault(expressed_in, {}))

    def reaction_sensitivity(self, model: Model, joints: list[str] | None = None, *,
                             expressed_in: str = "ground") -> dict[str, pd.DataFrame]:
        """Changes of the joint reactions for the EMG one SD higher ("plus") and lower
        ("minus"): exact for the first-order force changes, the reactions being affine in the
        forces (needs ``emg_sd``)."""
        if not self.sensitivity:
            raise InputError("no sensitivity: run static_optimization with emg and emg_sd")
        now = self.joint_reactions(model, joints, expressed_in=expressed_in)
        return {k: self.joint_reactions(model, joints, expressed_in=expressed_in,
                                        forces=self.forces + change) - now
                for k, change in self.sensitivity.items()}

    def stability_sensitivity(self, model: Model) -> dict[str, pd.Series]:
        """Changes of the stability ratio for the first-order force changes ("plus"/"minus";
        needs ``stability`` and ``emg_sd``)."""
        if self.glenoid is None or not self.sensitivity:
            raise InputError("no stability sensitivity: run with stability, emg and emg_sd")
        terms = self.reaction_cache.setdefault("parent", {}).get(self.glenoid.joint)
        if terms is None:
            terms = reaction_terms(model, self.glenoid.joint, self.states, "parent")
            self.reaction_cache["parent"][self.glenoid.joint] = terms
        return {k: _stability_ratio(model, terms, self.glenoid, self.forces + change)
                - self.stability_ratio for k, change in self.sensitivity.items()}


def static_optimization(model: Model, motion: pd.DataFrame | str | Path, *,
                        emg: pd.DataFrame | None = None, epsilon: float | str = "auto",
                        emg_sd: pd.DataFrame | None = None,
                        cost: str = "stress", strength: str | None = None,
                        passive: bool = False, activation_floor: float | None = None,
                        reserves: float | dict[str, float] | None = None,
                        stability: Glenoid | None = None, stability_mode: str = "hard",
                        lowpass_hz: float | None = 6.0, epsilon_tolerance: float = 1e-4,
                        emg_max_gap: float = EMG_MAX_GAP, jit: bool | None = None,
                        check_range: bool = True,
                        progress: Callable[[int, int], None] | None = None
                        ) -> StaticOptimizationResult:
    """Muscle forces per frame of ``motion`` (coordinates table or ``.mot``), see the module
    docstring and :mod:`.problem` for ``cost``, ``strength``, ``passive``, ``activation_floor``
    (default: each muscle's minimum activation for cost="activation", 0 for "stress") and
    ``reserves`` (optimal force of a coordinate actuator per free coordinate, or a dict).
    ``emg``: normalised EMG (0..1) per muscle, indexed by time (resampled onto the frames; gaps
    of NaN up to ``emg_max_gap`` s interpolated); ``emg_sd``: its standard deviation over
    trials (same columns), for the sensitivity of the forces to ±1 SD. ``stability``: a
    :class:`~.stability.Glenoid`, its cone imposed as a hard constraint
    (``stability_mode="hard"``), a penalised soft one (``"soft"``), or only reported
    (``"report"``); the stability ratio per frame is in ``stability_ratio``. ``jit``: muscle
    geometry and strength as machine code (True: compiled where needed, worth it for long
    motions and large models; cached on disk; None, the default: where the cache has it).
    Inputs are checked first (:mod:`brachium.validation`): the motion's columns, units and
    ranges (``check_range=False`` takes frames beyond the ranges as they are), EMG within 0..1
    over the whole motion, the options."""
    motion = as_motion(motion)
    _check_options(stability_mode, epsilon, epsilon_tolerance)
    states = motion_states(model, motion, lowpass_hz=lowpass_hz, jit=jit, check_range=check_range)
    emg, emg_sd = _checked_emg(model, emg, emg_sd, states.times)
    problem = build_problem(model, states, cost=cost, strength=strength, passive=passive,
                            activation_floor=activation_floor, reserves=reserves, jit=jit)
    lower, upper = problem.lower.copy(), problem.upper.copy()
    eals = None
    if emg is not None:
        eals = _EalsBounds.build(model, problem, states, emg, epsilon, epsilon_tolerance,
                                 emg_max_gap)
        lower, upper = eals.bounds(problem, eals.force, lower, upper)
    terms = (reaction_terms(model, stability.joint, states, "parent", jit)
             if stability is not None else None)
    cone = None
    if stability is not None and stability_mode != "report":
        G, h = cone_constraints(stability, *terms[:2], problem.scale, problem.passive)
        cone = {"G": G, "h": h, "soft": stability_mode == "soft"}
    solutions = _solve(problem, lower, upper, progress, cone)
    failures = []
    for k in np.flatnonzero(~solutions.solved):
        reason = STATUS.get(int(solutions.status[k]), f"status {solutions.status[k]}")
        cause = explain_infeasible(problem, k, lower[k], upper[k])
        if cone and cause == FEASIBLE_WITHOUT_OTHERS:
            cause = (f"the stability cone of '{stability.joint}' cannot be met together with "
                     "the equations of motion and the bounds")
        note = " (no ε <= 10 makes this frame feasible)" if eals and k in eals.hopeless else ""
        failures.append(FrameReport(int(k), problem.times[k], f"{reason}: {cause}{note}"))
    result = replace(_result(problem, solutions, eals, failures, states), model=model,
                     backend=states.backend)
    if stability is not None:
        result = replace(result, glenoid=stability,
                         stability_ratio=_stability_ratio(model, terms, stability, result.forces))
    if eals is not None and emg_sd is not None:
        result = replace(result, sensitivity=_sensitivity(model, problem, states, eals, emg_sd,
                                                          solutions.x, lower, upper))
    if stability is not None:
        result.reaction_cache["parent"] = {stability.joint: terms}
    return result


def _check_options(stability_mode: str, epsilon, epsilon_tolerance: float) -> None:
    """The options, before any work."""
    if stability_mode not in ("hard", "soft", "report"):
        raise InputError(f"stability_mode '{stability_mode}': expected 'hard', 'soft' or "
                         "'report'")
    if epsilon != "auto":
        _choose_epsilon(epsilon, np.zeros(0), epsilon_tolerance)
    if not (np.isfinite(epsilon_tolerance) and epsilon_tolerance > 0):
        raise InputError(f"epsilon_tolerance must be > 0, got {epsilon_tolerance}")


def _checked_emg(model: Model, emg, emg_sd, times: np.ndarray):
    """EMG (0..1) and its standard deviation (>= 0) over the motion's ``times``, or Nones."""
    if emg is None:
        if emg_sd is not None:
            raise InputError("emg_sd needs emg (the standard deviation of which EMG?)")
        return None, None
    emg = check_normalised_emg(model, emg, times)
    if emg_sd is not None:
        emg_sd = check_normalised_emg(model, emg_sd, times, "EMG standard deviation", upper=None)
    return emg, emg_sd


@dataclass(frozen=True)
class _EalsBounds:
    """F^EMG (N, K) for the unknowns ``columns``, the ε used and per frame, the excitations
    on the frames, frames without a feasible ε, and (frame, muscle) pairs released by gaps."""

    columns: list[int]
    force: np.ndarray
    table: pd.DataFrame
    epsilon: float
    per_frame: np.ndarray
    excitations: pd.DataFrame
    hopeless: list[int]
    released: list[tuple[int, str]]
    max_gap: float

    @classmethod
    def build(cls, model, problem, states, emg, epsilon, tolerance, max_gap):
        excitations, released = _emg_on_frames(model, emg, problem.times, max_gap)
        table = _driven(model, problem, states, excitations)
        columns = [problem.names.index(n) for n in table.columns]
        force = table.to_numpy(float)
        per_frame, hopeless = minimal_epsilon(problem, force, columns)
        return cls(columns, force, table, _choose_epsilon(epsilon, per_frame, tolerance),
                   per_frame, excitations, hopeless, released, max_gap)

    def bounds(self, problem, force, lower, upper):
        """Bounds on x that hold f = s x + p within (1 ± ε) F^EMG and >= 0."""
        lower, upper = lower.copy(), upper.copy()
        c, eps = self.columns, self.epsilon
        s, p = problem.scale[:, c], problem.passive[:, c]
        with np.errstate(divide="ignore", invalid="ignore"):
            low = (np.maximum((1 - eps) * force, 0.0) - p) / s
            high = ((1 + eps) * force - p) / s
        keep = s > 0
        names = [problem.names[j] for j in c]
        for k, name in self.released:
            keep[k, names.index(name)] = False
        lower[:, c] = np.where(keep, low, lower[:, c])
        upper[:, c] = np.where(keep, high, upper[:, c])
        return lower, upper

    def warnings(self, times) -> list[FrameReport]:
        return [FrameReport(k, times[k], f"EMG of {name} missing for longer than "
                            f"{self.max_gap:g} s: its EMG bounds are released")
                for k, name in self.released]


def _driven(model, problem, states, excitations) -> pd.DataFrame:
    """F^EMG along the smoothed motion (its repaired paths are the problem's, reported in the
    result's ``warnings``, so not warned about again here)."""
    smoothed = pd.DataFrame(states.q, index=pd.Index(problem.times, name="time"),
                            columns=model.coordinate_names)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PathWarning)
        return emg_driven_forces(model, smoothed, excitations, check_range=False)


def _sensitivity(model, problem, states, eals, emg_sd, x, lower, upper):
    """First-order force changes (N) for the EMG one SD higher and lower."""
    sd, _ = _emg_on_frames(model, emg_sd.reindex(columns=eals.excitations.columns),
                           problem.times, np.inf)
    changes = {}
    for sign, label in ((1, "plus"), (-1, "minus")):
        moved = (eals.excitations + sign * sd.fillna(0.0)).clip(0.0, 1.0)
        force = _driven(model, problem, states, moved).to_numpy(float)
        new_lower, new_upper = eals.bounds(problem, force, problem.lower, problem.upper)
        dx = bound_sensitivity(problem.A, x, lower, upper, new_lower - lower, new_upper - upper)
        changes[label] = pd.DataFrame(problem.scale * dx, index=pd.Index(problem.times,
                                                                         name="time"),
                                      columns=list(problem.names))
    return changes


def _stability_ratio(model, terms, glenoid, forces) -> pd.Series:
    """SR per frame for ``forces`` from the glenoid joint's reaction terms (parent frame)."""
    base, per_force, _ = terms
    f = np.nan_to_num(forces[model.muscle_names].to_numpy())
    reaction = base[:, 3:] + np.einsum("nkm,nm->nk", per_force[:, 3:], f)
    ratio = glenoid.stability_ratio(reaction)
    ratio[forces.isna().any(axis=1).to_numpy()] = np.nan
    return pd.Series(ratio, index=forces.index, name="stability_ratio")


def _solve(problem: LoadSharingProblem, lower, upper, progress, cone=None, block: int = 256):
    """solve_frames in blocks of frames (progress(done, total) after each)."""
    weights = np.ones_like(problem.scale)
    A, b = problem.A, problem.b
    parts = []
    for start in range(0, len(b), block):
        part = slice(start, start + block)
        extra = {} if cone is None else {"G": cone["G"][part], "h": cone["h"][part],
                                         "soft": cone["soft"]}
        parts.append(solve_frames(weights[part], A[part], b[part], lower[part], upper[part],
                                  **extra))
        if progress:
            progress(min(start + block, len(b)), len(b))
    return type(parts[0])(*(np.concatenate([getattr(p, f) for p in parts])
                            for f in parts[0].__dataclass_fields__))


def _choose_epsilon(epsilon, per_frame, tolerance) -> float:
    if epsilon != "auto":
        try:
            value = float(epsilon)
        except (TypeError, ValueError):
            value = math.nan
        if not (math.isfinite(value) and value >= 0):
            raise InputError(f"epsilon must be a number >= 0 or 'auto', got {epsilon!r}")
        return value
    worst = np.nanmax(per_frame) if np.isfinite(per_frame).any() else 0.0
    return math.ceil(worst / tolerance - 1e-9) * tolerance


def _emg_on_frames(model: Model, emg: pd.DataFrame, times: np.ndarray, max_gap: float):
    """EMG resampled onto ``times`` with NaN gaps interpolated; [(frame, muscle)] inside gaps
    longer than ``max_gap`` s."""
    unknown = [c for c in emg.columns if c not in model.muscle_names]
    if unknown:
        raise InputError(f"EMG channel(s) {unknown} name no muscle of model '{model.name}' "
                         f"(muscles: {model.muscle_names})")
    t = emg.index.to_numpy(float)
    released = []
    values = {}
    for name in emg.columns:
        column = emg[name].to_numpy(float)
        good = np.isfinite(column)
        if good.sum() < 2:
            raise InputError(f"EMG channel '{name}' has fewer than two finite samples")
        values[name] = np.interp(times, t[good], column[good])
        for start, stop in _gaps(t, good):
            if stop - start > max_gap:
                inside = np.flatnonzero((times > start) & (times < stop))
                released += [(int(k), name) for k in inside]
    return pd.DataFrame(values, index=pd.Index(times, name="time")), sorted(released)


def _gaps(t, good):
    """(last good time, next good time) around each run of missing samples."""
    bad = np.flatnonzero(~good)
    if not len(bad):
        return []
    runs = np.split(bad, np.flatnonzero(np.diff(bad) > 1) + 1)
    return [(t[r[0] - 1] if r[0] > 0 else -np.inf, t[r[-1] + 1] if r[-1] + 1 < len(t) else np.inf)
            for r in runs]


def _result(problem, solutions, eals, failures, states):
    index = pd.Index(problem.times, name="time")
    x = solutions.x
    residual = np.einsum("kcn,kn->kc", problem.A, x) - problem.b
    frame = lambda values, columns: pd.DataFrame(values, index=index, columns=list(columns))  # noqa: E731
    return StaticOptimizationResult(
        forces=frame(problem.forces(x), problem.names),
        activations=frame(x, problem.names),
        residuals=frame(residual, problem.labels),
        generalized_forces=frame(problem.tau, problem.labels),
        problem=problem, multipliers=solutions.equality_multipliers,
        epsilon=eals.epsilon if eals else None, emg_forces=eals.table if eals else None,
        epsilon_per_frame=eals.per_frame if eals else None,
        failures=sorted(failures, key=lambda r: r.frame),
        warnings=_warnings(problem, eals), states=states)


def _warnings(problem, eals) -> list[FrameReport]:
    """EMG gaps released (EALS) and muscle paths repaired or flagged, by frame."""
    reports = eals.warnings(problem.times) if eals else []
    if problem.path_checks is not None:
        reports += [FrameReport(k, problem.times[k], text)
                    for k, text in problem.path_checks.frame_messages().items()]
    return sorted(reports, key=lambda r: r.frame)
