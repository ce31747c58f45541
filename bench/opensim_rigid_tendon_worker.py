"""OpenSim 4.6 oracle for a rigid-tendon muscle, run in its own process.

For muscle NAME of MODEL (``ignore_tendon_compliance`` true), at K random states (independent
coordinates uniform in their ranges, speeds uniform in +-SPEED rad/s, activation uniform in
[0, 1]) records the muscle-tendon length (m), lengthening speed (m/s), activation and tendon
force (N) after realizing dynamics.

    python bench/opensim_rigid_tendon_worker.py MODEL.osim NAME K SPEED out.npz
"""

import sys

import numpy as np
import opensim as osim


def main(model_path, name, count, speed, out_path):
    osim.Logger.setLevelString("error")
    model = osim.Model(model_path)
    state = model.initSystem()
    muscle = model.getMuscles().get(name)
    coordinates = [c for c in model.getCoordinateSet()
                   if not c.getLocked(state) and not c.isDependent(state)]
    rng = np.random.default_rng(3)
    rows = []
    for _ in range(int(count)):
        for c in coordinates:
            c.setValue(state, rng.uniform(c.getRangeMin(), c.getRangeMax()), False)
            c.setSpeedValue(state, rng.uniform(-float(speed), float(speed)))
        model.assemble(state)
        activation = rng.uniform(0.0, 1.0)
        muscle.setActivation(state, activation)
        model.realizeDynamics(state)
        rows.append((muscle.getLength(state), muscle.getLengtheningSpeed(state), activation,
                     muscle.getTendonForce(state)))
    np.savez(out_path, rows=np.array(rows))


if __name__ == "__main__":
    main(*sys.argv[1:])
