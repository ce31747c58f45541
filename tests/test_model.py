"""Model data: validation at construction names the element and the fix."""

import math

import pytest

from brachium.errors import ModelError
from brachium.functions import LinearFunction
from brachium.model import (
    Body,
    GeometryPath,
    Joint,
    Model,
    Muscle,
    OffsetFrame,
    PathPoint,
    PathWrap,
    TransformAxis,
    WrapCylinder,
)
from brachium.model.skeleton import Coordinate

PATH = GeometryPath((PathPoint("o", "arm", (0, 0, 0)), PathPoint("i", "arm", (0, 1, 0))))


def _model(muscles=(), wraps=()):
    joint = Joint("shoulder", OffsetFrame("ground"), OffsetFrame("arm"),
                  (Coordinate("elev"),), (TransformAxis("rotation", (0, 0, 1), ("elev",), LinearFunction()),))
    return Model("m", (Body("arm", 1.0),), (joint,), tuple(muscles), tuple(wraps))


def test_negative_optimal_fibre_length_is_named():
    with pytest.raises(ModelError, match=r"muscle 'BRA': optimal_fiber_length must be > 0"):
        Muscle("BRA", PATH, 100.0, -0.01, 0.05)


def test_pennation_out_of_range():
    with pytest.raises(ModelError, match="pennation_angle_at_optimal"):
        Muscle("BRA", PATH, 100.0, 0.1, 0.05, pennation_angle_at_optimal=math.pi / 2)


def test_path_point_on_unknown_body():
    bad = GeometryPath((PathPoint("o", "arm", (0, 0, 0)), PathPoint("i", "femur", (0, 1, 0))))
    with pytest.raises(ModelError, match=r"muscle 'BIC', path point 'i' is on unknown body 'femur'"):
        _model([Muscle("BIC", bad, 100.0, 0.1, 0.05)])


def test_unknown_wrap_object_and_range():
    wrapped = GeometryPath(PATH.points, (PathWrap("cyl"),))
    with pytest.raises(ModelError, match="unknown wrap object 'cyl'"):
        _model([Muscle("BIC", wrapped, 100.0, 0.1, 0.05)])
    far = GeometryPath(PATH.points, (PathWrap("cyl", range=(1, 5)),))
    with pytest.raises(ModelError, match=r"range \(1, 5\) must name points 1..2"):
        _model([Muscle("BIC", far, 100.0, 0.1, 0.05)],
               [WrapCylinder("cyl", "arm", radius=0.01, length=0.1)])


def test_duplicate_names_and_bad_quadrant():
    with pytest.raises(ModelError, match="muscle name 'BIC' is used twice"):
        _model([Muscle("BIC", PATH, 100.0, 0.1, 0.05)] * 2)
    with pytest.raises(ModelError, match="quadrant must be one of"):
        WrapCylinder("cyl", "arm", quadrant="w", radius=0.01)


def test_lookups():
    m = _model([Muscle("BIC", PATH, 100.0, 0.1, 0.05)])
    assert m.coordinate_names == ["elev"] and m.muscle_names == ["BIC"]
    with pytest.raises(ModelError, match="has no coordinate 'elbow'"):
        m.coordinate_index("elbow")


def test_hash_is_cached_and_follows_the_fields():
    import dataclasses
    import pickle

    import brachium

    model = brachium.load_model("ejc")
    first = hash(model)
    assert model.__dict__["_hash"] == first and hash(model) == first
    copy = pickle.loads(pickle.dumps(model))          # the cached value is not pickled
    assert "_hash" not in copy.__dict__ and copy == model and hash(copy) == first
    renamed = dataclasses.replace(model, name="other")
    assert renamed != model and "_hash" not in renamed.__dict__
    fresh = dataclasses.replace(model)                # equal fields, equal hash
    assert hash(fresh) == first and fresh == model
    muscle = model.muscles[0]                         # muscles keep theirs the same way
    assert hash(muscle) == muscle.__dict__["_hash"]
    stronger = dataclasses.replace(muscle, max_isometric_force=2 * muscle.max_isometric_force)
    assert stronger != muscle and hash(dataclasses.replace(stronger)) == hash(stronger)
    assert "_hash" not in pickle.loads(pickle.dumps(muscle)).__dict__
