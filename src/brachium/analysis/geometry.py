"""Muscle-tendon lengths, lengthening velocities and moment arms over many postures."""

from __future__ import annotations

import numpy as np

from ..compile import CompiledModel, compile_model
from ..errors import InputError
from ..model import Model
from ..native.cache import simplifying
from ..native.frames_code import checks_code
from ..path_checks import PathChecks, check_paths, no_flags
from ..validation.postures import as_postures

PARALLEL_THREADS = 2
PARALLEL_MIN_FRAMES = 64


class PathGeometry(tuple):
    """``(lengths, moment_arms)`` (unpacks as that pair; moment arms None where not asked
    for), with ``checks``: the :class:`~brachium.path_checks.PathChecks` of the paths, each
    failed (frame, muscle) repaired and flagged."""

    def __new__(cls, lengths: np.ndarray, moment_arms: np.ndarray | None, checks: PathChecks):
        self = super().__new__(cls, (lengths, moment_arms))
        self.checks = checks
        return self

    @property
    def lengths(self) -> np.ndarray:
        """Muscle-tendon lengths (N, M), m."""
        return self[0]

    @property
    def moment_arms(self) -> np.ndarray | None:
        """Moment arms -dl/dq (N, M, C), m for rotational coordinates; None if not asked for."""
        return self[1]


def checked_geometry(compiled: CompiledModel, q: np.ndarray, *, with_moment_arms: bool = True,
                     surfaces: bool = False) -> PathGeometry:
    """Lengths (N, M) and, if asked, moment arms (N, M, C) at the postures q (N, C), impossible
    paths repaired, with their flags (:mod:`brachium.path_checks`; ``surfaces``: also the
    built paths' crossings of their own wrap surfaces and stalled torus searches). On compiled
    code the checks' functions are kept simplified (:func:`~brachium.native.cache.simplifying`)
    and run as machine code (:mod:`~brachium.native.frames_code`).
    """
    raw = raw_geometry(compiled, q, with_moment_arms)
    lengths, arms = raw if with_moment_arms else (raw, None)
    with simplifying(compiled.backend != "vm"), checks_code(compiled.checks_jit):
        return PathGeometry(*check_paths(compiled.model, q, lengths, arms, surfaces=surfaces))


def evaluate_geometry(compiled: CompiledModel, q: np.ndarray, *, with_moment_arms: bool = True):
    """Lengths (N, M) and, if asked, moment arms (N, M, C) at the postures q (N, C); impossible
    paths repaired, each muscle with repairs or flags named in one :class:`PathWarning`."""
    geometry = checked_geometry(compiled, q, with_moment_arms=with_moment_arms)
    geometry.checks.warn()
    return tuple(geometry) if with_moment_arms else geometry.lengths


def raw_geometry(compiled: CompiledModel, q: np.ndarray, with_moment_arms: bool = True):
    """The compiled functions' lengths (and moment arms), as computed: no checks."""
    n = q.shape[0]
    if compiled.batch is not None:
        lengths, arms = compiled.batch(q)
        return (lengths[:, :, 0], arms) if with_moment_arms else lengths[:, :, 0]
    fn = compiled.geometry if with_moment_arms else compiled.lengths
    mapped = (fn.map(n, "thread", PARALLEL_THREADS) if n >= PARALLEL_MIN_FRAMES else fn.map(n))
    out = mapped(q.T)
    if not with_moment_arms:
        return np.array(out).T
    n_m = len(compiled.model.muscles)
    lengths = np.array(out[0]).T
    arms = np.array(out[1]).reshape(n_m, -1, n, order="F").transpose(2, 0, 1)
    return lengths, arms


def muscle_tendon_lengths(model: Model, q, *, jit: bool | None = None) -> np.ndarray:
    """Muscle-tendon lengths (m), shape (N, M), at postures q (N, C) in rad (or m).

    ``jit``: True compiles to machine code first (worth it for many thousands of postures),
    False keeps CasADi's virtual machine, None (default) takes the compiled code where the
    cache has it (:mod:`brachium.native.mode`); the numbers are the same."""
    return evaluate_geometry(compile_model(model, jit=jit), as_postures(model, q),
                             with_moment_arms=False)


def moment_arms(model: Model, q, *, jit: bool | None = None) -> np.ndarray:
    """Moment arms r = -dl/dq (m for rotational coordinates), shape (N, M, C).

    Positive: tension drives the coordinate positive (OpenSim's sign)."""
    return evaluate_geometry(compile_model(model, jit=jit), as_postures(model, q))[1]


PATH_MODES = ("model", "smooth")


def check_path_mode(paths: str) -> None:
    """An InputError unless ``paths`` names a path mode (PATH_MODES)."""
    if paths not in PATH_MODES:
        raise InputError(f"paths={paths!r}: use one of {', '.join(PATH_MODES)}")


def lengths_and_moment_arms(model: Model, q, *, jit: bool | None = None,
                            check_surfaces: bool = False, paths: str = "model") -> PathGeometry:
    """Both at once (one evaluation): lengths (N, M) in m and moment arms (N, M, C), as a
    pair with ``checks`` (:class:`PathGeometry`); each repaired or flagged muscle is named in a
    :class:`PathWarning`. ``check_surfaces``: also test every path for straight segments
    through its own wrap surfaces and for stalled torus searches (slower:
    :func:`~brachium.path_checks.check_paths`). ``paths``: ``"model"``, the model's paths as
    OpenSim wraps them, or ``"smooth"``, the shortest paths around the same surfaces
    (:mod:`brachium.analysis.smooth_geometry`; no checks or repairs there: nothing to repair)."""
    check_path_mode(paths)
    q = as_postures(model, q)
    if paths == "smooth":
        from .smooth_geometry import smooth_lengths_and_moment_arms

        lengths, arms = smooth_lengths_and_moment_arms(model, q)
        return PathGeometry(lengths, arms, no_flags(model, len(q)))
    geometry = checked_geometry(compile_model(model, jit=jit), q, surfaces=check_surfaces)
    geometry.checks.warn()
    return geometry


def lengthening_velocities(model: Model, q, qdot) -> np.ndarray:
    """Muscle-tendon lengthening speeds dl/dt = -r(q)·qdot (m/s), shape (N, M)."""
    q = as_postures(model, q)
    qdot = as_postures(model, qdot, "qdot", check_range=False)
    arms = evaluate_geometry(compile_model(model), q)[1]
    return -np.einsum("nmc,nc->nm", arms, qdot)
