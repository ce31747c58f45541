"""Shared set-up of the OpenSim workers (run in their own processes, see their docstrings)."""

import csv
import os
import tempfile
from pathlib import Path

import opensim as osim


def open_model(model_path, log: str = "error"):
    """(model, initial state, all coordinates, all muscles): assembly accuracy 1e-12, so coupled
    coordinates follow their independents closely enough for finite differences."""
    osim.Logger.setLevelString(log)
    model = osim.Model(str(model_path))
    model.set_assembly_accuracy(1e-12)
    state = model.initSystem()
    coord_set = model.getCoordinateSet()
    coordinates = [coord_set.get(i) for i in range(coord_set.getSize())]
    muscles = [model.getMuscles().get(i) for i in range(model.getMuscles().getSize())]
    return model, state, coordinates, muscles


def segment_lengths(wraps, starts, ends, method: str | None = None) -> list[float]:
    """OpenSim's length of each segment start -> end (ground points, m) as a path actuator whose
    path has the given wrap objects (added to ground, in this order; ``method``: the first wrap's
    PathWrap method)."""
    model = osim.Model()
    ground = model.updGround()
    for wrap in wraps:
        ground.addWrapObject(wrap)
    actuators = []
    for k, (start, end) in enumerate(zip(starts, ends, strict=True)):
        actuator = osim.PathActuator()
        actuator.setName(f"segment{k}")
        actuator.addNewPathPoint("p1", ground, osim.Vec3(*start))
        actuator.addNewPathPoint("p2", ground, osim.Vec3(*end))
        model.addForce(actuator)
        path = actuator.updGeometryPath()
        for wrap in wraps:
            path.addPathWrap(wrap)
        if method is not None:
            path.updWrapSet().get(0).setMethod(getattr(osim.PathWrap, method))
        actuators.append(actuator)
    state = model.initSystem()
    model.realizePosition(state)
    return [a.getGeometryPath().getLength(state) for a in actuators]


def write_rows_atomic(path, header, rows) -> None:
    """A CSV of ``header`` and ``rows`` (numbers written with repr), via a temporary file beside
    ``path`` and a rename."""
    path = Path(path)
    handle, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    try:
        with os.fdopen(handle, "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(header)
            writer.writerows([repr(float(v)) for v in row] for row in rows)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise
