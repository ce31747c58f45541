"""Batched native evaluation of a CasADi SX function, four postures per instruction (AVX2).

Used by ``compile_model(model, jit=True)`` where available; elsewhere :mod:`.shared_library`.

CasADi's own code generator emits scalar C, one posture per call. Here the SX algorithm is walked
instruction by instruction and written as AVX2 intrinsics on ``__m256d`` registers, so each line
evaluates four postures; transcendental functions come from glibc's vector math library
(libmvec). Semantics follow CasADi's: booleans are 1.0/0.0, ``if_else_zero`` masks its branch
(a NaN there is dropped), ``fmin``/``fmax`` ignore a NaN operand, and floating-point contraction
is off so the arithmetic rounds as the scalar code does (transcendentals differ by a few ulp).

Available on x86-64 with AVX2, gcc and libmvec; :func:`simd_available` says. Libraries are
entries of :mod:`.cache`; :func:`machine_code` gives any SX function this form.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
import hashlib
import inspect
import math
import os
import platform
import subprocess
from collections.abc import Callable
from pathlib import Path

import casadi as ca
import numpy as np

from .batch import LANES, BatchFunction
from .cache import build_entry, compiler, cpu_features, recalled, recorded_library, remembered
from .progress import Build

CHUNK = 1000           # SX instructions per generated C function
FLAGS = ("-O2", "-mavx2", "-ffp-contract=off", "-fPIC")
LARGE = 200_000        # instructions above which -O1 is used (compile time; same speed here)
                       # and chunks run over BLOCK groups (the code no longer fits in cache)
UNIT = 100             # chunks per translation unit (units compile in parallel)
BLOCK = 16             # groups of four frames each chunk runs over before the next chunk
WORK_BYTES = 32 << 20  # cap on the values kept between chunks (BLOCK shrinks to fit)

_BINARY = {"OP_ADD": "_mm256_add_pd({0}, {1})", "OP_SUB": "_mm256_sub_pd({0}, {1})",
           "OP_MUL": "_mm256_mul_pd({0}, {1})", "OP_DIV": "_mm256_div_pd({0}, {1})",
           "OP_LT": "TRUTH(_mm256_cmp_pd({0}, {1}, _CMP_LT_OQ))",
           "OP_LE": "TRUTH(_mm256_cmp_pd({0}, {1}, _CMP_LE_OQ))",
           "OP_EQ": "TRUTH(_mm256_cmp_pd({0}, {1}, _CMP_EQ_OQ))",
           "OP_NE": "TRUTH(_mm256_cmp_pd({0}, {1}, _CMP_NEQ_UQ))",
           "OP_AND": "TRUTH(_mm256_and_pd(NONZERO({0}), NONZERO({1})))",
           "OP_OR": "TRUTH(_mm256_or_pd(NONZERO({0}), NONZERO({1})))",
           "OP_IF_ELSE_ZERO": "_mm256_and_pd(NONZERO({0}), {1})",
           "OP_FMIN": "vfmin({0}, {1})", "OP_FMAX": "vfmax({0}, {1})",
           "OP_ATAN2": "_ZGVdN4vv_atan2({0}, {1})", "OP_POW": "_ZGVdN4vv_pow({0}, {1})",
           "OP_CONSTPOW": "_ZGVdN4vv_pow({0}, {1})"}
_UNARY = {"OP_ASSIGN": "{0}", "OP_NEG": "_mm256_xor_pd({0}, SIGNBIT)",
          "OP_SQ": "_mm256_mul_pd({0}, {0})", "OP_TWICE": "_mm256_add_pd({0}, {0})",
          "OP_INV": "_mm256_div_pd(ONE, {0})", "OP_SQRT": "_mm256_sqrt_pd({0})",
          "OP_FABS": "_mm256_andnot_pd(SIGNBIT, {0})", "OP_FLOOR": "_mm256_floor_pd({0})",
          "OP_CEIL": "_mm256_ceil_pd({0})", "OP_NOT": "TRUTH(_mm256_cmp_pd({0}, ZERO, _CMP_EQ_OQ))",
          "OP_SIGN": "vsign({0})"}
_LIBMVEC = ("sin", "cos", "tan", "exp", "log", "asin", "acos", "atan", "sinh", "cosh", "tanh",
            "asinh", "acosh", "atanh", "erf")
_UNARY.update({f"OP_{name.upper()}": f"_ZGVdN4v_{name}({{0}})" for name in _LIBMVEC})

_PRELUDE = """#include <immintrin.h>
#include <math.h>
#include <stdlib.h>
#define TRUTH(m) _mm256_and_pd((m), ONE)
#define NONZERO(a) _mm256_cmp_pd((a), ZERO, _CMP_NEQ_UQ)
""" + "".join(f"__m256d _ZGVdN4v_{n}(__m256d);\n" for n in _LIBMVEC) + """
__m256d _ZGVdN4vv_atan2(__m256d, __m256d);
__m256d _ZGVdN4vv_pow(__m256d, __m256d);
#define ONE _mm256_set1_pd(1.0)
#define ZERO _mm256_setzero_pd()
#define SIGNBIT _mm256_set1_pd(-0.0)
static inline __m256d vfmax(__m256d a, __m256d b) {
  return _mm256_blendv_pd(_mm256_max_pd(a, b), a, _mm256_cmp_pd(b, b, _CMP_UNORD_Q));
}
static inline __m256d vfmin(__m256d a, __m256d b) {
  return _mm256_blendv_pd(_mm256_min_pd(a, b), a, _mm256_cmp_pd(b, b, _CMP_UNORD_Q));
}
static inline __m256d vsign(__m256d x) {
  __m256d r = _mm256_blendv_pd(x, ONE, _mm256_cmp_pd(x, ZERO, _CMP_GT_OQ));
  return _mm256_blendv_pd(r, _mm256_set1_pd(-1.0), _mm256_cmp_pd(x, ZERO, _CMP_LT_OQ));
}
"""


def generator_fingerprint() -> str:
    """A hash of what decides the generated code and how it is built: the instruction forms,
    the prelude, the chunking constants and flags, and the source of the functions that write
    and compile it (not the rest of this module, whose edits leave cached libraries valid)."""
    writers = (_constant, _instruction, _reads_writes, _liveness, _chunk, simd_source, _build)
    constants = (CHUNK, FLAGS, LARGE, UNIT, BLOCK, WORK_BYTES, _BINARY, _UNARY, _PRELUDE, LANES)
    digest = hashlib.sha256(repr(constants).encode())
    for writer in writers:
        digest.update(inspect.getsource(writer).encode())
    return digest.hexdigest()


def simd_available() -> bool:
    """x86-64 with AVX2, a C compiler and glibc's libmvec."""
    if platform.machine() not in ("x86_64", "AMD64") or compiler() is None:
        return False
    return _has_libmvec() and "avx2" in cpu_features()


@functools.cache
def _has_libmvec() -> bool:
    """Whether glibc's vector math library is there (looked up once: it runs ldconfig)."""
    return ctypes.util.find_library("mvec") is not None


def _constant(value: float) -> str:
    if math.isnan(value):
        return "_mm256_set1_pd(NAN)"
    if math.isinf(value):
        return f"_mm256_set1_pd({'-' if value < 0 else ''}INFINITY)"
    return f"_mm256_set1_pd({value!r})"


def _instruction(fn: ca.Function, i: int, names: dict, n_in: int, n_out: list[int]) -> str:
    """One SX instruction as C on four lanes (work variables named w<index>)."""
    op = names[fn.instruction_id(i)]
    args = [f"w{a}" for a in fn.instruction_input(i)]
    result = fn.instruction_output(i)
    if op == "OP_INPUT":
        nz = fn.instruction_input(i)[1]
        lanes = ", ".join(f"x[(k+{lane})*{n_in}+{nz}]" for lane in reversed(range(LANES)))
        return f"w{result[0]} = _mm256_set_pd({lanes});"
    if op == "OP_OUTPUT":
        which, nz = result
        stores = " ".join(f"out[{which}][(k+{lane})*{n_out[which]}+{nz}] = buf[{lane}];"
                          for lane in range(LANES))
        return f"_mm256_storeu_pd(buf, {args[0]}); {stores}"
    if op == "OP_CONST":
        return f"w{result[0]} = {_constant(fn.instruction_constant(i))};"
    if op in _BINARY:
        return f"w{result[0]} = {_BINARY[op].format(*args)};"
    if op in _UNARY:
        return f"w{result[0]} = {_UNARY[op].format(args[0])};"
    raise NotImplementedError(f"{fn.name()}: operation {op} has no SIMD form")


def _reads_writes(fn: ca.Function, i: int, names: dict) -> tuple[list[int], list[int]]:
    op = names[fn.instruction_id(i)]
    reads = [] if op in ("OP_INPUT", "OP_CONST") else list(fn.instruction_input(i))
    writes = [] if op == "OP_OUTPUT" else [fn.instruction_output(i)[0]]
    return reads, writes


def _liveness(fn, chunks, names) -> tuple[list[list[int]], list[list[int]]]:
    """Per chunk: work values it reads before writing (live in) and the values it writes that a
    later chunk reads (live out)."""
    live_in, written = [], []
    for indices in chunks:
        reads_first, writes = [], []
        for i in indices:
            reads, outs = _reads_writes(fn, i, names)
            reads_first += [r for r in reads if r not in writes and r not in reads_first]
            writes += [w for w in outs if w not in writes]
        live_in.append(reads_first)
        written.append(writes)
    later: set[int] = set()
    live_out = [[] for _ in chunks]
    for c in reversed(range(len(chunks))):
        live_out[c] = [w for w in written[c] if w in later]
        later |= set(live_in[c])
    return live_in, live_out


def _chunk(fn, indices, names, n_in, n_out, symbol, live_in, live_out, slot, block) -> str:
    """A function evaluating instructions ``indices`` for ``nb`` groups of four frames from
    frame k0 (one group when ``block`` is 1), so its code stays in cache while it runs over
    them; values crossing chunks live in W, slot-major (W[slot * block + group])."""
    used = sorted({j for i in indices for j in _reads_writes(fn, i, names)[1]} | set(live_in))
    body = [f"void {symbol}(const double* x, double** out, long k0, long nb, __m256d* W) {{",
            "  double buf[4];"]
    body += [f"  __m256d {', '.join(f'w{j}' for j in used[s:s + 12])};"
             for s in range(0, len(used), 12)]
    if block == 1:
        body += ["  { long k = k0; (void)nb;"]
        at = {j: f"W[{slot[j]}]" for j in set(live_in) | set(live_out)}
    else:
        body += ["  for (long b = 0; b < nb; ++b) {", f"  long k = k0 + {LANES} * b;"]
        at = {j: f"W[{slot[j]} * {block} + b]" for j in set(live_in) | set(live_out)}
    body += [f"  w{j} = {at[j]};" for j in live_in]
    body += [f"  {_instruction(fn, i, names, n_in, n_out)}" for i in indices]
    body += [f"  {at[j]} = w{j};" for j in live_out]
    return "\n".join(body + ["  }", "}", ""])


def simd_source(fn: ca.Function, symbol: str) -> list[str]:
    """C translation units defining ``void symbol(const double* x, double** out, long n)``:
    inputs and outputs of the single-input SX function ``fn``, frames first, n a multiple of
    LANES. The instructions are split into functions of CHUNK, so the compiler's register
    allocation stays fast on models of any size, and the functions into units of UNIT, compiled
    in parallel; the first unit holds the driver. Above LARGE instructions the machine code no
    longer fits in cache, so the driver runs each chunk over BLOCK groups of frames before the
    next, reading the code once per BLOCK groups instead of once per group."""
    names = {getattr(ca, n): n for n in dir(ca) if n.startswith("OP_")}
    n_in, n_out = fn.nnz_in(0), [fn.nnz_out(i) for i in range(fn.n_out())]
    total = fn.n_instructions()
    chunks = [range(s, min(s + CHUNK, total)) for s in range(0, total, CHUNK)]
    live_in, live_out = _liveness(fn, chunks, names)
    crossing = sorted({j for c in live_in for j in c} | {j for c in live_out for j in c})
    slot = {j: k for k, j in enumerate(crossing)}
    block = 1 if total <= LARGE else max(1, min(BLOCK, WORK_BYTES // (32 * max(len(crossing), 1))))
    prelude = _PRELUDE + f"#define BLOCK {block}\n"
    parts = [_chunk(fn, c, names, n_in, n_out, f"{symbol}_{j}", live_in[j], live_out[j], slot,
                    block) for j, c in enumerate(chunks)]
    declare = [f"void {symbol}_{j}(const double*, double**, long, long, __m256d*);"
               for j in range(len(chunks))]
    calls = [f"    {symbol}_{j}(x, out, k0, nb, W);" for j in range(len(chunks))]
    main = [f"void {symbol}(const double* x, double** out, long n) {{",
            f"  __m256d* W = aligned_alloc(32, sizeof(__m256d) * BLOCK * {max(len(crossing), 1)});",
            f"  for (long k0 = 0; k0 < n; k0 += {LANES} * BLOCK) {{",
            f"    long nb = (n - k0) / {LANES} < BLOCK ? (n - k0) / {LANES} : BLOCK;",
            *calls, "  }", "  free(W);", "}", ""]
    units = ["\n".join([prelude, *declare, *main])]
    units += ["\n".join([prelude, *parts[s:s + UNIT]]) for s in range(0, len(parts), UNIT)]
    return units


def _build(units: list[str], flags: tuple[str, ...], tmp: Path, build: Build) -> Path:
    """Compile the units in parallel (as many at once as there are CPUs) and link them; the
    compilers still running are stopped if this is interrupted."""
    objects, running = [], []
    try:
        for j, text in enumerate(units):
            c_file, obj = tmp / f"unit{j}.c", tmp / f"unit{j}.o"
            c_file.write_text(text)
            if len(running) >= (os.cpu_count() or 1):
                _wait(running.pop(0))
                build.step(len(objects) - len(running), len(units) + 1)
            running.append(subprocess.Popen([compiler(), *flags, "-c", str(c_file), "-o",
                                             str(obj)], stdout=subprocess.PIPE,
                                            stderr=subprocess.PIPE))
            objects.append(str(obj))
        while running:
            _wait(running.pop(0))
            build.step(len(objects) - len(running), len(units) + 1)
    except BaseException:
        for process in running:
            process.kill()
            process.wait()
        raise
    built = tmp / "lib.so"
    subprocess.run([compiler(), "-shared", *objects, "-o", str(built), "-lmvec", "-lm"],
                   check=True, capture_output=True)
    build.step(len(units) + 1, len(units) + 1)
    return built


def _wait(process: subprocess.Popen) -> None:
    _, err = process.communicate()
    if process.returncode != 0:
        raise subprocess.CalledProcessError(process.returncode, process.args, stderr=err)


def _digest(fn: ca.Function, flags: tuple[str, ...]) -> str:
    """Cache key: the function itself (CasADi's serialization) and the compiler flags (the code
    generator is in the cache's environment key), so a cached library is found without writing
    its source again."""
    key = hashlib.sha256(fn.serialize().encode())
    key.update(" ".join(flags).encode())
    return key.hexdigest()[:20]


COMPILE_RATE = {"-O1": 2200.0, "-O2": 3000.0}
"""SX instructions compiled per second per core (arm26 and MoBL-ARMS, 2-core VM): the
estimate a progress line gives."""


def _estimate(instructions: int, flags: tuple[str, ...]) -> float:
    """Seconds the compile of ``instructions`` with ``flags`` should take on this machine."""
    rate = COMPILE_RATE["-O1" if "-O1" in flags else "-O2"]
    return instructions / (rate * min(os.cpu_count() or 1, 1 + instructions // (CHUNK * UNIT)))


def simd_batch(fn: ca.Function, what: str | None = None) -> BatchFunction:
    """Compile ``fn`` (SX, one dense input) for four-lane batched evaluation, cached on disk;
    ``what`` names it in progress lines."""
    symbol = f"{fn.name()}_simd"
    flags = tuple("-O1" if f == "-O2" and fn.n_instructions() > LARGE else f for f in FLAGS)
    what = what or f"four-lane machine code for {fn.name()}"

    def build(tmp: Path) -> Path:
        with Build(f"{what} ({fn.n_instructions():,} instructions)",
                   _estimate(fn.n_instructions(), flags)) as progress:
            return _build(simd_source(fn, symbol), flags, tmp, progress)

    library = build_entry(symbol, _digest(fn, flags), build, what)
    return load_batch(library, symbol, batch_layout(fn))


def batch_layout(fn: ca.Function) -> dict:
    """What :func:`load_batch` needs besides the library: sizes, output patterns, instructions
    (JSON-ready, so a cached library loads without building ``fn``)."""
    return {"n_in": fn.nnz_in(0), "n_out": [fn.nnz_out(i) for i in range(fn.n_out())],
            "patterns": [[sp.size1(), sp.size2(), list(sp.row()), list(sp.get_col())]
                         for sp in (fn.sparsity_out(i) for i in range(fn.n_out()))],
            "instructions": fn.n_instructions()}


def load_batch(library: Path, symbol: str, layout: dict) -> BatchFunction:
    """The :class:`BatchFunction` of a compiled library."""
    lib = ctypes.CDLL(str(library))
    getattr(lib, symbol).restype = None
    patterns = tuple((rows, cols, np.array(nz_rows, int), np.array(nz_cols, int))
                     for rows, cols, nz_rows, nz_cols in layout["patterns"])
    return BatchFunction(lib, symbol, layout["n_in"], tuple(layout["n_out"]), patterns,
                         layout["instructions"], path=library)


def machine_code(fn: ca.Function):
    """``fn`` (SX) as four-lane machine code for frames-first arrays: a callable taking one
    array per input of ``fn`` (each (N, size), or 1-D for the same value at every frame) and
    returning one (N, size) array per output; None where AVX2 code cannot be built
    (:func:`simd_available`). Compiled once per function, cached on disk."""
    if not simd_available():
        return None
    return _packed_code(fn)[0]


def recalled_machine_code(name: str, key: str):
    """The machine code recorded in the index ``name_key`` by :func:`remembered_machine_code`,
    or None where the cache has none (or this machine cannot run it)."""
    if not simd_available():
        return None
    return recalled(name, key, _code_from_record)


def remembered_machine_code(name: str, key: str, build: Callable[[], ca.Function]):
    """:func:`machine_code` of the function ``build()`` gives, recorded in the cache's index
    ``name_key`` (:func:`.cache.remembered`): a later process loads it without calling
    ``build``."""
    if not simd_available():
        return None
    return remembered(name, key, _code_from_record, lambda: _packed_code(build()))


def _packed_code(fn: ca.Function):
    """(the evaluator of ``fn``'s inputs and outputs packed into one each and compiled, the
    record that loads it again)."""
    inputs = fn.sx_in()
    packed = ca.Function(f"{fn.name()}_packed", [ca.vertcat(*inputs)],
                         [ca.vertcat(*fn.call(inputs))])
    batch = simd_batch(packed)
    record = {"entry": batch.path.stem, "symbol": batch.symbol, "layout": batch_layout(packed),
              "ends": np.cumsum([0] + [fn.nnz_in(k) for k in range(fn.n_in())]).tolist(),
              "out_ends": np.cumsum([0] + [fn.nnz_out(k) for k in range(fn.n_out())]).tolist()}
    return _evaluator(batch, record["ends"], record["out_ends"]), record


def _code_from_record(record: dict):
    batch = load_batch(recorded_library(record["entry"]), record["symbol"], record["layout"])
    return _evaluator(batch, record["ends"], record["out_ends"])


def _evaluator(batch: BatchFunction, ends: list[int], out_ends: list[int]):
    pieces = list(zip(out_ends[:-1], out_ends[1:], strict=True))

    def evaluate(*arrays):
        n = next(len(a) for a in arrays if np.ndim(a) == 2)
        packed = np.empty((n, ends[-1]))
        for k, a in enumerate(arrays):      # a 1-D input broadcasts over the frames
            packed[:, ends[k]:ends[k + 1]] = a
        out = batch(packed)[0][:, :, 0]
        return [out[:, start:stop] for start, stop in pieces]

    return evaluate
