"""OpenSim 4.6 StaticOptimization from an AnalyzeTool setup, timed, in its own process (opensim
and the casadi wheel cannot share one).

The setup names its model and coordinates by bare file name, so SETUP and the FILES it names are
copied side by side into a scratch folder and the tool is built from the copy (which loads model
and coordinates; not timed). ``--physiology 0`` switches use_muscle_physiology off in the copy.
``tool.run()`` is timed REPEAT times with a fresh tool; prints the best wall time (s) on stdout
and copies the last run's activation and force tables into OUT (``so_activation.sto``,
``so_force.sto``). ``--lock NAME COORD...`` writes NAME into the scratch folder: the first of
FILES (a model) with those coordinates locked (MoBL-ARMS' thorax, whose mass matrix is singular).

    python bench/opensim_so_worker.py --setup SETUP.xml --files MODEL.osim IK.mot --out DIR
        [--physiology 1] [--repeat 3] [--lock LOCKED.osim r_x r_y ...]
"""

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

import opensim as osim

PHYSIOLOGY = "<use_muscle_physiology> {} </use_muscle_physiology>"


def prepare(setup: Path, files, physiology: bool, work: Path) -> Path:
    for name in files:
        shutil.copy(name, work)
    text = setup.read_text()
    if not physiology:
        text = text.replace(PHYSIOLOGY.format("true"), PHYSIOLOGY.format("false"))
    copy = work / setup.name
    copy.write_text(text)
    return copy


def lock(model_path: Path, names, target: Path) -> None:
    model = osim.Model(str(model_path))
    for name in names:
        model.getCoordinateSet().get(name).set_locked(True)
    model.printToXML(str(target))


def run_once(setup: Path, results: Path) -> float:
    tool = osim.AnalyzeTool(str(setup))
    tool.setResultsDir(str(results))
    began = time.perf_counter()
    if not tool.run():
        sys.exit("StaticOptimization failed")
    return time.perf_counter() - began


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--setup", required=True, type=Path)
    parser.add_argument("--files", nargs="+", required=True, type=Path)
    parser.add_argument("--physiology", type=int, default=1)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--out", required=True, type=Path)
    parser.add_argument("--lock", nargs="+", default=None)
    args = parser.parse_args(argv)
    osim.Logger.setLevelString("error")
    osim.Logger.removeFileSink()
    args.out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        setup = prepare(args.setup.resolve(), [f.resolve() for f in args.files],
                        bool(args.physiology), work)
        if args.lock:
            lock(args.files[0].resolve(), args.lock[1:], work / args.lock[0])
        best = float("inf")
        for k in range(args.repeat):
            results = work / f"results{k}"
            best = min(best, run_once(setup, results))
        for kind in ("activation", "force"):
            found = next(results.glob(f"*_StaticOptimization_{kind}.sto"))
            shutil.copy(found, args.out / f"so_{kind}.sto")
    print(best)
    print(f"best of {args.repeat}: {best:.4f} s", file=sys.stderr)


if __name__ == "__main__":
    main()
