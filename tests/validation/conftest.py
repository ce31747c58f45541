"""Shared fixtures of the validation tests: models that are slow to compile, loaded once."""

import warnings

import pytest

import brachium


@pytest.fixture(scope="session")
def mobl_model(reference):
    """MoBL-ARMS 4.1 (../shared/reference/models/MOBL_ARMS_41.osim), read once; its compiled
    functions are cached per model, so tests sharing it compile it once (about a minute)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")        # unsupported CoordinateLimitForces are skipped
        return brachium.load_model(reference / "models" / "MOBL_ARMS_41.osim")


@pytest.fixture(scope="session")
def wrist_model(reference):
    """OpenSim's wrist model (../shared/reference/models/wrist.osim), read once."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return brachium.load_model(reference / "models" / "wrist.osim")
