"""OpenSim 4.6 half of bench/strength.py, in its own process (opensim and the casadi wheel
cannot share one): the arm26 flexor-group maximum isometric moment at shoulder 0 over the elbow
angles given (deg), flexors at activation 1 and extensors at OpenSim's 0.01 floor, fibres
equilibrated. Prints the wall time (s) and writes the moments (N m) to an .npy file.

    python bench/opensim_strength_worker.py MODEL.osim angles.npy out.npy
"""

import math
import sys
import time

import numpy as np
import opensim as osim

FLEXORS = ("BIClong", "BICshort", "BRA")


def main(model_path, angles_path, out_path):
    osim.Logger.setLevelString("error")
    model = osim.Model(model_path)
    state = model.initSystem()
    coords = model.getCoordinateSet()
    muscles = [model.getMuscles().get(i) for i in range(model.getMuscles().getSize())]
    elbow = coords.get("r_elbow_flex")
    angles = np.load(angles_path)
    out = np.zeros(len(angles))
    start = time.perf_counter()
    for n, angle in enumerate(angles):
        coords.get("r_shoulder_elev").setValue(state, 0.0, False)
        elbow.setValue(state, math.radians(float(angle)), False)
        for m in muscles:
            m.setActivation(state, 1.0 if m.getName() in FLEXORS else 0.01)
        model.equilibrateMuscles(state)
        model.realizeDynamics(state)
        out[n] = sum(m.getTendonForce(state) * m.computeMomentArm(state, elbow)
                     for m in muscles if m.getName() in FLEXORS)
    print(time.perf_counter() - start)
    np.save(out_path, out)


if __name__ == "__main__":
    main(*sys.argv[1:4])
