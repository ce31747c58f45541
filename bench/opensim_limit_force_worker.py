"""OpenSim 4.6 values of every CoordinateLimitForce of a model, run in its own process.

Reads values.npz with ``q`` and ``qdot`` (N, F): for force f, sample n sets its coordinate to
q[n, f] and speed to qdot[n, f] (other coordinates at their defaults, no assembly: the force
depends only on its own coordinate) and records ``calcLimitForce``. Writes out.npz with
``force`` (N, F) and ``names`` (F,).

    python bench/opensim_limit_force_worker.py MODEL.osim values.npz out.npz
"""

import sys

import numpy as np
import opensim as osim


def main(model_path, values_path, out_path):
    osim.Logger.setLevelString("error")
    model = osim.Model(model_path)
    state = model.initSystem()
    forces = [osim.CoordinateLimitForce.safeDownCast(model.getForceSet().get(i))
              for i in range(model.getForceSet().getSize())]
    forces = [f for f in forces if f is not None and f.get_appliesForce()]
    data = np.load(values_path)
    out = np.zeros(data["q"].shape)
    for j, force in enumerate(forces):
        coordinate = model.getCoordinateSet().get(force.get_coordinate())
        for n in range(len(out)):
            coordinate.setValue(state, float(data["q"][n, j]), False)
            coordinate.setSpeedValue(state, float(data["qdot"][n, j]))
            model.realizeVelocity(state)
            out[n, j] = force.calcLimitForce(state)
        coordinate.setValue(state, coordinate.getDefaultValue(), False)
        coordinate.setSpeedValue(state, 0.0)
    np.savez(out_path, force=out, names=np.array([f.getName() for f in forces]))


if __name__ == "__main__":
    main(*sys.argv[1:])
