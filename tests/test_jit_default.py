"""The default ``jit=None`` (brachium.native.mode): compiled code where the cache already holds
it for the model, the virtual machine otherwise, never a compile nobody asked for;
``BRACHIUM_JIT`` changes the default. And functions kept serialized in the cache
(``remembered_function``: path-repair candidates, straight paths) are built once."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pandas as pd
import pytest

import brachium
from brachium.compile import compile_model
from brachium.errors import InputError
from brachium.native import cache
from brachium.native.mode import JIT

from .test_geometry import hinge_model


@pytest.fixture
def fresh_cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv(cache.CACHE, str(folder))
    monkeypatch.setattr(cache, "_FALLBACK", [])
    monkeypatch.delenv(JIT, raising=False)
    _forget_compiled()                   # what this process holds from other cache folders
    yield folder
    _forget_compiled()


def _forget_compiled():
    from brachium.compile import straight_lengths
    from brachium.load_sharing.strength import _native_strength

    for cached in (compile_model, straight_lengths, _native_strength):
        cached.cache_clear()


def _compiled(folder):
    return sorted(folder.rglob("*.so"))


def test_the_default_runs_compiled_code_only_once_the_cache_has_it(fresh_cache, simd):
    model = hinge_model()
    q = np.linspace(0.1, 2.4, 21)[:, None]
    assert compile_model(model).backend == "vm"
    vm = brachium.moment_arms(model, q)
    assert _compiled(fresh_cache) == []                     # nothing compiled unasked
    compiled = brachium.moment_arms(model, q, jit=True)
    assert _compiled(fresh_cache)
    assert compile_model(model).backend == "simd"           # now found in the cache
    np.testing.assert_allclose(brachium.moment_arms(model, q), compiled, rtol=0, atol=0)
    np.testing.assert_allclose(compiled, vm, rtol=1e-13)
    assert compile_model(model, jit=False).backend == "vm"


def test_brachium_jit_changes_the_default(fresh_cache, monkeypatch, simd):
    model = hinge_model()
    monkeypatch.setenv(JIT, "never")
    assert compile_model(model).backend == "vm"
    monkeypatch.setenv(JIT, "always")
    assert compile_model(model).backend == "simd" and _compiled(fresh_cache)
    monkeypatch.setenv(JIT, "never")
    assert compile_model(model).backend == "vm"             # even with the cache filled
    assert compile_model(model, jit=True).backend == "simd"  # an explicit jit wins
    monkeypatch.setenv(JIT, "sometimes")
    with pytest.raises(InputError, match="BRACHIUM_JIT='sometimes': use one of auto, always"):
        compile_model(model)


def test_the_default_strength_is_the_cached_machine_code(arm26, fresh_cache, monkeypatch, simd):
    """Static optimization's rigid-tendon strengths: by default the machine code once it is in
    the cache (the expressions are then never built), the virtual machine before."""
    from brachium.load_sharing import strength

    muscles = list(arm26.muscles)
    lengths = np.array([[m.tendon_slack_length + m.optimal_fiber_length * f for m in muscles]
                        for f in (0.9, 1.1)])
    speeds = np.full_like(lengths, -0.1)
    vm = strength.rigid_tendon_strength(muscles, lengths, speeds)
    assert _compiled(fresh_cache) == []
    compiled = strength.rigid_tendon_strength(muscles, lengths, speeds, jit=True)

    def unbuilt(_):
        raise AssertionError("the strength expressions were built")

    monkeypatch.setattr(strength, "_strength_function", unbuilt)
    default = strength.rigid_tendon_strength(muscles, lengths, speeds)
    for a, b, c in zip(default, compiled, vm, strict=True):
        np.testing.assert_array_equal(a, b)
        np.testing.assert_allclose(a, c, rtol=1e-12, atol=1e-9)


def test_a_remembered_function_is_built_once_and_loaded_after(fresh_cache):
    calls = []

    def build():
        calls.append(1)
        x = ca.SX.sym("x")
        return ca.Function("f", [x], [ca.sin(x) * x])

    first = cache.remembered_function("demo", "k1", build, "a demo function")
    again = cache.remembered_function("demo", "k1", build, "a demo function")
    assert len(calls) == 1 and float(again(0.5)) == pytest.approx(np.sin(0.5) * 0.5, abs=0)
    assert float(first(0.5)) == float(again(0.5))
    (saved,) = fresh_cache.rglob("demo_k1.casadi")
    saved.write_bytes(saved.read_bytes()[:-10])              # truncated: rebuilt, with a warning
    with pytest.warns(cache.CacheWarning, match="does not match its record"):
        cache.remembered_function("demo", "k1", build, "a demo function")
    assert len(calls) == 2
    assert [p.name for _, p, _ in cache.entries(fresh_cache)] == ["demo_k1.casadi"]


def test_a_function_is_saved_as_built_and_simplified_once_compiled_code_asks(fresh_cache):
    """A run on the virtual machine saves the function as built (eliminating common
    subexpressions costs more than one run saves); a run on compiled code replaces the entry
    with the simplified function, which every later run takes."""
    calls = []

    def build():
        calls.append(1)
        x = ca.SX.sym("x")
        return ca.Function("f", [x], [ca.sin(x) * x + (ca.sin(x) * x) ** 2])

    plain = cache.remembered_function("twice", "k", build, "a demo", simplify=True)
    assert [p.name for _, p, _ in cache.entries(fresh_cache)] == ["twice_k.casadi"]
    with cache.simplifying():
        simplified = cache.remembered_function("twice", "k", build, "a demo", simplify=True)
    assert len(calls) == 1                                   # the plain entry was loaded
    assert [p.name for _, p, _ in cache.entries(fresh_cache)] == ["twice_simplified_k.casadi"]
    assert simplified.n_instructions() < plain.n_instructions()
    assert float(simplified(0.7)) == float(plain(0.7))
    later = cache.remembered_function("twice", "k", build, "a demo", simplify=True)
    assert len(calls) == 1 and later.n_instructions() == simplified.n_instructions()
    with cache.simplifying(False):
        cache.remembered_function("other", "k", build, "a demo", simplify=True)
    assert len(calls) == 2 and (fresh_cache / cache.environment_key() / "other_k.casadi").exists()


def test_path_functions_are_kept_in_the_cache(arm26, fresh_cache):
    """The straight-path lengths the checks compare with are saved once per model geometry."""
    from brachium.compile import straight_lengths

    straight_lengths.cache_clear()
    first = straight_lengths(arm26)
    (saved,) = fresh_cache.rglob("straight_lengths_*.casadi")
    straight_lengths.cache_clear()
    stamp = saved.stat().st_mtime_ns
    q = np.array([[0.1, 0.5]])
    np.testing.assert_array_equal(np.array(straight_lengths(arm26)(q.T)),
                                  np.array(first(q.T)))
    assert saved.stat().st_mtime_ns == stamp


def test_the_default_simulation_takes_the_cached_right_hand_side(fresh_cache, c_compiler):
    """``simulate``: the virtual machine until the compiled right-hand side of this model and
    these settings is in the cache, then the compiled loop, with the same states."""
    from brachium.motion.forward import _native_library

    from .test_dynamics import pendulum

    _native_library.cache_clear()
    run = lambda **options: brachium.simulate(  # noqa: E731
        pendulum(), lambda t: np.zeros(0), t_end=0.3, step=0.05,
        initial=dict(q=[0.8, 0.3], qdot=[0.0, 0.0]), **options)
    assert run().backend == "vm"
    assert _compiled(fresh_cache) == []
    compiled = run(jit=True)
    assert compiled.backend == "compiled-loop"
    default = run()
    assert default.backend == "compiled-loop"
    np.testing.assert_array_equal(default.states.to_numpy(), compiled.states.to_numpy())
    assert run(jit=False).backend == "vm"
    _native_library.cache_clear()


def test_the_path_checks_run_as_machine_code_once_jit_asks(fresh_cache, simd):
    """The checks' own functions (straight paths, repair candidates, built paths): the virtual
    machine by default; compiled by a ``jit=True`` call, with the same numbers; then found in the
    cache by the default, which compiles nothing more."""
    from .test_path_checks import _model

    model = _model()                      # its wrap goes the long way at 24 of these postures
    q = np.linspace(-1.0, 1.0, 41)[:, None]

    def run(**options):
        with pytest.warns(brachium.PathWarning, match="24 of 41 postures repaired"):
            return brachium.lengths_and_moment_arms(model, q, check_surfaces=True, **options)

    def code_records():
        return sorted({p.name.split("_code_")[0] for p in fresh_cache.rglob("*_code_*.json")})

    vm = run()
    assert code_records() == []
    compiled = run(jit=True)
    assert code_records() == ["straight_lengths", "wrap_nodes", "wrap_subset"]
    for ours, theirs in zip(compiled, vm, strict=True):
        np.testing.assert_allclose(ours, theirs, rtol=1e-13, atol=1e-15)
    pd.testing.assert_frame_equal(compiled.checks.flags, vm.checks.flags, rtol=1e-12)
    libraries = _compiled(fresh_cache)
    _forget_compiled()
    again = run()
    assert compile_model(model).backend == "simd" and not compile_model(model).compiles_checks
    assert _compiled(fresh_cache) == libraries                    # nothing compiled
    np.testing.assert_array_equal(again.lengths, compiled.lengths)
    np.testing.assert_array_equal(again.moment_arms, compiled.moment_arms)
