"""OpenSim 4.6's isometric muscle equilibrium at given postures, in its own process (opensim and
the casadi wheel cannot share one).

Reads postures (N, C) in the model's coordinate order from an .npy file, sets them (assembling
coupled coordinates at accuracy 1e-12), zeroes every speed, sets each muscle's activation,
equilibrates each muscle (``Muscle::computeEquilibrium``, what ``equilibrateMuscles`` does for
every muscle; one that throws gets NaN) and writes an .npz with, per posture and muscle (N, M):
``length`` (muscle-tendon length, m), ``tendon_force`` (N), ``fiber_length`` (m) and the muscle
``names``. Prints the wall time (s).

The tendon force of a Millard muscle with an elastic tendon is the one its equilibrium solve
returns: its own tendon curve at the equilibrium tendon length, x max isometric force. (Its
getTendonForce would need the dynamics stage, whose fibre-velocity solve OpenSim cannot always
finish at a fibre held at its lower bound, and then no muscle's force can be read.) Those
muscles are therefore taken out of the force calculation, and the others (rigid tendons,
Schutte) report getTendonForce.

    python bench/opensim_muscle_worker.py MODEL.osim postures.npy out.npz [--activation A]
"""

import sys
import time

import numpy as np
import opensim as osim
from opensim_model import open_model


def main(model_path, postures_path, out_path, *flags):
    activation = float(flags[flags.index("--activation") + 1]) if "--activation" in flags else 1.0
    model, state, coords, muscles = open_model(model_path, log="off")
    coupled = model.getConstraintSet().getSize() > 0
    millard = [osim.Millard2012EquilibriumMuscle.safeDownCast(m) for m in muscles]
    elastic = [m is not None and not m.get_ignore_tendon_compliance() for m in millard]
    for m, own_solve in zip(muscles, elastic, strict=True):
        if own_solve:
            m.setAppliesForce(state, False)
    q = np.load(postures_path)
    shape = (len(q), len(muscles))
    out = {key: np.full(shape, np.nan) for key in ("length", "tendon_force", "fiber_length")}
    start = time.perf_counter()
    for n, posture in enumerate(q):
        for c, value in zip(coords, posture, strict=True):
            c.setValue(state, float(value), False)
        if coupled:
            model.assemble(state)
        state.updU().setToZero()
        for m in muscles:
            m.setActivation(state, activation)
        model.realizeVelocity(state)
        ok = []
        for m in muscles:
            try:
                m.computeEquilibrium(state)
                ok.append(True)
            except RuntimeError:
                ok.append(False)
        model.realizeDynamics(state)
        for j, m in enumerate(muscles):
            out["length"][n, j] = m.getLength(state)
            if not ok[j]:
                continue
            out["fiber_length"][n, j] = m.getFiberLength(state)
            if elastic[j]:
                stretch = m.getTendonLength(state) / m.getTendonSlackLength()
                force = millard[j].get_TendonForceLengthCurve().calcValue(stretch)
                out["tendon_force"][n, j] = force * m.getMaxIsometricForce()
            else:
                out["tendon_force"][n, j] = m.getTendonForce(state)
    print(time.perf_counter() - start)
    np.savez(out_path, names=np.array([m.getName() for m in muscles]), **out)


if __name__ == "__main__":
    main(*sys.argv[1:])
