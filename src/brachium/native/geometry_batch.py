"""A model's muscle geometry as compiled four-lane batches, and an index that finds them again
from the model's geometry alone.

Building a large model's expressions costs more than loading its compiled code (MoBL-ARMS: ~15 s
of CasADi graph building and ~60 s of common-subexpression elimination and hashing, against
a fraction of a second to load the libraries). So each built geometry batch is recorded in the
cache under a key of what the geometry depends on (:func:`geometry_key`: bodies, joints,
couplers, wrap objects, the muscles' names and paths, and brachium's own source; not the
muscles' force parameters), and a later process, or the same model with another tendon slack
length, loads the libraries from that record without building an expression.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .batch import BatchFunction, StagedBatch
from .cache import digest, recalled, recorded_library, remembered, source_digest
from .simd import LARGE, batch_layout, load_batch, simd_batch

INDEX = "geometry_index"


@dataclass(frozen=True)
class ByMuscle:
    """Batched geometry from a function whose output is (M, 1 + C): each muscle's length and
    moment-arm row side by side; called like the plain batch, (lengths, moment arms)."""

    batch: BatchFunction | StagedBatch

    def __call__(self, q: np.ndarray) -> list[np.ndarray]:
        out = self.batch(q)[0]
        return [out[:, :, :1], out[:, :, 1:]]


@functools.lru_cache(maxsize=64)
def geometry_key(model, prune: bool) -> str:
    """A hash of everything a model's muscle geometry depends on (and the pruning option, and
    brachium's source, :func:`.cache.source_digest`)."""
    paths = tuple((m.name, m.path) for m in model.muscles)
    return digest(repr((model.bodies, model.joints, model.couplers, model.wrap_objects, paths)),
                  repr(prune), source_digest())


def recalled_geometry_batch(key: str):
    """The four-lane geometry recorded under ``key``, or None where the cache has none."""
    return recalled(INDEX, key, _from_record)


def geometry_batch(key: str, expressions: Callable[[], tuple], what: str):
    """The four-lane geometry recorded under ``key`` (:func:`.cache.remembered`), or, where the
    cache has no valid record, built by :func:`build_geometry_batch` from ``expressions()``
    (``geometry_fn, q, staged, names``) and recorded."""
    return remembered(INDEX, key, _from_record,
                      lambda: build_geometry_batch(*expressions(), what))


def build_geometry_batch(geometry_fn: ca.Function, q: ca.SX,
                         staged: dict[int, tuple[ca.SX, ca.SX]], names: list[str],
                         what: str):
    """Four-lane geometry of ``geometry_fn`` (q -> lengths, moment arms), and its index
    record. For a large model the outputs are reordered muscle by muscle, so that the
    instruction list computes each muscle's length and its derivatives together: fewer values
    stay alive across the program (MoBL-ARMS: 16 k instead of 177 k). ``staged``: per muscle
    whose wraps run in passes, its row after the first passes and whether OpenSim's loop stops
    there; such muscles run their first passes in the batch, and all passes only at the frames
    where the loop goes on (``names``: the muscles' names)."""
    lengths, arms = geometry_fn(q)
    rows = [ca.horzcat(lengths[i], arms[i, :]) for i in range(lengths.shape[0])]
    compiled = _Recorder(what)
    if not staged and geometry_fn.n_instructions() <= LARGE:
        batch = compiled(geometry_fn)
        record = {"kind": "plain", "first": compiled.parts[0]}
    elif not staged:
        batch = ByMuscle(compiled(ca.Function("geometry_by_muscle", [q], [ca.vertcat(*rows)],
                                              {"cse": True})))
        record = {"kind": "by_muscle", "first": compiled.parts[0]}
    else:
        first = [staged[m][0] if m in staged else row for m, row in enumerate(rows)]
        flags = ca.vertcat(*[stopped for _, stopped in staged.values()])
        head = compiled(ca.Function("geometry_first_passes", [q], [ca.vertcat(*first), flags],
                                    {"cse": True}))
        rest = tuple((m, compiled(ca.Function(f"{names[m]}_all_passes", [q], [rows[m]],
                                              {"cse": True}))) for m in staged)
        batch = ByMuscle(StagedBatch(head, rest))
        record = {"kind": "staged", "first": compiled.parts[0],
                  "rest": [[m, part] for (m, _), part in zip(rest, compiled.parts[1:],
                                                            strict=True)]}
    return batch, record


class _Recorder:
    """Compiles functions with :func:`.simd.simd_batch` and keeps, for each, what the index
    needs to load it again."""

    def __init__(self, what: str):
        self.what, self.parts = what, []

    def __call__(self, fn: ca.Function) -> BatchFunction:
        batch = simd_batch(fn, f"{self.what}: {fn.name()}")
        self.parts.append({"symbol": batch.symbol, "entry": batch.path.stem,
                           "layout": batch_layout(fn)})
        return batch


def _load(part: dict) -> BatchFunction:
    return load_batch(recorded_library(part["entry"]), part["symbol"], part["layout"])


def _from_record(record: dict) -> Callable:
    first = _load(record["first"])
    if record["kind"] == "plain":
        return first
    if record["kind"] == "by_muscle":
        return ByMuscle(first)
    rest = tuple((int(m), _load(part)) for m, part in record["rest"])
    return ByMuscle(StagedBatch(first, rest))
