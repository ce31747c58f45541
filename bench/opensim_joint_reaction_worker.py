"""OpenSim 4.6 joint reaction loads (JointReaction analysis), run in its own process (opensim and
the casadi wheel cannot share one).

Runs an AnalyzeTool on MODEL with the coordinates of MOTION (padded, low-pass filtered at
--lowpass Hz and resampled, speeds from a quintic GCV spline: lowpass_cutoff_frequency_for_
coordinates) and a JointReaction analysis on the child bodies, expressed in ground, with every
actuator's force overridden by FORCES (StaticOptimization's ``_force.sto``; the value is the whole
force, the muscles' own passive force is not added). Accelerations are not the spline's: OpenSim
realizes forward dynamics under those forces and gravity. A file lacking any of the model's
actuators is refused (OpenSim would silently use the default states for all of them). Writes the
ReactionLoads table as a CSV: ``time`` then OpenSim's labels ``<joint>_on_<body>_in_ground_``
``fx fy fz mx my mz px py pz``. Prints the wall time (s) of the analysis run to stderr.

    python bench/opensim_joint_reaction_worker.py --model MODEL.osim --motion IK.mot
        --forces SO_force.sto [--joints NAME ...] [--lowpass 6] [--start T] [--end T]
        --out out.csv
"""

import argparse
import sys
import tempfile
import time
from pathlib import Path

import opensim as osim
from opensim_model import write_rows_atomic


def joint_reaction(forces, joints):
    analysis = osim.JointReaction()
    analysis.setName("JointReaction")
    analysis.setForcesFileName(str(forces))
    names = osim.ArrayStr()
    for name in joints:
        names.append(name)
    analysis.setJointNames(names)
    on_body = osim.ArrayStr()
    on_body.append("child")
    analysis.setOnBody(on_body)
    in_frame = osim.ArrayStr()
    in_frame.append("ground")
    analysis.setInFrame(in_frame)
    return analysis


def check_forces(model, forces):
    table = osim.Storage(str(forces))
    labels = table.getColumnLabels()      # a reference into table: keep table alive
    columns = {labels.get(k) for k in range(labels.getSize())}
    actuators = model.getActuators()
    missing = [actuators.get(k).getName() for k in range(actuators.getSize())
               if actuators.get(k).getName() not in columns]
    if missing:
        sys.exit(f"{forces}: no column for actuator(s) {', '.join(missing)}")


def analyze(model_path, motion, forces, joints, lowpass, start, end, work):
    """Runs the tool; returns (path of the ReactionLoads .sto, wall time of ``run`` in s)."""
    model = osim.Model(str(model_path))
    check_forces(model, forces)
    model.addAnalysis(joint_reaction(forces, joints))
    tool = osim.AnalyzeTool()
    tool.setName("jr")
    tool.setModel(model)
    tool.setLoadModelAndInput(True)     # build the states from the coordinates file
    tool.setCoordinatesFileName(str(motion))
    tool.setLowpassCutoffFrequency(float(lowpass))
    motion_table = osim.Storage(str(motion))
    tool.setInitialTime(motion_table.getFirstTime() if start is None else start)
    tool.setFinalTime(motion_table.getLastTime() if end is None else end)
    tool.setOutputPrecision(17)
    tool.setResultsDir(str(work))
    began = time.perf_counter()
    tool.run()
    elapsed = time.perf_counter() - began
    return Path(work) / "jr_JointReaction_ReactionLoads.sto", elapsed


def write_csv(sto_path, out_path):
    table = osim.TimeSeriesTable(str(sto_path))
    labels = list(table.getColumnLabels())
    data = table.getMatrix().to_numpy()
    times = list(table.getIndependentColumn())
    write_rows_atomic(out_path, ["time", *labels],
                      ([t, *row] for t, row in zip(times, data, strict=True)))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--model", required=True)
    parser.add_argument("--motion", required=True, help="coordinates .mot (e.g. IK output)")
    parser.add_argument("--forces", required=True, help="actuator forces .sto (StaticOptimization)")
    parser.add_argument("--joints", nargs="+", default=["ALL"])
    parser.add_argument("--lowpass", type=float, default=6.0, help="coordinate cutoff (Hz)")
    parser.add_argument("--start", type=float, default=None)
    parser.add_argument("--end", type=float, default=None)
    parser.add_argument("--out", required=True)
    args = parser.parse_args(argv)
    osim.Logger.setLevelString("error")
    osim.Logger.removeFileSink()        # the tool would write opensim.log into the cwd
    with tempfile.TemporaryDirectory() as work:
        sto, elapsed = analyze(Path(args.model).resolve(), Path(args.motion).resolve(),
                               Path(args.forces).resolve(), args.joints, args.lowpass,
                               args.start, args.end, work)
        write_csv(sto, args.out)
    print(elapsed, file=sys.stderr)


if __name__ == "__main__":
    main()
