"""OpenSim 4.6 oracle for muscle-driven forward simulation, run in its own process.

Drives every muscle of MODEL with the excitations in CONTROLS.sto (piecewise linear between
samples, as a PrescribedController), starting from the coordinates, speeds, activations and
fibre lengths given in INITIAL.json, integrates with OpenSim's Manager (RungeKuttaMerson,
accuracy 1e-8) from t0 to t1 and records the states every STEP seconds.

    python bench/opensim_forward_worker.py MODEL.osim CONTROLS.sto INITIAL.json t0 t1 STEP out.npz
        [--without-ellipsoids] [--accuracy=1e-8] [--repeats=1] [--equilibrate]
        [--reserve=NAME:COORDINATE:OPTIMAL_FORCE ...]

``--without-ellipsoids`` removes the ellipsoid wraps from every path first (OpenSim's applied
path forces are not -dL/dq where an ellipsoid wrap is active). ``--equilibrate`` replaces the
given fibre lengths by OpenSim's own equilibrium (``Model.equilibrateMuscles``), inside the timed
part of each run. ``--reserve`` adds an unbounded CoordinateActuator driven by the CONTROLS column
of that name.

out.npz holds ``time`` (K,), ``states`` (K, S) and ``names`` (S,) in OpenSim's state-variable
names (e.g. ``/jointset/r_elbow/r_elbow_flex/value``), and ``wall`` (s; with ``--repeats``, the
median over that many runs from the same state).
"""

import json
import sys
import time

import numpy as np
import opensim as osim


def main(model_path, controls_path, initial_path, t0, t1, step, out_path, *flags):
    t0, t1, step = float(t0), float(t1), float(step)
    osim.Logger.setLevelString("error")
    model = osim.Model(model_path)
    if "--without-ellipsoids" in flags:
        remove_ellipsoid_wraps(model)
    table = osim.TimeSeriesTable(controls_path)
    times = np.array(table.getIndependentColumn())
    controller = osim.PrescribedController()
    muscles = model.getMuscles()
    for k in range(muscles.getSize()):
        name = muscles.get(k).getName()
        values = table.getDependentColumn(name).to_numpy()
        function = osim.PiecewiseLinearFunction()
        for t, v in zip(times, values, strict=True):
            function.addPoint(float(t), float(v))
        controller.addActuator(muscles.get(k))
        controller.prescribeControlForActuator(name, function)
    for flag in flags:
        if flag.startswith("--reserve="):
            name, coordinate, force = flag.split("=", 1)[1].split(":")
            actuator = osim.CoordinateActuator(coordinate)
            actuator.setName(name)
            actuator.setOptimalForce(float(force))
            actuator.setMinControl(-1e9)
            actuator.setMaxControl(1e9)
            model.addForce(actuator)
            function = osim.PiecewiseLinearFunction()
            for t, v in zip(times, table.getDependentColumn(name).to_numpy(), strict=True):
                function.addPoint(float(t), float(v))
            controller.addActuator(actuator)
            controller.prescribeControlForActuator(name, function)
    model.addController(controller)
    state = model.initSystem()
    muscles = model.getMuscles()
    initial = json.load(open(initial_path))
    for name, value in initial["coordinates"].items():
        coordinate = model.getCoordinateSet().get(name)
        coordinate.setValue(state, value, False)
        coordinate.setSpeedValue(state, initial["speeds"][name])
    for k in range(muscles.getSize()):
        name = muscles.get(k).getName()
        for variable in ("activation", "fiber_length"):
            model.setStateVariableValue(state, f"/forceset/{name}/{variable}",
                                        initial[variable][name])
    state.setTime(t0)
    accuracy = [float(f.split("=", 1)[1]) for f in flags if f.startswith("--accuracy=")]
    repeats = [int(f.split("=", 1)[1]) for f in flags if f.startswith("--repeats=")]
    names = list(model.getStateVariableNames().to_numpy()) if hasattr(
        model.getStateVariableNames(), "to_numpy") else [
        model.getStateVariableNames().get(i) for i in range(model.getNumStateVariables())]
    walls = []
    for _ in range(repeats[0] if repeats else 1):
        wall, stamps, rows = integrate(model, osim.State(state), accuracy[0] if accuracy else 1e-8,
                                       names, t0, t1, step, "--equilibrate" in flags)
        walls.append(wall)
    np.savez(out_path, time=np.array(stamps), states=np.array(rows), names=np.array(names),
             wall=float(np.median(walls)))


def integrate(model, state, accuracy, names, t0, t1, step, equilibrate=False):
    """(wall time in s, times, state rows) of one Manager run from ``state`` (``equilibrate``:
    from OpenSim's fibre equilibrium at its coordinates and activations)."""
    equilibrium = 0.0
    if equilibrate:
        start = time.perf_counter()
        model.equilibrateMuscles(state)
        equilibrium = time.perf_counter() - start
    manager = osim.Manager(model)
    manager.setIntegratorAccuracy(accuracy)
    manager.initialize(state)
    rows, stamps = [], []
    start = time.perf_counter()
    for t in np.arange(t0, t1 + step / 2, step):
        if t > t0:
            state = manager.integrate(float(t))
        rows.append([model.getStateVariableValue(state, n) for n in names])
        stamps.append(state.getTime())
    return equilibrium + time.perf_counter() - start, stamps, rows


def remove_ellipsoid_wraps(model):
    """Deactivate every ellipsoid wrap object (paths then skip them)."""
    for k in range(model.getBodySet().getSize()):
        wraps = model.getBodySet().get(k).upd_WrapObjectSet()
        for j in range(wraps.getSize()):
            if osim.WrapEllipsoid.safeDownCast(wraps.get(j)) is not None:
                wraps.get(j).set_active(False)


if __name__ == "__main__":
    main(*sys.argv[1:])
