"""The cache of compiled code (brachium.native.cache): entries keyed by their environment, built
under a lock by one process at a time, published whole, checked against their record, and a
cache folder that cannot be written falling back with a warning. Each fault is made for real:
a truncated library, two processes at once, SIGINT during a compile, a cache of another CPU."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from brachium.native import cache, progress
from brachium.native.shared_library import c_library

from .conftest import REPO

SOURCE = "double twice(double x) { return 2 * x; }\n"


@pytest.fixture
def fresh_cache(tmp_path, monkeypatch):
    """An empty cache folder for this test (and no fallback folder left from another)."""
    folder = tmp_path / "cache"
    monkeypatch.setenv(cache.CACHE, str(folder))
    monkeypatch.setattr(cache, "_FALLBACK", [])
    return folder


def _twice(library: Path) -> float:
    import ctypes

    lib = ctypes.CDLL(str(library))
    lib.twice.restype, lib.twice.argtypes = ctypes.c_double, [ctypes.c_double]
    return lib.twice(1.5)


def _libraries(folder: Path) -> list[Path]:
    return sorted(folder.rglob("*.so"))


def test_an_entry_is_built_once_with_its_record_in_this_environment(fresh_cache, c_compiler):
    library = c_library("twice", SOURCE)
    assert library.parent == fresh_cache / cache.environment_key()
    assert _twice(library) == 3.0
    record = json.loads(library.with_suffix(".json").read_text())
    assert record["size"] == library.stat().st_size
    assert record["cpu"] == " ".join(cache.cpu_features())
    stamp = library.stat().st_mtime_ns
    assert c_library("twice", SOURCE) == library and library.stat().st_mtime_ns == stamp
    assert not list(library.parent.glob(".building-*"))


def test_a_truncated_entry_is_detected_and_rebuilt(fresh_cache, c_compiler):
    library = c_library("twice", SOURCE)
    size = library.stat().st_size
    with open(library, "r+b") as data:
        data.truncate(size // 2)
    with pytest.warns(cache.CacheWarning, match="does not match its record"):
        again = c_library("twice", SOURCE)
    assert again == library and library.stat().st_size == size
    assert _twice(library) == 3.0


def test_a_library_changed_behind_its_record_is_rebuilt(fresh_cache, c_compiler):
    """Same size, other bytes: the SHA-256 catches what the size does not."""
    library = c_library("twice", SOURCE)
    data = bytearray(library.read_bytes())
    data[len(data) // 2] ^= 0xFF
    library.write_bytes(bytes(data))
    with pytest.warns(cache.CacheWarning):
        c_library("twice", SOURCE)
    assert _twice(library) == 3.0


def test_an_unwritable_cache_falls_back_with_one_warning(tmp_path, monkeypatch, c_compiler):
    """The cache path runs through a file, which no process (root included) can make a folder
    in: the library is built in a temporary folder and works; one warning says so."""
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("")
    monkeypatch.setenv(cache.CACHE, str(blocker / "cache"))
    monkeypatch.setattr(cache, "_FALLBACK", [])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        first = c_library("twice", SOURCE)
        second = c_library("twice", SOURCE + "\n")
    messages = [str(w.message) for w in caught if issubclass(w.category, cache.CacheWarning)]
    assert len(messages) == 1 and "cannot be written to" in messages[0]
    assert first.parent == second.parent == cache._FALLBACK[0]
    assert _twice(first) == 3.0


def test_a_read_only_cache_is_still_read(fresh_cache, monkeypatch, c_compiler):
    """Entries already in a cache this process may not write are used as they are."""
    library = c_library("twice", SOURCE)
    monkeypatch.setattr(cache, "_can_write", lambda folder: False)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert c_library("twice", SOURCE) == library


def test_a_cache_made_on_another_cpu_is_not_used(fresh_cache, monkeypatch, c_compiler):
    """An entry built where the instruction set differs (here: a machine without AVX2) lives in
    that environment's folder: this machine neither finds nor overwrites it."""
    monkeypatch.setattr(cache, "cpu_features", lambda: ("x86_64",))
    foreign = c_library("twice", SOURCE)
    monkeypatch.undo()
    monkeypatch.setenv(cache.CACHE, str(fresh_cache))
    if cache.cpu_features() == ("x86_64",):
        pytest.skip("this machine has no AVX2: the two environments are the same")
    assert cache.find_entry(*foreign.stem.rsplit("_", 1)) is None
    own = c_library("twice", SOURCE)
    assert own != foreign and own.parent.name == cache.environment_key() != foreign.parent.name
    assert foreign.exists()


BUILD_SCRIPT = textwrap.dedent("""
    import sys, time
    from pathlib import Path
    from brachium.native import cache

    def build(tmp):
        with open(sys.argv[1], "a") as log:
            log.write("built\\n")
        time.sleep(5)          # long enough for the other process to arrive meanwhile
        out = tmp / "lib.so"
        out.write_bytes(b"x" * 1000)
        return out

    print(cache.build_entry("shared", "k1", build, "a shared entry"))
""")


def test_two_processes_building_one_entry_build_it_once(fresh_cache, tmp_path):
    log = tmp_path / "builds.log"
    script = tmp_path / "build.py"
    script.write_text(BUILD_SCRIPT)
    env = {**os.environ, cache.CACHE: str(fresh_cache)}
    runs = [subprocess.Popen([sys.executable, str(script), str(log)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=env) for _ in range(2)]
    outputs = [run.communicate(timeout=120) for run in runs]
    assert all(run.returncode == 0 for run in runs), outputs
    assert log.read_text() == "built\n"
    assert outputs[0][0] == outputs[1][0]
    assert any("waiting for another process building a shared entry" in err
               for _, err in outputs)


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


SLOW_SOURCE_SCRIPT = textwrap.dedent("""
    from brachium.native.shared_library import c_library
    body = "".join(f"double f{i}(double x) {{ return " + " + ".join(
        f"x * {j}.5 / (x + {i}.0 + {j})" for j in range(400)) + "; }}\\n" for i in range(400))
    c_library("slow", body)
""")


def test_ctrl_c_during_a_compile_leaves_nothing_half_written(fresh_cache, tmp_path, c_compiler):
    """SIGINT while the C compiler runs: the process ends with KeyboardInterrupt, no library,
    no record and no build folder stay in the cache, no compiler keeps running, and the next
    build succeeds."""
    script = tmp_path / "slow.py"
    script.write_text(SLOW_SOURCE_SCRIPT)
    env = {**os.environ, cache.CACHE: str(fresh_cache)}
    run = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True, env=env,
                           preexec_fn=_default_sigint)
    deadline = time.time() + 120
    while not list(fresh_cache.glob("*/.building-*/slow.c")) and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)
    assert run.poll() is None, "the compile ended before it could be interrupted"
    run.send_signal(signal.SIGINT)
    _, err = run.communicate(timeout=60)
    assert run.returncode != 0 and "KeyboardInterrupt" in err
    folder = fresh_cache / cache.environment_key()
    assert _libraries(fresh_cache) == [] and not list(folder.glob("*.json"))
    assert not list(folder.glob(".building-*"))
    left = subprocess.run(["pgrep", "-f", str(fresh_cache)], capture_output=True, text=True)
    assert left.stdout.strip() == "", "a compiler outlived the interrupted build"
    assert _twice(c_library("twice", SOURCE)) == 3.0


def test_info_lists_and_clear_empties_the_cache(fresh_cache, c_compiler):
    from typer.testing import CliRunner

    from brachium.cli.main import app

    library = c_library("twice", SOURCE)
    (fresh_cache / "old_flat_layout.so").write_bytes(b"x" * 10)
    runner = CliRunner()
    shown = runner.invoke(app, ["cache", "info"])
    assert shown.exit_code == 0, shown.output
    assert cache.environment_key() in shown.output and library.name in shown.output
    assert "1 entry," in shown.output
    cleared = runner.invoke(app, ["cache", "clear"])
    assert cleared.exit_code == 0 and list(fresh_cache.iterdir()) == []
    assert not library.exists()


def test_a_build_past_two_seconds_says_what_and_when_done(capsys, monkeypatch):
    monkeypatch.delenv(progress.QUIET, raising=False)
    monkeypatch.setattr(progress, "ANNOUNCE_AFTER", 0.2)
    with progress.Build("a slow thing", estimate=12.0) as build:
        time.sleep(0.5)
        build.step(1, 2)
    with progress.Build("a quick thing"):
        pass
    err = capsys.readouterr().err
    assert "building a slow thing, about 12 s in all" in err
    assert "built a slow thing in" in err and "quick" not in err


def test_a_filled_cache_gives_geometry_without_building_an_expression(arm26, simd):
    """A new process finds arm26's compiled geometry from the model alone (no CasADi expression
    built), equal to the virtual machine's; a model differing only in a tendon slack length
    compiles nothing new. (The session's cache: other tests compile arm26 too.)"""
    import brachium.compile
    from brachium.analysis.geometry import raw_geometry
    from brachium.compile import compile_model

    model = arm26
    q = brachium.compile.sample_postures(model, 50, seed=3)
    vm = raw_geometry(compile_model(model, jit=False), q)
    compile_model(model, jit=True)
    folder = cache.cache_dir() / cache.environment_key()
    built = _libraries(folder)
    script = textwrap.dedent(f"""
        import dataclasses, json, numpy as np, brachium
        from brachium.analysis.geometry import raw_geometry
        from brachium.compile import _VM_FUNCTIONS, compile_model
        model = brachium.load_model({model.source!r})
        muscle = model.muscles[2]
        other = dataclasses.replace(model, muscles=(*model.muscles[:2], dataclasses.replace(
            muscle, tendon_slack_length=muscle.tendon_slack_length * 1.1), *model.muscles[3:]))
        q = np.array({q.tolist()!r})
        out = [raw_geometry(compile_model(m, jit=True), q) for m in (model, other)]
        print(json.dumps({{"built": len(_VM_FUNCTIONS),
                          "backend": compile_model(other, jit=True).backend,
                          "lengths": [o[0].tolist() for o in out],
                          "arms": [o[1].tolist() for o in out]}}))
    """)
    env = {**os.environ, cache.CACHE: str(cache.cache_dir()), "PYTHONPATH": str(REPO / "src")}
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["built"] == 0 and result["backend"] == "simd"
    for lengths, arms in zip(result["lengths"], result["arms"], strict=True):
        np.testing.assert_allclose(lengths, vm[0], rtol=0, atol=1e-12)
        np.testing.assert_allclose(arms, vm[1], rtol=0, atol=1e-12)
    assert _libraries(folder) == built


def test_the_geometry_key_follows_the_paths_not_the_force_parameters(arm26):
    """Models differing in a tendon slack length share their geometry (key and expressions);
    a moved path point or wrap surface gives another key."""
    import dataclasses

    from brachium.compile import vm_functions
    from brachium.native.geometry_batch import geometry_key

    def with_muscle(model, k, **changes):
        muscles = list(model.muscles)
        muscles[k] = dataclasses.replace(muscles[k], **changes)
        return dataclasses.replace(model, muscles=tuple(muscles))

    muscle = arm26.muscles[0]
    slack = with_muscle(arm26, 0, tendon_slack_length=muscle.tendon_slack_length * 1.05)
    assert geometry_key(slack, True) == geometry_key(arm26, True)
    assert vm_functions(slack) is vm_functions(arm26)
    point = muscle.path.points[0]
    moved_point = dataclasses.replace(point, location=(point.location[0] + 1e-4,
                                                        *point.location[1:]))
    moved = with_muscle(arm26, 0, path=dataclasses.replace(
        muscle.path, points=(moved_point, *muscle.path.points[1:])))
    wrap = arm26.wrap_objects[0]
    bigger = dataclasses.replace(arm26, wrap_objects=(
        dataclasses.replace(wrap, radius=wrap.radius * 1.1), *arm26.wrap_objects[1:]))
    keys = {geometry_key(m, True) for m in (arm26, moved, bigger)} | {geometry_key(arm26, False)}
    assert len(keys) == 4


def test_mobl_arms_with_other_tendon_slack_lengths_finds_the_same_compiled_geometry(reference):
    """MoBL-ARMS with every tendon slack length (and maximum isometric force) changed has the
    same keys for everything its geometry keeps in the cache: the compiled geometry's index,
    the straight paths and the repair candidates. So it compiles nothing new (what a key hit
    means is tested on arm26 above: the same libraries, no expression built)."""
    import dataclasses

    import brachium
    from brachium.compile import _subset_key
    from brachium.native.geometry_batch import geometry_key

    mobl = brachium.load_model(reference / "models" / "MOBL_ARMS_41.osim")
    other = dataclasses.replace(mobl, muscles=tuple(
        dataclasses.replace(m, tendon_slack_length=m.tendon_slack_length * 1.05,
                            max_isometric_force=m.max_isometric_force * 0.9)
        for m in mobl.muscles))
    assert other != mobl
    for prune in (True, False):
        assert geometry_key(other, prune) == geometry_key(mobl, prune)
    for m in range(len(mobl.muscles)):
        assert _subset_key(other, m, (0,), None) == _subset_key(mobl, m, (0,), None)
    moved = dataclasses.replace(mobl, wrap_objects=(
        dataclasses.replace(mobl.wrap_objects[0], translation=(0.0, 0.0, 0.01)),
        *mobl.wrap_objects[1:]))
    assert geometry_key(moved, True) != geometry_key(mobl, True)


def test_a_filled_cache_gives_the_forward_right_hand_side_without_building_it(arm26, arm26_bra,
                                                                              simd):
    """``simulate(jit=True)`` in a new process loads the compiled right-hand side recorded for
    this model (no ODE expression, no geometry expression built) and gives the same states.
    arm26 with BRA alone (over its cylinder): the whole model's right-hand side compiles for
    about 70 s here, this one in a fraction of that."""
    import brachium

    model = arm26_bra
    assert model.muscle_names == ["BRA"] == arm26.muscle_names[-1:]
    excitation = "lambda t: np.full(1, 0.5)"
    ours = brachium.simulate(model, eval(excitation, {"np": np}), t_end=0.2, jit=True)
    script = textwrap.dedent(f"""
        import dataclasses, json, numpy as np, brachium
        from brachium.compile import _VM_FUNCTIONS
        from brachium.motion.muscle_ode import muscle_driven_ode
        arm26 = brachium.load_model({arm26.source!r})
        model = dataclasses.replace(arm26, muscles=arm26.muscles[-1:])
        result = brachium.simulate(model, {excitation}, t_end=0.2, jit=True)
        print(json.dumps({{"odes": muscle_driven_ode.cache_info().currsize,
                          "geometry": len(_VM_FUNCTIONS), "backend": result.backend,
                          "states": result.states.to_numpy().tolist()}}))
    """)
    env = {**os.environ, cache.CACHE: str(cache.cache_dir()), "PYTHONPATH": str(REPO / "src")}
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["odes"] == 0 and result["geometry"] == 0
    assert result["backend"] == ours.backend == "compiled-loop"
    np.testing.assert_allclose(result["states"], ours.states.to_numpy(), rtol=0, atol=1e-12)


def test_warm_builds_a_models_geometry_and_the_index_that_finds_it(arm26, simd):
    from typer.testing import CliRunner

    from brachium.cli.main import app
    from brachium.native.geometry_batch import INDEX, geometry_key

    done = CliRunner().invoke(app, ["cache", "warm", arm26.source])
    assert done.exit_code == 0, done.output
    assert "arm26: muscle geometry ready (simd)" in done.output
    assert cache.read_record(INDEX, geometry_key(arm26, True))["kind"] == "staged"


def test_a_filled_cache_gives_the_strength_code_without_building_it(arm26, simd):
    """Rigid-tendon strengths (static optimization's) in a new process: the machine code is
    loaded from its record without building the curve expressions, with the same numbers."""
    from brachium.load_sharing.strength import rigid_tendon_strength

    lengths = np.array([[m.tendon_slack_length + m.optimal_fiber_length * f for m in
                         arm26.muscles] for f in (0.8, 1.0, 1.2)])
    speeds = np.full_like(lengths, 0.05)
    ours = rigid_tendon_strength(list(arm26.muscles), lengths, speeds, jit=True)
    script = textwrap.dedent(f"""
        import json, numpy as np, brachium
        from brachium.load_sharing.strength import _strength_function, rigid_tendon_strength
        model = brachium.load_model({arm26.source!r})
        out = rigid_tendon_strength(list(model.muscles), np.array({lengths.tolist()!r}),
                                    np.array({speeds.tolist()!r}), jit=True)
        print(json.dumps({{"built": _strength_function.cache_info().currsize,
                          "out": [o.tolist() for o in out]}}))
    """)
    env = {**os.environ, cache.CACHE: str(cache.cache_dir()), "PYTHONPATH": str(REPO / "src")}
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["built"] == 0
    for theirs, mine in zip(result["out"], ours, strict=True):
        np.testing.assert_allclose(theirs, mine, rtol=0, atol=1e-9)


def test_prune_removes_what_was_not_used_and_keeps_what_was(fresh_cache, c_compiler):
    """Entries not used for the given days go (library, record, lock), with index records and
    build folders a killed process left; an entry used since is kept, its use marked on its
    record; what was pruned is built again when needed."""
    from typer.testing import CliRunner

    from brachium.cli.main import app

    old, used = c_library("twice", SOURCE), c_library("thrice", SOURCE.replace("2 *", "3 *"))
    cache.write_record("some_index", "k", {"entry": old.stem})
    folder = old.parent
    (folder / ".building-left").mkdir()
    month_ago = time.time() - 40 * 24 * 3600
    for path in [*folder.glob("*.json"), folder / ".building-left"]:
        os.utime(path, (month_ago, month_ago))
    name, _, key = used.stem.rpartition("_")
    assert cache.find_entry(name, key) is not None        # a use marks the record
    assert used.with_suffix(".json").stat().st_mtime > month_ago + 24 * 3600
    listed = CliRunner().invoke(app, ["cache", "info"])
    assert "2 entries not used for 30 days" in listed.output, listed.output
    shown = CliRunner().invoke(app, ["cache", "prune", "--days", "30"])
    assert shown.exit_code == 0, shown.output
    assert "2 entries not used for 30 days" in shown.output
    assert not old.exists() and not old.with_suffix(".json").exists()
    assert not old.with_suffix(".lock").exists() and not (folder / ".building-left").exists()
    assert cache.read_record("some_index", "k") is None
    assert used.exists() and _twice(used) == 4.5
    assert _twice(c_library("twice", SOURCE)) == 3.0          # built again
