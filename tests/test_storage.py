"""OpenSim's tabular files: .sto/.mot (both header styles) and .trc, read and written."""

import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from brachium.errors import InputError
from brachium.io.storage import read_storage, write_storage
from brachium.io.trc import read_trc, write_trc
from brachium.validation.motion import motion_coordinates

WORKER = Path(__file__).resolve().parents[1] / "bench" / "opensim_table_worker.py"

OPENSIM4 = """Coordinates
version=1
nRows=3
nColumns=3
inDegrees=yes
Units are S.I. units (second, meters, Newtons, ...)
endheader
time\tr_shoulder_elev\tr_elbow_flex
0.0\t1.0\t10.0
0.5\t2.0\t20.0
1.0\t3.0\t30.0
"""

SIMM = """name elbow.mot
datacolumns 2
datarows 2
range 0 0.1
endheader
time   r_elbow_flex
  0.00    5.0
  0.10    6.0
"""


def test_opensim4_header_tabs_and_degrees(tmp_path):
    path = tmp_path / "a.mot"
    path.write_text(OPENSIM4)
    table = read_storage(path)
    assert list(table.columns) == ["r_shoulder_elev", "r_elbow_flex"]
    assert table.index.name == "time" and table.index.tolist() == [0.0, 0.5, 1.0]
    assert table.attrs["in_degrees"] and table.attrs["name"] == "Coordinates"
    assert table.attrs["header"]["nRows"] == "3"
    assert table.attrs["comments"] == ["Units are S.I. units (second, meters, Newtons, ...)"]


def test_simm_header_and_spaces(tmp_path):
    path = tmp_path / "b.mot"
    path.write_text(SIMM)
    table = read_storage(path)
    assert table.attrs["name"] == "elbow.mot" and table.attrs["header"]["datarows"] == "2"
    assert table["r_elbow_flex"].tolist() == [5.0, 6.0]
    assert table.attrs["in_degrees"]        # OpenSim 4.6: an old-format file is in degrees


def test_bad_rows_name_file_and_line(tmp_path):
    path = tmp_path / "c.sto"
    path.write_text(OPENSIM4.replace("0.5\t2.0\t20.0", "0.5\t2.0"))
    with pytest.raises(InputError, match=r"c\.sto, line 10: 2 values for 3 columns"):
        read_storage(path)
    path.write_text(OPENSIM4.replace("0.5\t2.0\t20.0", "0.5\tx\t20.0"))
    with pytest.raises(InputError, match=r"line 10: not a number"):
        read_storage(path)
    path.write_text("no header here\n1 2\n")
    with pytest.raises(InputError, match="no 'endheader'"):
        read_storage(path)


def test_write_read_round_trip_and_atomic(tmp_path):
    frame = pd.DataFrame({"a": [0.1, 0.2], "b.activation": [1e-9, 3.0]},
                         index=pd.Index([0.0, 0.01], name="time"))
    path = write_storage(frame, tmp_path / "out" / "x.sto", in_degrees=True)
    back = read_storage(path)
    np.testing.assert_allclose(back.to_numpy(), frame.to_numpy(), rtol=1e-9)
    assert back.attrs["in_degrees"]
    assert [p.name for p in path.parent.iterdir()] == ["x.sto"]      # no temporary left


def test_motion_coordinates_converts_degrees(arm26, tmp_path):
    path = tmp_path / "m.mot"
    path.write_text(OPENSIM4)
    q = motion_coordinates(arm26, read_storage(path))
    np.testing.assert_allclose(q[:, arm26.coordinate_index("r_elbow_flex")],
                               np.radians([10, 20, 30]))
    table = read_storage(path).rename(columns={"r_elbow_flex": "elbow"})
    with pytest.raises(InputError, match=r"\['elbow'\] are not coordinates"):
        motion_coordinates(arm26, table)


def test_trc_round_trip_with_missing_markers(tmp_path):
    columns = pd.MultiIndex.from_product([["A", "B"], ["x", "y", "z"]])
    frame = pd.DataFrame([[0.1, 0.2, 0.3, np.nan, np.nan, np.nan],
                          [0.11, 0.21, 0.31, 1.0, 2.0, 3.0]], columns=columns,
                         index=pd.Index([0.0, 0.01], name="time"))
    path = write_trc(frame, tmp_path / "m.trc")
    back = read_trc(path)
    assert back.attrs["file_units"] == "mm" and back.attrs["data_rate"] == 100
    np.testing.assert_allclose(back.to_numpy(), frame.to_numpy(), rtol=1e-7)
    assert np.isnan(back.loc[0.0, "B"]).all()


def test_reads_the_tutorial_files(reference):
    markers = read_trc(reference / "arm26" / "InverseKinematics" / "arm26_elbow_flex.trc")
    assert markers.shape == (121, 9) and markers.attrs["data_rate"] == 120
    assert markers.loc[0.0, ("r_acromion", "y")] == pytest.approx(0.83950547557)   # mm -> m
    out = reference / "arm26" / "OutputReference"
    for path in sorted(out.rglob("*.sto")) + sorted(out.rglob("*.mot")):
        table = read_storage(path)
        assert len(table) > 10 and table.index.is_monotonic_increasing, path


@pytest.mark.parametrize("suffix", [".sto", ".mot", ".trc"])
def test_opensim_reads_what_we_write(opensim_python, tmp_path, suffix):
    if suffix == ".trc":
        columns = pd.MultiIndex.from_product([["A", "B"], ["x", "y", "z"]])
        frame = pd.DataFrame(np.arange(18, dtype=float).reshape(3, 6) / 7, columns=columns,
                             index=pd.Index([0.0, 0.01, 0.02], name="time"))
        path = write_trc(frame, tmp_path / f"t{suffix}")
        expected = frame.to_numpy().reshape(3, 2, 3) * 1000       # the file's mm
    else:
        frame = pd.DataFrame({"r_elbow_flex": [1.0, 2.5, 4.0], "TRIlong": [0.1, 0.2, 0.3]},
                             index=pd.Index([0.0, 0.01, 0.02], name="time"))
        path = write_storage(frame, tmp_path / f"t{suffix}", in_degrees=suffix == ".mot")
        expected = frame.to_numpy()
    subprocess.run([opensim_python, str(WORKER), str(path), str(tmp_path / "o.npz")],
                   check=True, capture_output=True)
    theirs = np.load(tmp_path / "o.npz")
    np.testing.assert_allclose(theirs["time"], frame.index.to_numpy())
    # measured 3e-10: the files' 10 significant digits (rounding up to 5e-10)
    np.testing.assert_allclose(theirs["data"], expected, rtol=1e-9)
    assert list(theirs["labels"]) == list(dict.fromkeys(frame.columns.get_level_values(0)))
    if suffix == ".mot":
        assert str(theirs["in_degrees"]) == "yes"
