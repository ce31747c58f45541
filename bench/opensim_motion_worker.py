"""OpenSim 4.6 timings for the arm26 tutorial pipeline, run in its own process.

Times OpenSim's InverseKinematicsTool on the markers, InverseDynamicsTool (6 Hz low-pass) on the
IK result, and a 1 s forward simulation (Manager, accuracy 1e-6) from the tutorial's
Physiological static-optimization controls; prints three wall times in seconds (each includes its
model load, as OpenSim's tools load their own).

    python bench/opensim_motion_worker.py MODEL.osim MARKERS.trc CONTROLS.sto WORKDIR
"""

import json
import sys
import time
from pathlib import Path

import opensim as osim
from opensim_forward_worker import main as forward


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


def main(model_path, markers, controls, work):
    osim.Logger.setLevelString("error")
    osim.Logger.removeFileSink()        # the tools would write opensim.log into the cwd
    work = Path(work)
    start = time.perf_counter()
    inverse_kinematics(model_path, markers, work / "ik.mot")
    ik = time.perf_counter() - start
    start = time.perf_counter()
    inverse_dynamics(model_path, work / "ik.mot", work)
    id_ = time.perf_counter() - start
    model = osim.Model(model_path)
    state = model.initSystem()
    model.equilibrateMuscles(state)
    names = [model.getMuscles().get(k).getName() for k in range(model.getMuscles().getSize())]
    initial = {"coordinates": {}, "speeds": {},
               "activation": {n: 0.01 for n in names},
               "fiber_length": {n: model.getMuscles().get(n).getFiberLength(state)
                                for n in names}}
    for k in range(model.getCoordinateSet().getSize()):
        c = model.getCoordinateSet().get(k)
        initial["coordinates"][c.getName()] = c.getValue(state)
        initial["speeds"][c.getName()] = 0.0
    (work / "initial.json").write_text(json.dumps(initial))
    start = time.perf_counter()
    forward(model_path, str(controls), str(work / "initial.json"), "0", "1", "0.01",
            str(work / "forward.npz"), "--accuracy=1e-6")
    fd = time.perf_counter() - start
    print(ik, id_, fd)


if __name__ == "__main__":
    main(*sys.argv[1:])
