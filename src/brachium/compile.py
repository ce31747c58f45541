"""Compile a :class:`Model` into CasADi functions: muscle-tendon lengths and moment arms of q.

The model data stays untouched; :func:`compile_model` builds (and caches) the symbolic
expressions once. Moment arms are exact derivatives, r = -dl/dq, by automatic differentiation
(through a torus's closest-point search by its implicit derivative, :mod:`.path.implicit`).
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from .kinematics import body_transforms, common_root, coordinate_values
from .kinematics.transforms import body_fixed_xyz
from .model import (
    GROUND,
    ConditionalPathPoint,
    FunctionBasedPath,
    Model,
    WrapCylinder,
    WrapEllipsoid,
    WrapSphere,
)
from .native import compiler, jit_fallback, native
from .native.batch import BatchFunction
from .native.cache import digest, remembered_function, simplified
from .native.frames_code import at_frames
from .native.geometry_batch import (
    ByMuscle,
    geometry_batch,
    geometry_key,
    recalled_geometry_batch,
)
from .native.mode import jit_choice
from .native.progress import Build
from .native.simd import LARGE, simd_available
from .path import implicit
from .path.function_path import function_path_length
from .path.geometry_path import (
    FIRST_PASSES,
    _wrap_frame,
    active_wraps,
    path_length,
    path_length_passes,
    path_nodes,
    point_position,
    points_length,
    runs_in_passes,
    straight_path,
)

SAMPLED_POSTURES = 400      # postures used to decide which segments a wrap may act on
NEAR_MARGIN = 0.01          # m added to a surface's size when deciding "near"


@dataclass(frozen=True, eq=False)
class CompiledModel:
    """CasADi functions of one model. ``geometry``: q (C) -> (lengths (M), moment arms (M x C)),
    ``lengths``: q -> lengths; both built when first asked for where ``batch`` came from the
    cache. ``batch``: the same as four-lane native code for many postures at once (jit=True on
    x86-64 with AVX2), else None. ``backend``: what evaluates them, ``"simd"`` (four-lane machine
    code), ``"native"`` (CasADi's generated C, compiled) or ``"vm"`` (CasADi's virtual
    machine). ``compiles_checks``: the path checks compile their functions too (``jit=True``
    asked for compiled code); else they take compiled code only where the cache holds it."""

    model: Model
    batch: BatchFunction | ByMuscle | None = None
    backend: str = "vm"
    prune: bool = True
    compiles_checks: bool = False
    functions: tuple[ca.Function, ca.Function] | None = field(default=None, repr=False)

    @property
    def checks_jit(self) -> bool | None:
        """What the path checks' functions run on (:func:`~.native.frames_code.checks_code`):
        compiled on first use (True), compiled where the cache has them (None), or the virtual
        machine (False)."""
        return True if self.compiles_checks else None if self.backend == "simd" else False

    @property
    def lengths(self) -> ca.Function:
        return self._functions[0]

    @property
    def geometry(self) -> ca.Function:
        return self._functions[1]

    @functools.cached_property
    def _functions(self) -> tuple[ca.Function, ca.Function]:
        return self.functions or vm_functions(self.model, self.prune)


def compile_model(model: Model, *, prune: bool = True, jit: bool | None = None
                  ) -> CompiledModel:
    """Build the length and moment-arm functions of every muscle (cached per model and options).

    ``jit``: True compiles them (:func:`_compile`), False keeps CasADi's virtual machine, None
    (default) takes compiled code where the cache already has this model's, else the virtual
    machine (:mod:`.native.mode`)."""
    choice = jit_choice(jit)
    if choice is None:
        choice = simd_available() and \
            recalled_geometry_batch(geometry_key(model, prune)) is not None
        return _compile(model, prune, choice)
    compiled = _compile(model, prune, choice)
    return _compiling_checks(compiled) if choice and compiled.backend == "simd" else compiled


@functools.lru_cache(maxsize=16)
def _compiling_checks(compiled: CompiledModel) -> CompiledModel:
    """``compiled`` whose path checks compile their functions (``jit=True``)."""
    return dataclasses.replace(compiled, compiles_checks=True)


@functools.lru_cache(maxsize=16)
def _compile(model: Model, prune: bool, jit: bool) -> CompiledModel:
    """Build the length and moment-arm functions of every muscle.

    jit=True compiles them to machine code with the system C compiler (seconds the first time,
    then cached on disk, found again by the model's geometry without building anything):
    four postures per instruction where AVX2 is available (:mod:`brachium.native.simd`), else
    CasADi's scalar code; without a compiler it falls back to CasADi's virtual machine."""
    if jit and simd_available():
        try:
            batch = geometry_batch(geometry_key(model, prune),
                                   lambda: _geometry_expressions(model, prune),
                                   f"the muscle geometry of {model.name}")
            return CompiledModel(model, batch, "simd", prune)
        except NotImplementedError:          # an operation without a four-lane form: scalar C
            pass
    if jit and compiler() is not None:
        geometry_fn = native(_cse(vm_functions(model, prune)[1]))  # lengths come out of it
        q_mx = ca.MX.sym("q", geometry_fn.nnz_in(0))
        lengths_fn = ca.Function("muscle_tendon_lengths", [q_mx], [geometry_fn(q_mx)[0]], ["q"],
                                 ["lengths"])
        return CompiledModel(model, None, "native", prune, (lengths_fn, geometry_fn))
    if jit:
        jit_fallback("muscle geometry", "no C compiler (gcc, cc or clang) on PATH")
    return CompiledModel(model, prune=prune)


_VM_FUNCTIONS: dict[str, tuple[ca.Function, ca.Function]] = {}
VM_FUNCTIONS_KEPT = 16      # models' functions kept in memory


def vm_functions(model: Model, prune: bool = True) -> tuple[ca.Function, ca.Function]:
    """CasADi SX functions q -> lengths and q -> (lengths, moment arms) of every muscle, kept
    per geometry (:func:`~.native.geometry_batch.geometry_key`): models that differ only in
    muscle force parameters share them."""
    key = geometry_key(model, prune)
    if key not in _VM_FUNCTIONS:
        if len(_VM_FUNCTIONS) >= VM_FUNCTIONS_KEPT:
            del _VM_FUNCTIONS[next(iter(_VM_FUNCTIONS))]
        _VM_FUNCTIONS[key] = _build_vm_functions(model, prune)
    return _VM_FUNCTIONS[key]


def _build_vm_functions(model: Model, prune: bool) -> tuple[ca.Function, ca.Function]:
    with Build(f"the muscle geometry expressions of {model.name} ({len(model.muscles)} muscles)",
               cached=False):
        q = ca.SX.sym("q", len(model.coordinates))
        filters = segment_filters(model) if prune else None
        lengths, moment_arms = path_geometry(model, model.muscles, q, filters)
        total = ca.vertcat(*lengths) if lengths else ca.DM(0, 1)
        lengths_fn = _function("muscle_tendon_lengths", [q], [total], ["q"], ["lengths"])
        geometry_fn = _function("geometry", [q], [total, moment_arms], ["q"],
                                ["lengths", "moment_arms"])
    return lengths_fn, geometry_fn


def _geometry_expressions(model: Model, prune: bool) -> tuple:
    """What :func:`.native.geometry_batch.build_geometry_batch` compiles: the geometry function,
    its symbol, and with ``prune`` the rows of the muscles whose wraps run in passes
    (:func:`staged_muscles`, whose segment filters they use) after their first passes."""
    geometry_fn = vm_functions(model, prune)[1]
    q = ca.SX.sym("q", geometry_fn.nnz_in(0))
    rooted: dict[str, dict] = {}
    with Build(f"the wrap-pass expressions of {model.name}", cached=False):
        staged = {m: _first_passes_row(model, m, q, rooted)
                  for m in (staged_muscles(model) if prune else ())}
    return geometry_fn, q, staged, list(model.muscle_names)


@functools.lru_cache(maxsize=16)
def segment_filters(model: Model) -> list:
    """Per muscle, the segment filter of its wraps (wrap index, end point) -> may wrap there:
    the segments whose straight line comes near the wrap surface at a sampled posture."""
    q = ca.SX.sym("q", len(model.coordinates))
    reach = _segment_reach(model, q, body_transforms(model, q))
    return [lambda w, end, m=m: reach[m][w][end] for m in range(len(model.muscles))]


def _function(name: str, inputs, outputs, names_in, names_out) -> ca.Function:
    """A CasADi function, with common-subexpression elimination only when it is small: on a large
    one it takes longer than it saves in the VM (MoBL-ARMS: 116 s instead of 3 s to build, for
    22 % fewer instructions). Native code applies it once, to what it compiles (``_cse``)."""
    plain = ca.Function(name, inputs, outputs, names_in, names_out)
    if plain.n_instructions() > LARGE:
        return plain
    return ca.Function(name, inputs, outputs, names_in, names_out, {"cse": True})


def _cse(fn: ca.Function) -> ca.Function:
    """A function from ``_function`` with its common subexpressions eliminated (a small one
    already is)."""
    return fn if fn.n_instructions() <= LARGE else simplified(fn)


def staged_muscles(model: Model) -> tuple[int, ...]:
    """The muscles whose wrap passes compiled code stages: all whose wraps run in passes. The
    first two passes are about half the instructions of four; OpenSim's loop stops after two
    at 35-100 % of random MoBL-ARMS postures (TMIN least, where staging costs ~15 % more than
    not), 72 % for arm26's TRIlong."""
    return tuple(m for m in range(len(model.muscles)) if runs_in_passes_at(model, m))


def _first_passes_row(model: Model, m: int, q: ca.SX, rooted: dict) -> tuple[ca.SX, ca.SX]:
    """[length, moment arms] (1 x 1 + C) of muscle ``m`` after FIRST_PASSES wrap passes, as
    :func:`path_geometry` differentiates them, and whether OpenSim's loop stops there."""
    values, arms = _with_moment_arms(model, q, lambda: ca.vertcat(
        *muscle_length_passes(model, m, q, FIRST_PASSES, rooted)))
    return ca.horzcat(values[0], arms), values[1]


def length_coordinates(model: Model) -> list[int]:
    """Indices of the coordinates that can change a muscle-tendon length: not set by a coupler,
    not locked, and not a coordinate of a joint to ground when no path point or wrap object is
    on ground (moving the whole model rigidly changes no length)."""
    independent = set(model.independent_coordinate_names)
    on_ground = any(p.body == GROUND for m in model.muscles
                    for p in getattr(m.path, "points", ())) or any(
        w.body == GROUND for w in model.wrap_objects)
    rigid = set() if on_ground else {c.name for j in model.joints if j.parent.body == GROUND
                                      for c in j.coordinates}
    rigid -= {name for m in model.muscles if isinstance(m.path, FunctionBasedPath)
              for name in m.path.coordinates}
    return [i for i, c in enumerate(model.coordinates)
            if c.name in independent and not c.locked and c.name not in rigid]


def path_bodies(model: Model, owner) -> set[str]:
    """Bodies carrying the path points and wrap objects of a muscle's or ligament's path: its
    length depends only on their relative poses."""
    return ({p.body for p in getattr(owner.path, "points", ())}
            | {model.wrap_object(w.wrap_object).body for w in owner.path.wraps})


def crossed_coordinates(model: Model, owner) -> set[str]:
    """The coordinates a muscle's or ligament's path can depend on: those of every joint with
    path bodies on both of its sides, those its conditional and moving points follow (a
    function-based path: those it names), and the independent coordinates of any of them set by
    a coupler."""
    path = owner.path
    if isinstance(path, FunctionBasedPath):
        crossed = set(path.coordinates)
    else:
        bodies = path_bodies(model, owner)
        crossed = {c.name for j in model.joints
                   if bodies & (below := _subtree(model, j.child.body)) and bodies - below
                   for c in j.coordinates}
        for point in path.points:
            crossed |= ({point.coordinate} if isinstance(point, ConditionalPathPoint) else
                        set(getattr(point, "coordinates", ())))
    couplers = {c.dependent: c.independents for c in model.couplers}
    pending = list(crossed)
    while pending:
        for name in couplers.get(pending.pop(), ()):
            if name not in crossed:
                crossed.add(name)
                pending.append(name)
    return crossed


def _subtree(model: Model, body: str) -> set[str]:
    """``body`` and every body below it in the joint tree."""
    children: dict[str, list[str]] = {}
    for joint in model.joints:
        children.setdefault(joint.parent.body, []).append(joint.child.body)
    found, pending = set(), [body]
    while pending:
        current = pending.pop()
        if current not in found:
            found.add(current)
            pending += children.get(current, [])
    return found


def path_lengths(model: Model, owners, q, filters=None) -> list:
    """Length expressions of the paths of ``owners`` (muscles or ligaments), each in the frame
    of its most distal common body; ``filters``: per owner, the segment filter of its wraps."""
    rooted: dict[str, dict] = {}
    return [_path_length(model, owner, q, rooted, filters[k] if filters else None)
            for k, owner in enumerate(owners)]


def _path_length(model: Model, owner, q, rooted: dict, may_wrap):
    """One path's length, in body poses relative to its common root (``rooted``: per root);
    a function-based path's from the coordinates' values."""
    if isinstance(owner.path, FunctionBasedPath):
        return function_path_length(owner.path, coordinate_values(model, q))
    return path_length(model, owner.path, _root_poses(model, owner, q, rooted), q, may_wrap)


def _root_poses(model: Model, owner, q, rooted: dict) -> dict:
    root = common_root(model, path_bodies(model, owner))
    if root not in rooted:
        rooted[root] = body_transforms(model, q, root)
    return rooted[root]


def muscle_length_passes(model: Model, m: int, q, passes: int, rooted: dict | None = None
                         ) -> tuple[ca.SX, ca.SX]:
    """Muscle ``m``'s length (m) after at most ``passes`` wrap passes, and 0/1 whether
    OpenSim's loop has stopped by then (:func:`~.path.geometry_path.path_length_passes`), with
    the segment filters :func:`compile_model` uses; ``rooted``: body poses per common root,
    shared between calls with the same ``q``."""
    muscle = model.muscles[m]
    poses = _root_poses(model, muscle, q, {} if rooted is None else rooted)
    return path_length_passes(model, muscle.path, poses, q, segment_filters(model)[m], passes)


def muscle_straight_path(model: Model, m: int, q, rooted: dict | None = None
                         ) -> tuple[ca.SX, ca.SX] | None:
    """Muscle ``m``'s length (m) through its active points alone, and 0/1 whether no wrap
    takes any of its segments (:func:`~.path.geometry_path.straight_path`), under the segment
    filters :func:`compile_model` uses; None without wraps or where a wrap has no cheap test."""
    muscle = model.muscles[m]
    if isinstance(muscle.path, FunctionBasedPath):
        return None
    poses = _root_poses(model, muscle, q, {} if rooted is None else rooted)
    return straight_path(model, muscle.path, poses, q, segment_filters(model)[m])


@functools.lru_cache(maxsize=16)
def straight_lengths(model: Model) -> ca.Function:
    """Every muscle's straight-path length (m) through its active points alone, every wrap
    left out: q (C) -> (M,). Small (no wraps): the virtual machine evaluates it in ~30 µs a
    posture on MoBL-ARMS; kept in the cache (building it takes ~0.4 s there)."""
    def build() -> ca.Function:
        q = ca.SX.sym("q", len(model.coordinates))
        rooted: dict[str, dict] = {}
        total = ca.vertcat(*[_straight_length(model, m, q, rooted)
                             for m in model.muscles]) if model.muscles else ca.DM(0, 1)
        return _function("straight_lengths", [q], [total], ["q"], ["lengths"])

    return remembered_function("straight_lengths", geometry_key(model, True), build,
                               f"the straight muscle paths of {model.name}")


def straight_lengths_at(model: Model, q: np.ndarray) -> np.ndarray:
    """:func:`straight_lengths` at the postures q (N, C): (N, M), m; machine code where the
    checks run on it (:mod:`.native.frames_code`)."""
    if not model.muscles:
        return np.zeros((len(q), 0))
    return at_frames("straight_lengths", geometry_key(model, True),
                     lambda: straight_lengths(model), q)[0]


def _straight_length(model: Model, muscle, q, rooted: dict):
    """A muscle's straight path, through its points alone; NaN for a function-based path,
    which has none."""
    if isinstance(muscle.path, FunctionBasedPath):
        return ca.SX(np.nan)
    return points_length(model, muscle.path, _root_poses(model, muscle, q, rooted), q)


@functools.lru_cache(maxsize=256)
def wrap_subset_geometry(model: Model, m: int, kept: tuple[int, ...],
                         original: Model | None = None) -> ca.Function:
    """Muscle ``m``'s geometry with only the wraps ``kept`` (indices into its active wraps):
    q (C) -> (length (m), moment arms (1 x C)), under the segment filters :func:`compile_model`
    uses for ``original`` (default ``model``; a variant of it with other wrap quadrants keeps
    them); the candidates :mod:`brachium.path_checks` repairs with. Kept in the cache
    (:func:`~.native.cache.remembered_function`), simplified there once a run on compiled code
    uses it (MoBL-ARMS's largest: 266 k -> 179 k instructions; it loads in 0.18 s, not 0.29 s).
    """
    def build() -> ca.Function:
        reduced, filters = _wrap_subset(model, m, kept, original)
        q = ca.SX.sym("q", len(model.coordinates))
        lengths, arms = path_geometry(model, [reduced], q, [filters])
        return ca.Function(f"{reduced.name}_wraps", [q], [lengths[0], arms], ["q"],
                           ["length", "moment_arms"])

    return remembered_function("wrap_subset", _subset_key(model, m, kept, original), build,
                               f"a path-repair candidate of {model.muscles[m].name}",
                               simplify=True)


def wrap_subset_geometry_at(model: Model, m: int, kept: tuple[int, ...], q: np.ndarray,
                            original: Model | None = None) -> tuple[np.ndarray, np.ndarray]:
    """:func:`wrap_subset_geometry` at the postures q (F, C): lengths (F,) m and moment arms
    (F, C); machine code where the checks run on it (:mod:`.native.frames_code`)."""
    length, arms = at_frames("wrap_subset", _subset_key(model, m, kept, original),
                             lambda: wrap_subset_geometry(model, m, kept, original), q)
    return length[:, 0], arms


@functools.lru_cache(maxsize=256)
def wrap_subset_nodes(model: Model, m: int, kept: tuple[int, ...] | None = None,
                      original: Model | None = None) -> ca.Function:
    """The path muscle ``m`` builds (all its wraps, or only ``kept``, as in
    :func:`wrap_subset_geometry`) as a function q (C) -> [node positions (3 x K), active, keys,
    segments (1 x K), then (R (3 x 3), p (3)) of each of the muscle's own active wrap objects in
    ``original`` (default ``model``)], all in the frame of the path's common root; the nodes'
    owners and first flags are :func:`~.path.geometry_path.node_layout`'s. Kept in the cache."""
    def build() -> ca.Function:
        reduced, filters = _wrap_subset(model, m, kept, original)
        q = ca.SX.sym("q", len(model.coordinates))
        poses = _root_poses(model, model.muscles[m], q, {})  # the full path's root serves all
        nodes = path_nodes(model, reduced.path, poses, q, filters)
        source = original or model
        frames = []
        for wrap in active_wraps(source, source.muscles[m].path):
            frame = _wrap_frame(source.wrap_object(wrap.wrap_object), poses)
            frames += [frame.R, frame.p]
        outputs = [nodes.positions, nodes.active, nodes.keys, nodes.segments, *frames]
        return ca.Function(f"{reduced.name}_nodes", [q], outputs)

    return remembered_function("wrap_nodes", _subset_key(model, m, kept, original), build,
                               f"the built path of {model.muscles[m].name}", simplify=True)


def wrap_subset_nodes_at(model: Model, m: int, kept: tuple[int, ...] | None, q: np.ndarray,
                         original: Model | None = None) -> list[np.ndarray]:
    """:func:`wrap_subset_nodes`' outputs at the postures q (F, C), each (F, n) with its entries
    in column-major order; machine code where the checks run on it."""
    return at_frames("wrap_nodes", _subset_key(model, m, kept, original),
                     lambda: wrap_subset_nodes(model, m, kept, original), q)


def _subset_key(model: Model, m: int, kept: tuple[int, ...] | None, original: Model | None
                ) -> str:
    """What a muscle's wrap-subset function depends on: the model's geometry, the muscle, the
    wraps kept, and the geometry whose segment filters it uses."""
    return digest(geometry_key(model, True), str(m), repr(kept),
                  geometry_key(original, True) if original is not None else "")


def _wrap_subset(model: Model, m: int, kept: tuple[int, ...] | None, original: Model | None):
    """(muscle ``m`` with only the active wraps ``kept`` (all if None), its segment filter
    under ``original``'s filters)."""
    active = active_wraps(model, model.muscles[m].path)
    kept = tuple(range(len(active))) if kept is None else kept
    muscle = model.muscles[m]
    reduced = dataclasses.replace(muscle, path=dataclasses.replace(
        muscle.path, wraps=tuple(active[i] for i in kept)))
    filters = segment_filters(original or model)[m]
    return reduced, (lambda w, end: filters(kept[w], end))


def runs_in_passes_at(model: Model, m: int) -> bool:
    """Whether muscle ``m``'s wraps run in passes under the segment filters."""
    return runs_in_passes(model, model.muscles[m].path, segment_filters(model)[m])


def path_geometry(model: Model, owners, q, filters=None) -> tuple[list, ca.SX]:
    """The lengths of :func:`path_lengths` and the moment arms -dl/dq (M x C), one forward-mode
    Jacobian row per path (each length is a small part of the graph), through torus searches by
    their implicit derivative (:mod:`.path.implicit`); columns of coordinates that cannot change
    a length are exactly zero."""
    if not owners:
        return [], ca.SX.zeros(0, q.shape[0])
    rooted: dict[str, dict] = {}
    rows = [_with_moment_arms(model, q, lambda m=m, owner=owner: _path_length(
        model, owner, q, rooted, filters[m] if filters else None))
        for m, owner in enumerate(owners)]
    return [values[0] for values, _ in rows], ca.vertcat(*[arms for _, arms in rows])


def _with_moment_arms(model: Model, q: ca.SX, build) -> tuple[ca.SX, ca.SX]:
    """(the values ``build()`` gives, a length first, with the torus searches' values in place;
    the length's moment arms -dl/dq, 1 x C): one forward-mode Jacobian row, through the searches
    by their implicit derivative."""
    columns = length_coordinates(model)
    with implicit.collecting() as searches:
        values = build()
    values, jacobian = implicit.differentiate(values, ca.vertcat(*[q[i] for i in columns]),
                                              searches)
    arms = ca.SX.zeros(1, q.shape[0])
    for k, i in enumerate(columns):
        arms[0, i] = -jacobian[0, k]
    return values, arms


def sample_postures(model: Model, n: int, seed: int = 0) -> np.ndarray:
    """(n, C) postures: the range corners, the defaults, then uniform random within ranges."""
    lo = np.array([c.range[0] for c in model.coordinates])
    hi = np.array([c.range[1] for c in model.coordinates])
    rng = np.random.default_rng(seed)
    fixed = [lo, hi, np.array([c.default_value for c in model.coordinates])]
    return np.vstack(fixed + [lo + (hi - lo) * rng.random((max(n - 3, 0), len(lo)))])


def _segment_reach(model: Model, q, poses) -> dict:
    """reach[muscle][wrap][end point] = True if the straight segment ending at that original path
    point comes near the wrap surface at some sampled posture (within twice its size plus
    NEAR_MARGIN)."""
    samples = sample_postures(model, SAMPLED_POSTURES)
    values = coordinate_values(model, q)
    reach = {}
    for m, muscle in enumerate(model.muscles):
        reach[m] = {}
        if not muscle.path.wraps:
            continue
        points = [point_position(p, poses, values) for p in muscle.path.points]
        objects = [model.wrap_object(w.wrap_object) for w in muscle.path.wraps]
        local = ca.Function("local", [q], [ca.horzcat(*[_in_wrap_frame(obj, poses, p) for p in points])
                                           for obj in objects])
        mapped = local.map(len(samples))(samples.T)
        for w, (obj, coords) in enumerate(zip(objects, mapped if len(objects) > 1 else [mapped],
                                              strict=True)):
            coords = np.array(coords).reshape(3, len(points), -1, order="F")
            reach[m][w] = {end: any(_near(obj, coords[:, start], coords[:, end]).any()
                                    for start in _segment_starts(muscle.path, end))
                           for end in range(1, len(points))}
    return reach


def _in_wrap_frame(obj, poses, point):
    """A ground point in the wrap object's frame."""
    X = poses[obj.body]
    R = ca.DM(body_fixed_xyz(obj.xyz_body_rotation))
    return ca.mtimes(R.T, ca.mtimes(X.R.T, point - X.p) - ca.DM(obj.translation))


def _segment_starts(path, end: int) -> range:
    """Original points that can precede point ``end``: back to the last non-conditional one."""
    start = end - 1
    while start > 0 and isinstance(path.points[start], ConditionalPathPoint):
        start -= 1
    return range(start, end)


def _near(obj, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per sample: does the segment a-b (3 x S, wrap frame) pass near the surface?"""
    t = np.linspace(0.0, 1.0, 41)[:, None, None]
    pts = a[None] + t * (b - a)[None]            # (T, 3, S)
    if isinstance(obj, WrapCylinder):
        radial = np.hypot(pts[:, 0], pts[:, 1])
        return ((radial < 2 * obj.radius + NEAR_MARGIN)
                & (np.abs(pts[:, 2]) < obj.length / 2 + NEAR_MARGIN)).any(axis=0)
    if isinstance(obj, WrapEllipsoid):
        size = 2 * np.asarray(obj.dimensions)[None, :, None] + NEAR_MARGIN
        return (((pts / size) ** 2).sum(axis=1) < 1).any(axis=0)
    extent = obj.radius if isinstance(obj, WrapSphere) else obj.outer_radius + obj.inner_radius
    return (np.linalg.norm(pts, axis=1) < 2 * extent + NEAR_MARGIN).any(axis=0)


def _clear_compiled() -> None:
    """Forget the compiled models this process holds (tests switch cache folders)."""
    _compile.cache_clear()
    _compiling_checks.cache_clear()


compile_model.cache_clear = _clear_compiled
