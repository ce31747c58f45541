"""OpenSim 4.6 timings for the arm26 tutorial pipeline, run in its own process.

Times OpenSim's InverseKinematicsTool on the markers and InverseDynamicsTool (6 Hz low-pass) on
the IK result, REPEATS times (default 1); prints the two median wall times in seconds (each
includes its model load, as OpenSim's tools load their own).

    python bench/opensim_motion_worker.py MODEL.osim MARKERS.trc WORKDIR [REPEATS]
"""

import statistics
import sys
import time
from pathlib import Path

import opensim as osim


def inverse_kinematics(model_path, markers, out):
    model = osim.Model(model_path)
    tool = osim.InverseKinematicsTool()
    tool.setModel(model)
    tasks = tool.getIKTaskSet()
    for k in range(model.getMarkerSet().getSize()):
        task = osim.IKMarkerTask()
        task.setName(model.getMarkerSet().get(k).getName())
        task.setWeight(1.0)
        tasks.cloneAndAppend(task)
    tool.setMarkerDataFileName(str(markers))
    tool.setStartTime(0.0)
    tool.setEndTime(1.0)
    tool.setOutputMotionFileName(str(out))
    tool.set_report_errors(False)
    tool.run()


def inverse_dynamics(model_path, motion, work):
    model = osim.Model(model_path)
    tool = osim.InverseDynamicsTool()
    tool.setModel(model)
    tool.setCoordinatesFileName(str(motion))
    tool.setLowpassCutoffFrequency(6.0)
    tool.setStartTime(0.0)
    tool.setEndTime(1.0)
    excluded = osim.ArrayStr()
    excluded.append("Muscles")
    tool.setExcludedForces(excluded)
    tool.setResultsDir(str(work))
    tool.setOutputGenForceFileName("id.sto")
    tool.run()


def main(model_path, markers, work, repeats="1"):
    osim.Logger.setLevelString("error")
    osim.Logger.removeFileSink()        # the tools would write opensim.log into the cwd
    work = Path(work)
    times = []
    for _ in range(int(repeats)):
        start = time.perf_counter()
        inverse_kinematics(model_path, markers, work / "ik.mot")
        ik = time.perf_counter() - start
        start = time.perf_counter()
        inverse_dynamics(model_path, work / "ik.mot", work)
        times.append((ik, time.perf_counter() - start))
    ik, id_ = (statistics.median(column) for column in zip(*times, strict=True))
    print(ik, id_)


if __name__ == "__main__":
    main(*sys.argv[1:])
