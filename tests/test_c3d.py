"""C3D through ezc3d: markers in metres with gaps as NaN, analogs at their own rate."""

import ezc3d
import numpy as np
import pytest

from brachium.errors import InputError
from brachium.io import read_c3d


def _write(path, points, analogs, rate=120.0, analog_rate=1200.0, units="mm"):
    c3d = ezc3d.c3d()
    c3d["parameters"]["POINT"]["RATE"]["value"] = [rate]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = ["r_acromion", "r_elbow", "r_wrist"]
    c3d["parameters"]["ANALOG"]["RATE"]["value"] = [analog_rate]
    c3d["parameters"]["ANALOG"]["LABELS"]["value"] = ["EMG_BIC", "EMG_TRI"]
    data = np.ones((4, 3, points.shape[2]))
    data[:3] = points
    c3d["data"]["points"] = data
    c3d["data"]["analogs"] = analogs
    c3d.add_parameter("POINT", "UNITS", [units])
    c3d.write(str(path))


def test_markers_and_analogs(tmp_path):
    rng = np.random.default_rng(0)
    points = rng.normal(size=(3, 3, 120)) * 100
    points[:, 1, 5] = np.nan                          # r_elbow missing in frame 5
    analogs = rng.normal(size=(1, 2, 1200))
    _write(tmp_path / "trial.c3d", points, analogs)
    data = read_c3d(tmp_path / "trial.c3d")
    markers = data.markers
    assert markers.shape == (120, 9) and markers.attrs["data_rate"] == 120
    assert list(dict.fromkeys(markers.columns.get_level_values(0))) == [
        "r_acromion", "r_elbow", "r_wrist"]
    # C3D stores float32: half an ulp is 6e-8 relative (measured 5.7e-8)
    np.testing.assert_allclose(markers["r_wrist"].to_numpy(), points[:, 2].T / 1000,
                               rtol=1.2e-7)
    assert markers.loc[:, "r_elbow"].iloc[5].isna().all()
    assert markers.index[1] == pytest.approx(1 / 120)
    assert list(data.analogs.columns) == ["EMG_BIC", "EMG_TRI"]
    assert data.analogs.shape == (1200, 2) and data.analogs.attrs["rate"] == 1200
    np.testing.assert_allclose(data.analogs.to_numpy(), analogs[0].T, rtol=1.2e-7)  # 5.9e-8


def test_bad_files(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        read_c3d(tmp_path / "missing.c3d")
    (tmp_path / "junk.c3d").write_bytes(b"not a c3d file at all" * 20)
    with pytest.raises(InputError, match="junk.c3d"):
        read_c3d(tmp_path / "junk.c3d")
