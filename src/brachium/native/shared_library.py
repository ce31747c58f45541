"""Compile C to shared libraries kept in the cache: CasADi's generated code for any function
(:func:`native`), and our own C sources (the integrators in ``motion/``, :func:`c_library`).

A library is an entry of :mod:`.cache`, named by a hash of its source, headers, flags and the
libraries it links; a later process with the same source loads it at once.
"""

from __future__ import annotations

import os
import subprocess
import tempfile
import warnings
from pathlib import Path

import casadi as ca

from ..errors import BrachiumWarning, SolverError
from .cache import build_entry, compiler, digest
from .progress import Build

REQUIRE_JIT = "BRACHIUM_REQUIRE_JIT"
"""Environment variable: where set (not 0), ``jit=True`` that cannot build native code is an
error instead of a warning (CI sets it, so a test can never pass on the virtual machine
unnoticed)."""

FLAGS = ("-O2", "-fno-semantic-interposition", "-fno-math-errno", "-shared", "-fPIC")
"""``-fno-semantic-interposition`` lets the compiler inline CasADi's helpers (``casadi_sq``,
``casadi_fmax``...), which the generated code declares with external linkage: on arm26's
forward right-hand side, 13 % fewer instructions per call. ``-fno-math-errno`` inlines
``sqrt`` (errno is never read). Neither changes a result."""
INLINE_MIN_MAX = {"  return fmax(x, y);": "  return (x > y || y != y) ? x : y;",
                  "  return fmin(x, y);": "  return (x < y || y != y) ? x : y;"}
"""CasADi's ``casadi_fmax`` / ``casadi_fmin`` call libm's ``fmax`` / ``fmin``, which gcc does
not inline (their rule for NaN). The same rule written out (a NaN argument gives the other one),
inlined: 8 % fewer instructions on arm26's forward right-hand side, the same outputs. Only the
sign of a zero from fmax(0, -0) may differ, which C99 leaves open."""


def jit_fallback(what: str, why: str, instead: str = "CasADi's virtual machine (same numbers, "
                 "slower)") -> None:
    """Say that ``jit=True`` for ``what`` runs on ``instead`` because ``why``: a
    :class:`~brachium.errors.BrachiumWarning`, or a :class:`~brachium.errors.SolverError` where
    :data:`REQUIRE_JIT` is set."""
    message = f"jit=True: {why}; {what} runs on {instead}"
    if os.environ.get(REQUIRE_JIT, "") not in ("", "0"):
        raise SolverError(f"{message} ({REQUIRE_JIT} is set)")
    warnings.warn(message, BrachiumWarning, stacklevel=3)


def native_or_warn(batch, what: str):
    """``batch`` (four-lane machine code from ``batch.machine_code``), or None after
    :func:`jit_fallback` where it could not be built."""
    if batch is None:
        jit_fallback(what, "four-lane machine code needs x86-64 with AVX2, a C compiler and "
                           "glibc's libmvec")
    return batch


def native(fn: ca.Function, options: dict | None = None) -> ca.Function:
    """``fn`` as a function loaded from a compiled shared library (built if not cached);
    ``options`` go to ``casadi.external`` (e.g. ``{"enable_fd": True}``: derivatives by finite
    differences, where a caller such as an integrator asks for them)."""
    return ca.external(fn.name(), str(native_library(fn)), options or {})


def native_library(fn: ca.Function) -> Path:
    """The shared library of ``fn``'s generated C (exporting ``<name>`` and ``<name>_work``),
    built if not cached."""
    return c_library(fn.name(), _inline_min_max(generated_source(fn)), ca.__version__)


def generated_source(fn: ca.Function) -> str:
    """CasADi's C for ``fn`` (no header), as its code generator writes it."""
    with tempfile.TemporaryDirectory() as tmp:
        generator = ca.CodeGenerator(f"{fn.name()}.c", {"with_header": False})
        generator.add(fn)
        generator.generate(tmp + os.sep)
        return (Path(tmp) / f"{fn.name()}.c").read_text()


def c_library(name: str, source: str, salt: str = "", *, headers: dict[str, str] | None = None,
              link: tuple[Path, ...] = ()) -> Path:
    """C ``source`` built into the cache entry ``<name>_<hash>.so`` (once: the hash covers the
    source, the ``headers`` it includes ({file name: text}), ``salt``, the flags and the shared
    libraries it is linked with (``link``: paths, found again at run time by their folder)."""
    cc = compiler()
    if cc is None:
        raise RuntimeError("no C compiler (gcc, cc or clang) on PATH; use jit=False")
    headers = headers or {}
    libraries = [str(Path(path)) for path in link]
    key = digest(source, *headers.values(), salt, " ".join(FLAGS), *libraries)

    def build(tmp: Path) -> Path:
        written, built = tmp / f"{name}.c", tmp / "lib.so"
        written.write_text(source)
        for header, text in headers.items():
            (tmp / header).write_text(text)
        run_paths = [f"-Wl,-rpath,{folder}" for folder in
                     dict.fromkeys(str(Path(path).parent) for path in libraries)]
        with Build(f"native code for {name}"):
            subprocess.run([cc, *FLAGS, str(written), "-o", str(built), *libraries, *run_paths,
                            "-lm"], check=True, capture_output=True)
        return built

    return build_entry(name, key, build, f"native code for {name}")


def _inline_min_max(source: str) -> str:
    """``source`` with CasADi's min/max helpers written out (:data:`INLINE_MIN_MAX`)."""
    for call, written_out in INLINE_MIN_MAX.items():
        source = source.replace(call, written_out)
    return source
