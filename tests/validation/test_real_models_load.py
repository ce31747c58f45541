"""The two real upper-limb models load with every element that affects lengths, moment arms or
forces understood: no reader warning at all."""

import warnings

import pytest

import brachium
from brachium.io import OsimWarning


@pytest.mark.parametrize("name, muscles, limits, ligaments", [
    ("MOBL_ARMS_41.osim", 50, 14, 4),
    ("wrist.osim", 25, 0, 0),
])
def test_loads_without_warnings(reference, name, muscles, limits, ligaments):
    with warnings.catch_warnings():
        warnings.simplefilter("error", OsimWarning)
        model = brachium.load_model(reference / "models" / name)
    assert (len(model.muscles), len(model.limit_forces), len(model.ligaments)) == (
        muscles, limits, ligaments)
