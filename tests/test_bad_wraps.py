"""Bad wrap input: a wrap object on a body the model lacks, and a path naming a wrap object
the file does not define."""

import warnings

import pytest

from brachium.errors import ModelError
from brachium.io import OsimWarning, read_osim
from brachium.model import GeometryPath, Muscle, PathWrap, WrapCylinder
from tests.test_model import PATH, _model
from tests.test_osim import MINIMAL


def test_wrap_object_on_missing_body_is_an_error():
    wrapped = GeometryPath(PATH.points, (PathWrap("cyl"),))
    with pytest.raises(ModelError, match="wrap object 'cyl' is on unknown body 'femur'"):
        _model([Muscle("BIC", wrapped, 100.0, 0.1, 0.05)],
               [WrapCylinder("cyl", "femur", radius=0.01, length=0.1)])


def test_path_wrap_naming_a_missing_wrap_object_warns_with_file_and_line(tmp_path):
    path = tmp_path / "tiny.osim"
    path.write_text(MINIMAL.replace("<wrap_object>cyl</wrap_object>",
                                    "<wrap_object>nocyl</wrap_object>"))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = read_osim(path)
    messages = [str(w.message) for w in caught if issubclass(w.category, OsimWarning)]
    assert any(m.startswith(f"{path}:") and "<PathWrap name=\"w\">: wrap object 'nocyl' is "
               "unknown" in m for m in messages), messages
    assert all(not m.path.wraps for m in model.muscles)
