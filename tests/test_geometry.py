"""Batched geometry: input checks and the analytic case of a straight muscle over a hinge."""

import numpy as np
import pytest

import brachium
from brachium.errors import InputError
from brachium.functions import LinearFunction
from brachium.model import (
    Body,
    Coordinate,
    GeometryPath,
    Joint,
    Model,
    Muscle,
    OffsetFrame,
    PathPoint,
    TransformAxis,
)

D, E = 0.05, 0.3   # origin 5 cm from the hinge on the upper arm, insertion 30 cm on the forearm


def hinge_model():
    joint = Joint("elbow", OffsetFrame("ground"), OffsetFrame("forearm"), (Coordinate("flex"),),
                  (TransformAxis("rotation", (0, 0, 1), ("flex",), LinearFunction()),))
    path = GeometryPath((PathPoint("o", "ground", (D, 0, 0)), PathPoint("i", "forearm", (0, -E, 0))))
    return Model("hinge", (Body("forearm", 1.0),), (joint,),
                 (Muscle("flexor", path, 100.0, 0.1, 0.1),))


def test_straight_muscle_length_and_moment_arm_are_analytic():
    model = hinge_model()
    theta = np.linspace(0.0, 2.5, 11)
    length = brachium.muscle_tendon_lengths(model, theta[:, None])[:, 0]
    # insertion at (E sin θ, -E cos θ): law of cosines with the 90 deg offset
    expected = np.sqrt(D**2 + E**2 - 2 * D * E * np.sin(theta))
    np.testing.assert_allclose(length, expected, rtol=1e-12)
    arm = brachium.moment_arms(model, theta[:, None])[:, 0, 0]
    np.testing.assert_allclose(arm, D * E * np.cos(theta) / expected, rtol=1e-12)   # 1.6e-15
    speed = brachium.lengthening_velocities(model, theta[:, None], np.full((11, 1), 2.0))
    np.testing.assert_allclose(speed[:, 0], -2.0 * arm, rtol=1e-12)


def test_nan_posture_names_frame_and_coordinate():
    model = hinge_model()
    with pytest.raises(InputError, match=r"frame 2, coordinate 'flex' is nan"):
        brachium.moment_arms(model, [[0.0], [0.1], [np.nan]])


def test_wrong_shape_names_coordinates():
    with pytest.raises(InputError, match=r"shape \(N, 1\) for coordinates \['flex'\]"):
        brachium.muscle_tendon_lengths(hinge_model(), np.zeros((3, 2)))


def test_posture_outside_a_range_is_refused_naming_frame_and_coordinate():
    model = hinge_model()          # flex range is -pi .. pi
    with pytest.raises(InputError, match=r"frame 1, coordinate 'flex' = 3.49066 rad \(200°\) is "
                                         r"outside its range -180 .. 180°"):
        brachium.moment_arms(model, np.radians([[10.0], [200.0]]))
    # speeds are not postures: no range applies
    brachium.lengthening_velocities(model, [[0.0]], [[50.0]])


def test_protocol_outside_the_range_names_the_protocol():
    from brachium.analysis.protocols import Protocol, run_protocol

    protocol = Protocol("too_far", "flex", 1, "flex", (0.0, 90.0, 190.0))
    with pytest.raises(InputError, match=r"protocol 'too_far': frame 2, coordinate 'flex' = "
                                         r"3.31613 rad \(190°\)"):
        run_protocol(hinge_model(), protocol)


def test_crossed_coordinates_are_those_with_moment_arms(arm26):
    """The joints between a path's bodies (compile.crossed_coordinates) against the numbers:
    the coordinates about which the moment arm is nonzero at some of 200 random postures."""
    from brachium.compile import crossed_coordinates

    lo, hi = np.array([c.range for c in arm26.coordinates]).T
    q = lo + (hi - lo) * np.random.default_rng(4).random((200, 2))
    arms = brachium.moment_arms(arm26, q)
    for j, muscle in enumerate(arm26.muscles):
        moving = {c.name for i, c in enumerate(arm26.coordinates)
                  if np.abs(arms[:, j, i]).max() > 1e-9}
        assert crossed_coordinates(arm26, muscle) == moving, muscle.name
    assert crossed_coordinates(arm26, arm26.muscle("BRA")) == {"r_elbow_flex"}
