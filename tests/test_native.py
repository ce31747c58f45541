"""jit=True: native code from CasADi's code generator, cached on disk, same numbers as the VM."""

import casadi as ca
import numpy as np
import pytest

import brachium
from brachium.compile import compile_model
from brachium.native.simd import simd_available

from .test_geometry import hinge_model

pytestmark = pytest.mark.usefixtures("c_compiler")
JIT_BACKEND = "simd" if simd_available() else "native"
"""What jit=True must run here (four-lane code where AVX2 is, else CasADi's C)."""


def test_native_matches_vm_and_is_cached(tmp_path, monkeypatch):
    monkeypatch.setenv("BRACHIUM_CACHE", str(tmp_path))
    model = hinge_model()
    q = np.linspace(0, 2.5, 50)[:, None]
    native = brachium.moment_arms(model, q, jit=True)
    assert compile_model(model, jit=True).backend == JIT_BACKEND
    np.testing.assert_allclose(native, brachium.moment_arms(model, q, jit=False), rtol=1e-13)
    libraries = sorted(tmp_path.glob("*/*.so"))    # <cache>/<environment>/<entry>.so
    # the geometry's, and (four-lane code) the straight paths' that the path checks compare with
    assert len(libraries) == (2 if JIT_BACKEND == "simd" else 1)
    compile_model.cache_clear()
    stamps = [library.stat().st_mtime_ns for library in libraries]
    np.testing.assert_allclose(brachium.muscle_tendon_lengths(model, q, jit=True),
                               brachium.muscle_tendon_lengths(model, q, jit=False), rtol=1e-13)
    assert [library.stat().st_mtime_ns for library in libraries] == stamps   # loaded, not rebuilt
    assert sorted(tmp_path.glob("*/*.so")) == libraries


def test_arm26_batch_matches_vm(arm26):
    """The four-lane (or scalar native) code of a model with wrapping equals the VM's numbers
    (the session's cache: test_cache compiles arm26 there too)."""
    lo, hi = np.array([c.range for c in arm26.coordinates]).T
    q = lo + (hi - lo) * np.random.default_rng(5).random((1001, 2))
    fast = brachium.lengths_and_moment_arms(arm26, q, jit=True)
    assert compile_model(arm26, jit=True).backend == JIT_BACKEND
    slow = brachium.lengths_and_moment_arms(arm26, q, jit=False)
    np.testing.assert_allclose(fast[0], slow[0], rtol=0, atol=1e-13)
    # libmvec: a few ulp, amplified by the wrap solves (measured 1.9e-13 with this AVX2 build;
    # another glibc's libmvec may differ more)
    np.testing.assert_allclose(fast[1], slow[1], rtol=0, atol=1e-10)


def test_staged_batch_matches_vm(tmp_path, monkeypatch):
    """ejc's PRT (two interacting cylinders) runs its wrap passes in two stages in the batch:
    all passes only at the postures where OpenSim's loop goes on after two (~0.3 %)."""
    from brachium.compile import muscle_length_passes, staged_muscles
    from brachium.path.geometry_path import FIRST_PASSES

    monkeypatch.setenv("BRACHIUM_CACHE", str(tmp_path))
    ejc = brachium.load_model("ejc")
    staged = staged_muscles(ejc)
    assert [ejc.muscles[m].name for m in staged] == ["PRT"]
    lo, hi = np.array([c.range for c in ejc.coordinates]).T
    q = lo + (hi - lo) * np.random.default_rng(7).random((2000, len(lo)))
    symbol = ca.SX.sym("q", len(lo))
    stopped = ca.Function("stopped", [symbol], [muscle_length_passes(ejc, staged[0], symbol,
                                                                     FIRST_PASSES)[1]])
    flags = np.array(stopped.map(len(q))(q.T)).ravel()
    assert 0 < np.count_nonzero(flags == 0) < len(q)           # both stages are exercised
    fast = brachium.lengths_and_moment_arms(ejc, q, jit=True)
    assert compile_model(ejc, jit=True).backend == JIT_BACKEND
    slow = brachium.lengths_and_moment_arms(ejc, q, jit=False)
    np.testing.assert_allclose(fast[0], slow[0], rtol=0, atol=1e-13)
    np.testing.assert_allclose(fast[1], slow[1], rtol=0, atol=1e-10)   # libmvec; measured 2.8e-12


def test_min_max_written_out_keep_c99_rule(tmp_path, monkeypatch):
    """The compiled min/max (written out, not libm calls) give what the VM's C99 fmax / fmin
    give, NaN (the other argument) and infinities included."""
    from brachium.native import INLINE_MIN_MAX, generated_source, native

    monkeypatch.setenv("BRACHIUM_CACHE", str(tmp_path))
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    vm = ca.Function("min_max", [x, y], [ca.fmax(x, y), ca.fmin(x, y)])
    source = generated_source(vm)
    assert all(call in source for call in INLINE_MIN_MAX)     # the lines replaced are there
    compiled = native(vm)
    values = [np.nan, -np.inf, -2.0, -0.5, -0.0, 0.0, 1.0, 3.0, np.inf]
    pairs = np.array([(a, b) for a in values for b in values]).T
    expected = [np.array(out).ravel() for out in vm.map(pairs.shape[1])(*pairs)]
    got = [np.array(out).ravel() for out in compiled.map(pairs.shape[1])(*pairs)]
    for want, have in zip(expected, got, strict=True):
        np.testing.assert_array_equal(have, want)
    assert np.array_equal(np.fmax(pairs[0], pairs[1]), expected[0], equal_nan=True)
    assert np.array_equal(np.fmin(pairs[0], pairs[1]), expected[1], equal_nan=True)
