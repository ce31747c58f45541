"""OpenSim 4.6 oracle for single segments over one wrap surface, run in its own process.

For each case (one surface, given by KIND and the case's fields) and each of its segments, a
path actuator with two ground points and that surface (in ground at the origin) gives OpenSim's
length. A cylinder gets a second, tiny sphere far away, so that OpenSim treats the path as
multi-wrap (its axial tangent-point iteration runs).

    python bench/opensim_segment_worker.py KIND cases.npz out.npy

KIND and the fields of cases.npz (K cases; ``p1``, ``p2`` (K, N, 3) and lengths in m):
``ellipsoid``: ``dimensions`` (K, 3), ``quadrant``, ``method``; ``cylinder``: ``radius``,
``length``, ``quadrant``; ``torus``: ``inner``, ``outer``, ``quadrant``. out.npy gets the
lengths (K, N).
"""

import sys

import numpy as np
import opensim as osim
from opensim_model import segment_lengths


def ellipsoid(case):
    wrap = osim.WrapEllipsoid()
    wrap.set_dimensions(osim.Vec3(*case["dimensions"]))
    return [wrap], str(case["method"])


def cylinder(case):
    wrap = osim.WrapCylinder()
    wrap.set_radius(float(case["radius"]))
    wrap.set_length(float(case["length"]))
    far = osim.WrapSphere()
    far.setName("far")
    far.set_radius(1e-4)
    far.set_translation(osim.Vec3(10, 10, 10))
    return [wrap, far], None


def torus(case):
    wrap = osim.WrapTorus()
    wrap.set_inner_radius(float(case["inner"]))
    wrap.set_outer_radius(float(case["outer"]))
    return [wrap], None


SURFACES = {"ellipsoid": ellipsoid, "cylinder": cylinder, "torus": torus}


def main(kind, cases_path, out_path):
    osim.Logger.setLevelString("error")
    cases = np.load(cases_path)
    out = []
    for k in range(len(cases["p1"])):
        case = {name: cases[name][k] for name in cases.files}
        wraps, method = SURFACES[kind](case)
        wraps[0].setName(kind)
        wraps[0].set_quadrant(str(case["quadrant"]))
        out.append(segment_lengths(wraps, case["p1"], case["p2"], method))
    np.save(out_path, np.array(out))


if __name__ == "__main__":
    main(*sys.argv[1:])
