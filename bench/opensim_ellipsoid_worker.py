"""OpenSim 4.6 oracle for single-segment ellipsoid wrapping, run in its own process.

For each case (ellipsoid semi-axes, quadrant, method) and each of its segments, a path actuator
with two ground points and that one ellipsoid (in ground at the origin) gives OpenSim's length.

    python bench/opensim_ellipsoid_worker.py cases.npz out.npy

cases.npz holds ``dimensions`` (K, 3), ``quadrant`` (K,), ``method`` (K,), ``p1`` and ``p2``
(K, N, 3), in m; out.npy gets the lengths (K, N).
"""

import sys

import numpy as np
import opensim as osim


def case_lengths(dimensions, quadrant, method, starts, ends) -> list[float]:
    model = osim.Model()
    ground = model.updGround()
    ellipsoid = osim.WrapEllipsoid()
    ellipsoid.setName("ellipsoid")
    ellipsoid.set_dimensions(osim.Vec3(*dimensions))
    ellipsoid.set_quadrant(str(quadrant))
    ground.addWrapObject(ellipsoid)
    actuators = []
    for k, (start, end) in enumerate(zip(starts, ends, strict=True)):
        actuator = osim.PathActuator()
        actuator.setName(f"segment{k}")
        actuator.addNewPathPoint("p1", ground, osim.Vec3(*start))
        actuator.addNewPathPoint("p2", ground, osim.Vec3(*end))
        model.addForce(actuator)
        actuator.updGeometryPath().addPathWrap(ellipsoid)
        actuator.updGeometryPath().updWrapSet().get(0).setMethod(
            getattr(osim.PathWrap, str(method)))
        actuators.append(actuator)
    state = model.initSystem()
    model.realizePosition(state)
    return [a.getGeometryPath().getLength(state) for a in actuators]


def main(cases_path, out_path):
    osim.Logger.setLevelString("error")
    cases = np.load(cases_path)
    out = [case_lengths(*row) for row in zip(cases["dimensions"], cases["quadrant"],
                                             cases["method"], cases["p1"], cases["p2"],
                                             strict=True)]
    np.save(out_path, np.array(out))


if __name__ == "__main__":
    main(*sys.argv[1:])
