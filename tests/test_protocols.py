"""Protocols: held and neutral coordinates, availability, passive (net) moments, the registry."""

import dataclasses

import numpy as np
import pytest

import brachium
from brachium import builtin
from brachium.analysis.protocols import Protocol, run_protocol
from brachium.builtin import find_protocol, protocols_for
from brachium.errors import InputError, ModelError

ELBOW = tuple(float(a) for a in range(0, 131, 5))


@pytest.fixture(scope="module")
def ejc():
    return brachium.load_model("ejc")


def test_neutral_values_only_where_the_model_has_them(ejc):
    p = Protocol("p", "elbow_flexion", 1, "elbow_flexion", (10.0, 20.0), {"pro_sup": 30.0},
                 {"pro_sup": -45.0, "shoulder_elv": 0.0, "flexion": 0.0})
    q = np.degrees(p.postures(ejc))
    np.testing.assert_allclose(q[:, ejc.coordinate_index("elbow_flexion")], [10, 20])
    np.testing.assert_allclose(q[:, ejc.coordinate_index("pro_sup")], 30)     # fixed wins
    neutral_only = dataclasses.replace(p, fixed_deg={})
    np.testing.assert_allclose(np.degrees(neutral_only.postures(ejc))[:, 1], -45)


def test_fixed_coordinates_are_required(ejc):
    p = Protocol("p", "elbow_flexion", 1, "elbow_flexion", (10.0,), {"shoulder_elv": 0.0})
    with pytest.raises(ModelError, match="needs coordinate 'shoulder_elv'"):
        p.postures(ejc)
    assert p.unavailable_reason(ejc) == "model 'ejc' has no coordinate 'shoulder_elv'"


def test_out_of_range_sweep_is_unavailable_and_refused(ejc):
    p = Protocol("p", "elbow_flexion", 1, "elbow_flexion", (0.0, 150.0))
    assert "elbow_flexion = 150 deg is outside its range 0 .. 140 deg" in p.unavailable_reason(ejc)
    with pytest.raises(InputError, match="outside its range"):
        run_protocol(ejc, p)


def test_net_passive_protocol_sums_every_muscle(arm26):
    """activation 0 and net=True: the moment is the sum of every muscle's moment, agonist or
    not, at the activation floor (Thelen: 0.01)."""
    passive = Protocol("passive", "r_elbow_flex", +1, "r_elbow_flex", ELBOW,
                       {"r_shoulder_elev": 0.0}, activation=0.0, net=True)
    result = run_protocol(arm26, passive)
    direct = brachium.max_isometric_moment(arm26, passive.postures(arm26), "r_elbow_flex",
                                           activations=0.0)
    np.testing.assert_allclose(result.moment, direct.moment.sum(axis=1), rtol=1e-12)
    active = run_protocol(arm26, dataclasses.replace(passive, activation=1.0, net=False))
    assert np.all(np.abs(result.moment) < 0.2 * active.moment)
    assert (result.muscle_moment != 0).all(axis=0).sum() == len(arm26.muscles)


def test_curve_layout(ejc):
    result = run_protocol(ejc, brachium.PROTOCOLS["ejc"]["flexion_supinated"])
    curve = result.curve()
    assert list(curve.columns) == ["protocol", "sweep", "angle_deg", "moment_Nm"]
    np.testing.assert_allclose(curve.moment_Nm, result.moment)


def test_registry_applies_sets_by_coordinates(ejc, arm26):
    names = protocols_for(ejc)
    assert {"flexion_supinated", "elbow_flexion", "supination_vs_elbow_flexion"} <= set(names)
    assert "shoulder_flexion" not in names and protocols_for(arm26) == {}
    assert find_protocol(ejc, "holzbaur:elbow_flexion") is brachium.PROTOCOLS["holzbaur"][
        "elbow_flexion"]
    with pytest.raises(InputError, match="cannot run on model 'ejc': model 'ejc' has no "
                                         "coordinate 'flexion'; it can run"):
        find_protocol(ejc, "wrist_flexion")
    with pytest.raises(InputError, match="unknown protocol 'nope'.*flexion_supinated"):
        find_protocol(ejc, "nope")


def test_registry_qualifies_shared_names(ejc, monkeypatch):
    twin = brachium.PROTOCOLS["ejc"]["flexion_supinated"]
    monkeypatch.setitem(builtin.PROTOCOLS, "other", {"flexion_supinated": twin})
    names = protocols_for(ejc)
    assert "ejc:flexion_supinated" in names and "other:flexion_supinated" in names
    with pytest.raises(InputError, match="several sets; name one as set:flexion_supinated"):
        find_protocol(ejc, "flexion_supinated")
    assert find_protocol(ejc, "other:flexion_supinated") is twin
