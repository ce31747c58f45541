"""Benchmark: the first call, as a user meets it. Each run is a fresh Python process timed from
outside (interpreter start, imports, model load, building and compiling, the work, exit), for
brachium and for OpenSim 4.6 in the same run, with the ratios.

Run:  python bench/cold_start.py [--reference ../shared/reference] [--cases a,b] [--mobl-empty]

Cases (the work is the same on both sides):

* ``mobl-geometry``: MoBL-ARMS, 1,000 random postures of the 7 independent coordinates, all 50
  muscle-tendon lengths and the moment arms about the 7 (OpenSim: set, assemble, ``getLength``,
  ``computeMomentArm``).
* ``arm26-geometry``: arm26, 1,000 random postures, 6 lengths and the moment arms about both
  coordinates.
* ``mobl-so``: MoBL-ARMS static optimization along the reference's 1 s arm elevation (101
  frames, thorax locked, 1 N·m reserves on the 7 free coordinates; OpenSim's
  StaticOptimization tool on the same setup, the model loaded inside the timed process).
* ``arm26-forward``: arm26, 1 s at excitation 0.5 from the default pose (fibres equilibrated by
  each tool; OpenSim's Manager at its default accuracy).
* ``demo``: ``brachium demo`` (no OpenSim counterpart; the README promises <= 20 s).

brachium runs three ways: ``default, empty cache`` (no options, a new and empty
``BRACHIUM_CACHE``: the virtual machine, nothing compiled), ``jit, empty cache`` (``jit=True``:
the compile; for MoBL-ARMS only with ``--mobl-empty``, about 20 minutes here) and ``default,
filled cache`` (no options again: the default takes the compiled code from the cache).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

from results import publish, seconds, times

REPO = Path(__file__).resolve().parents[1]
INDEPENDENT = ("elv_angle", "shoulder_elv", "shoulder_rot", "elbow_flexion", "pro_sup",
               "deviation", "flexion")
THORAX = ("r_x", "r_y", "r_z", "t_x", "t_y", "t_z")
POSTURES = 1000

CASE_WORK = {
    "mobl-geometry": "MoBL-ARMS, 1,000 random postures of the 7 independent coordinates, 50 "
                     "lengths + moment arms about the 7",
    "arm26-geometry": "arm26, 1,000 random postures, 6 lengths + moment arms about both",
    "mobl-so": "MoBL-ARMS static optimization, 101 frames, 7 reserves",
    "arm26-forward": "arm26, 1 s at excitation 0.5",
    "demo": "`brachium demo`",
}

BRACHIUM = {
    "geometry": """
        import numpy as np, warnings, brachium
        warnings.simplefilter("ignore")
        model = brachium.load_model(MODEL)
        names = NAMES or [c.name for c in model.coordinates if not c.locked]
        lo = np.array([model.coordinate(n).range[0] for n in names])
        hi = np.array([model.coordinate(n).range[1] for n in names])
        q = np.tile([c.default_value for c in model.coordinates], (N, 1))
        q[:, [model.coordinate_index(n) for n in names]] = lo + (hi - lo) * np.random.default_rng(
            1).random((N, len(names)))
        lengths, arms = brachium.lengths_and_moment_arms(model, q, **OPTIONS)
        assert np.isfinite(lengths).all()
    """,
    "so": """
        import warnings, brachium
        from brachium.io.storage import read_storage
        warnings.simplefilter("ignore")
        model = brachium.load_model(MODEL).with_locked(THORAX)
        motion = read_storage(MOTION)
        result = brachium.static_optimization(model, motion, cost="activation",
                                              reserves=dict.fromkeys(NAMES, 1.0), **OPTIONS)
        assert result.success, result.message
    """,
    "forward": """
        import numpy as np, warnings, brachium
        warnings.simplefilter("ignore")
        model = brachium.load_model(MODEL)
        result = brachium.simulate(model, lambda t: np.full(len(model.muscles), 0.5), t_end=1.0,
                                   **OPTIONS)
        assert result.success, result.message
    """,
}

OPENSIM = {
    "geometry": """
        import sys, numpy as np, opensim as osim
        sys.path.insert(0, BENCH)
        from opensim_mobl_worker import run
        osim.Logger.setLevelString("error")
        model = osim.Model(MODEL)
        state = model.initSystem()
        coords = model.getCoordinateSet()
        names = NAMES or [coords.get(i).getName() for i in range(coords.getSize())
                          if not coords.get(i).get_locked()]
        chosen = [coords.get(n) for n in names]
        lo = np.array([c.getRangeMin() for c in chosen])
        hi = np.array([c.getRangeMax() for c in chosen])
        picks = lo + (hi - lo) * np.random.default_rng(1).random((N, len(names)))
        muscles = [model.getMuscles().get(i) for i in range(model.getMuscles().getSize())]
        run(model, state, chosen, muscles, picks, chosen)
    """,
    "so": """
        import shutil, tempfile, opensim as osim
        from pathlib import Path
        osim.Logger.setLevelString("error")
        work = Path(tempfile.mkdtemp())
        for name in FILES:
            shutil.copy(name, work)
        model = osim.Model(str(work / Path(FILES[0]).name))
        for name in THORAX:
            model.updCoordinateSet().get(name).set_locked(True)
        model.printToXML(str(work / "MOBL_ARMS_41_thorax_locked.osim"))
        tool = osim.AnalyzeTool(str(work / Path(SETUP).name))
        tool.run()
    """,
    "forward": """
        import opensim as osim
        osim.Logger.setLevelString("error")
        model = osim.Model(MODEL)
        controller = osim.PrescribedController()
        muscles = model.getMuscles()
        for i in range(muscles.getSize()):
            controller.addActuator(muscles.get(i))
            controller.prescribeControlForActuator(muscles.get(i).getName(), osim.Constant(0.5))
        model.addController(controller)
        state = model.initSystem()
        for i in range(muscles.getSize()):
            muscles.get(i).setActivation(state, 0.5)
        model.equilibrateMuscles(state)
        manager = osim.Manager(model)
        manager.initialize(state)
        manager.integrate(1.0)
    """,
}


def _script(template: str, values: dict) -> str:
    values = {"BENCH": str(Path(__file__).resolve().parent), **values}
    header = "".join(f"{name} = {value!r}\n" for name, value in values.items())
    return header + textwrap.dedent(template)


def run_fresh(script: str, cache: Path | None = None, timeout: float = 3600) -> float:
    """Wall time (s) of ``python -c script`` in a new process (with ``cache`` as its
    BRACHIUM_CACHE); exits the bench if it fails."""
    env = {**os.environ, "BRACHIUM_QUIET": "1"}
    env.pop("BRACHIUM_JIT", None)                     # the default as users get it
    if cache is not None:
        env["BRACHIUM_CACHE"] = str(cache)
    started = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env,
                          timeout=timeout)
    wall = time.perf_counter() - started
    if done.returncode != 0:
        sys.exit(f"a timed run failed:\n{script}\n{done.stderr[-2000:]}")
    return wall


def opensim_available() -> bool:
    return subprocess.run([sys.executable, "-c", "import opensim"], capture_output=True
                          ).returncode == 0


def case_values(name: str, ref: Path) -> tuple[str, dict]:
    models = ref / "models"
    so = ref / "opensim" / "mobl_so"
    return {
        "mobl-geometry": ("geometry", {"MODEL": str(models / "MOBL_ARMS_41.osim"),
                                       "NAMES": list(INDEPENDENT), "N": POSTURES}),
        "arm26-geometry": ("geometry", {"MODEL": str(models / "arm26.osim"), "NAMES": [],
                                        "N": POSTURES}),
        "mobl-so": ("so", {"MODEL": str(models / "MOBL_ARMS_41.osim"), "THORAX": list(THORAX),
                           "MOTION": str(so / "mobl_synthetic_motion.mot"),
                           "NAMES": list(INDEPENDENT),
                           "SETUP": str(so / "mobl_Setup_SO_locked_reserves7.xml"),
                           "FILES": [str(models / "MOBL_ARMS_41.osim"),
                                     str(so / "mobl_synthetic_motion.mot"),
                                     str(so / "mobl_reserves7.xml"),
                                     str(so / "mobl_Setup_SO_locked_reserves7.xml")]}),
        "arm26-forward": ("forward", {"MODEL": str(models / "arm26.osim")}),
    }[name]


def bench_case(name: str, ref: Path, with_opensim: bool, mobl_empty: bool) -> list[tuple]:
    kind, values = case_values(name, ref)
    rows = []
    theirs = run_fresh(_script(OPENSIM[kind], values)) if with_opensim else None
    rows.append((name, "OpenSim 4.6", theirs))
    default = _script(BRACHIUM[kind], {**values, "OPTIONS": {}})
    jit = _script(BRACHIUM[kind], {**values, "OPTIONS": {"jit": True}})
    with tempfile.TemporaryDirectory() as empty:
        rows.append((name, "brachium default, empty cache", run_fresh(default, Path(empty))))
        if mobl_empty or not name.startswith("mobl"):
            rows.append((name, "brachium jit, empty cache", run_fresh(jit, Path(empty))))
            rows.append((name, "brachium default, filled cache", run_fresh(default, Path(empty))))
    if name.startswith("mobl") and not mobl_empty:     # the user's cache, filled beforehand
        run_fresh(jit)
        rows.append((name, "brachium default, filled cache", run_fresh(default)))
    return [(case, who, wall, theirs / wall if theirs and wall and who != "OpenSim 4.6" else None)
            for case, who, wall in rows]


def bench_demo() -> list[tuple]:
    with tempfile.TemporaryDirectory() as tmp:
        script = ("import sys; from brachium.cli.main import app; "
                  f"sys.argv = ['brachium', 'demo', '-o', {str(Path(tmp) / 'demo')!r}]; app()")
        try:
            wall = run_fresh(script, Path(tmp) / "cache")
        except SystemExit as stop:
            if stop.code not in (0, None):
                raise
            wall = None
    return [("demo", "brachium demo, empty cache", wall, None)]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reference", type=Path, default=REPO.parent / "shared" / "reference")
    parser.add_argument("--cases", default="arm26-geometry,arm26-forward,mobl-geometry,mobl-so,"
                                           "demo")
    parser.add_argument("--mobl-empty", action="store_true",
                        help="also MoBL-ARMS with jit=True from an empty cache (~20 min)")
    args = parser.parse_args()
    with_opensim = opensim_available()
    if not with_opensim:
        print("opensim is not installed: brachium's times only")
    print(f"fresh process per run, {os.cpu_count()} CPUs; wall time from process start to exit")
    table = []
    for name in args.cases.split(","):
        rows = bench_demo() if name == "demo" else bench_case(name, args.reference, with_opensim,
                                                              args.mobl_empty)
        for case, who, wall, ratio in rows:
            shown = f"{wall:9.2f}s" if wall is not None else f"{'-':>10s}"
            print(f"{case:16s}{who:30s}{shown}{f'{ratio:17.1f}x' if ratio else '':>18s}",
                  flush=True)
            table.append([case, who, seconds(wall), times(ratio) if ratio else ""])
    publish("cold_start", "First calls: a fresh process per run, from its start to its exit "
            "(imports, model load, build, compile, the work)",
            ["case", "run", "wall", "OpenSim / brachium"], table,
            notes=["cases: " + "; ".join(f"`{c}`: {CASE_WORK[c]}" for c in args.cases.split(",")
                                         if c in CASE_WORK),
                   "default, empty cache: no options, a new cache folder (the virtual machine); "
                   "jit, empty cache: `jit=True`, the compile; default, filled cache: no options "
                   "again, the compiled code from the cache"])


if __name__ == "__main__":
    main()
