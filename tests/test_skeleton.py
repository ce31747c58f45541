"""Body poses relative to a root body compose with the root's pose to the poses from ground."""

import casadi as ca
import numpy as np

import brachium
from brachium.kinematics import body_transforms, common_root


def test_common_root_and_poses_relative_to_it():
    model = brachium.load_model("ejc")
    bodies = [j.child.body for j in model.joints]          # humerus, ulna, radius
    assert common_root(model, ["humerus", "radius"]) == "humerus"
    assert common_root(model, ["ulna", "radius"]) == "ulna"
    assert common_root(model, ["radius"]) == "radius"
    root = "humerus"
    q = ca.SX.sym("q", len(model.coordinates))
    ground, rooted = body_transforms(model, q), body_transforms(model, q, root)
    assert set(rooted) == {root, *bodies[1:]}
    qs = np.array([0.3, -0.4])[: len(model.coordinates)]
    for body in bodies[1:]:
        direct = ground[body]
        composed = ground[root] @ rooted[body]
        f = ca.Function("f", [q], [direct.R - composed.R, direct.p - composed.p])
        dR, dp = f(qs)
        assert np.abs(np.array(dR)).max() < 1e-14 and np.abs(np.array(dp)).max() < 1e-14
