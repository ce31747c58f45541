"""Bad and awkward input files, made from the reference files (``../shared/reference``).

Each builder takes the reference folder and a target path and writes one variant; the corpus
names a variant as ``{name}`` in a command line, and :class:`Files` builds it on first use.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from pathlib import Path

import numpy as np

IK_MOT = "arm26/OutputReference/InverseKinematics/arm26_InverseKinematics.mot"
TRC = "arm26/InverseKinematics/arm26_elbow_flex.trc"
CONTROLS = "arm26/OutputReference/ComputedMuscleControl/Results/arm26_controls.sto"
ARM26 = "models/arm26.osim"
COORDINATES = ("r_shoulder_elev", "r_elbow_flex")
MUSCLES = ("TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA")


def storage_parts(text: str) -> tuple[list[str], list[str], list[list[str]]]:
    """(header lines up to endheader, column labels, data rows as fields) of a .sto/.mot."""
    lines = text.splitlines()
    end = next(i for i, line in enumerate(lines) if line.strip().lower() == "endheader")
    labels = lines[end + 1].split("\t")
    rows = [line.split() for line in lines[end + 2:] if line.strip()]
    return lines[:end + 1], labels, rows


def storage_text(header: list[str], labels: list[str], rows: list[list[str]]) -> str:
    counts = {"nRows": len(rows), "nColumns": len(labels)}
    header = [re.sub(r"^(nRows|nColumns)=\d+", lambda m: f"{m[1]}={counts[m[1]]}", line)
              for line in header]
    return "\n".join(header + ["\t".join(labels)] + ["\t".join(r) for r in rows]) + "\n"


def _mot(ref: Path) -> tuple[list[str], list[str], list[list[str]]]:
    return storage_parts((ref / IK_MOT).read_text())


def motion_variant(edit: Callable) -> Callable[[Path, Path], None]:
    """A builder applying ``edit(header, labels, rows)`` (returning the three) to the tutorial
    motion."""
    def build(ref: Path, path: Path) -> None:
        path.write_text(storage_text(*edit(*_mot(ref))))
    return build


def drop_column(name: str):
    def edit(header, labels, rows):
        j = labels.index(name)
        return header, labels[:j] + labels[j + 1:], [r[:j] + r[j + 1:] for r in rows]
    return edit


def set_cell(row: int, column: str, value: str):
    def edit(header, labels, rows):
        rows = [list(r) for r in rows]
        rows[row][labels.index(column)] = value
        return header, labels, rows
    return edit


def keep_rows(select: Callable[[int, int], bool]):
    """Rows k of n where ``select(k, n)``."""
    def edit(header, labels, rows):
        return header, labels, [r for k, r in enumerate(rows) if select(k, len(rows))]
    return edit


def header_without(key: str):
    def edit(header, labels, rows):
        return [h for h in header if not h.startswith(key)], labels, rows
    return edit


def old_format(header, labels, rows):
    """The SIMM header (no version line, no inDegrees): OpenSim reads it in degrees."""
    return ([f"name {header[0]}", f"datacolumns {len(labels)}", f"datarows {len(rows)}",
             "endheader"], labels, rows)


def scaled(column: str, offset_deg: float, at=None):
    def edit(header, labels, rows):
        j = labels.index(column)
        rows = [list(r) for r in rows]
        for k in (range(len(rows)) if at is None else at):
            rows[k][j] = repr(float(rows[k][j]) + offset_deg)
        return header, labels, rows
    return edit


def swap_rows(a: int, b: int):
    def edit(header, labels, rows):
        rows = [list(r) for r in rows]
        rows[a], rows[b] = rows[b], rows[a]
        return header, labels, rows
    return edit


def jitter_times(size: float):
    def edit(header, labels, rows):
        noise = np.random.default_rng(0).uniform(-size, size, len(rows))
        noise[0] = 0.0
        moved = [repr(float(r[0]) + float(e)) for r, e in zip(rows, noise, strict=True)]
        return header, labels, [[t] + r[1:] for t, r in zip(moved, rows, strict=True)]
    return edit


def reorder_columns(header, labels, rows):
    order = [0, 2, 1]
    return header, [labels[j] for j in order], [[r[j] for j in order] for r in rows]


def time_last(header, labels, rows):
    order = [1, 2, 0]
    return header, [labels[j] for j in order], [[r[j] for j in order] for r in rows]


def extra_column(name: str):
    def edit(header, labels, rows):
        return header, labels + [name], [r + ["0"] for r in rows]
    return edit


def duplicate_label(header, labels, rows):
    return header, labels[:2] + [labels[1]], rows


def write_text(text: str) -> Callable[[Path, Path], None]:
    def build(ref: Path, path: Path) -> None:
        path.write_text(text)
    return build


def write_bytes(data: bytes) -> Callable[[Path, Path], None]:
    def build(ref: Path, path: Path) -> None:
        path.write_bytes(data)
    return build


def make_folder(ref: Path, path: Path) -> None:
    path.mkdir()


def spaced_motion(ref: Path, path: Path) -> None:
    """The tutorial motion with its columns separated by runs of spaces (the SIMM style)."""
    header, labels, rows = _mot(ref)
    path.write_text("\n".join(header + ["   ".join(labels)] + ["   ".join(r) for r in rows]) + "\n")


def crlf_motion(ref: Path, path: Path) -> None:
    path.write_bytes((ref / IK_MOT).read_text().replace("\n", "\r\n").encode())


# -- EMG (normalised, on the tutorial's 0..1 s) ---------------------------------------------
EMG_RATE = 100.0


def emg_table(columns: dict[str, np.ndarray], start: float = 0.0, end: float = 1.0) -> str:
    t = np.arange(start, end + 0.5 / EMG_RATE, 1 / EMG_RATE)
    labels = ["time", *columns]
    rows = [[repr(float(v)) for v in (t[k], *(c[k] for c in columns.values()))]
            for k in range(len(t))]
    header = ["emg", "version=1", f"nRows={len(rows)}", f"nColumns={len(labels)}",
              "inDegrees=no", "endheader"]
    return storage_text(header, labels, rows)


def emg_builder(values: Callable[[np.ndarray], dict[str, np.ndarray]], start=0.0, end=1.0):
    def build(ref: Path, path: Path) -> None:
        t = np.arange(start, end + 0.5 / EMG_RATE, 1 / EMG_RATE)
        path.write_text(emg_table(values(t), start, end))
    return build


def smooth_emg(t: np.ndarray) -> np.ndarray:
    return 0.2 + 0.15 * np.sin(2 * np.pi * t)


def raw_emg(rate: float = 1500.0, seconds: float = 1.01, gap=None, channels=("BIClong",)):
    """A builder of raw EMG (noise modulated by a slow envelope) at ``rate`` Hz."""
    def build(ref: Path, path: Path) -> None:
        t = np.arange(0.0, seconds, 1 / rate)
        rng = np.random.default_rng(1)
        columns = {c: (0.5 + 0.4 * np.sin(2 * np.pi * t)) * rng.standard_normal(len(t))
                   for c in channels}
        if gap is not None:
            for c in columns.values():
                c[gap] = np.nan
        labels = ["time", *columns]
        rows = [[repr(float(t[k]))] + [repr(float(c[k])) for c in columns.values()]
                for k in range(len(t))]
        header = ["raw", "version=1", f"nRows={len(rows)}", f"nColumns={len(labels)}",
                  "inDegrees=no", "endheader"]
        path.write_text(storage_text(header, labels, rows))
    return build


# -- controls ------------------------------------------------------------------------------
def controls_variant(edit: Callable) -> Callable[[Path, Path], None]:
    def build(ref: Path, path: Path) -> None:
        path.write_text(storage_text(*edit(*storage_parts((ref / CONTROLS).read_text()))))
    return build


# -- models --------------------------------------------------------------------------------
def model_variant(edit: Callable[[str], str]) -> Callable[[Path, Path], None]:
    def build(ref: Path, path: Path) -> None:
        path.write_text(edit((ref / ARM26).read_text()))
    return build


def disable_muscle(name: str):
    """arm26 with ``name``'s appliesForce set to false."""
    def edit(text: str) -> str:
        start = text.index(f'<Thelen2003Muscle name="{name}">')
        tag = text.index("<appliesForce>", start)
        end = text.index("</appliesForce>", tag)
        return text[:tag] + "<appliesForce>false" + text[end:]
    return edit


def without_muscles(text: str) -> str:
    start = text.index("<ForceSet")
    objects = text.index("<objects>", start)
    close = text.rindex("</objects>", 0, text.index("</ForceSet>"))
    return text[:objects] + "<objects />" + text[close + len("</objects>"):]


def default_outside_range(text: str) -> str:
    start = text.index('<Coordinate name="r_elbow_flex">')
    tag = text.index("<default_value>", start)
    end = text.index("</default_value>", tag)
    return text[:tag] + "<default_value>3.0" + text[end:]


# -- other inputs --------------------------------------------------------------------------
def trc_variant(edit: Callable[[list[str]], list[str]]) -> Callable[[Path, Path], None]:
    def build(ref: Path, path: Path) -> None:
        path.write_text("\n".join(edit((ref / TRC).read_text().splitlines())) + "\n")
    return build


def rename_markers(lines: list[str]) -> list[str]:
    lines = list(lines)
    lines[3] = lines[3].replace("r_acromion", "a").replace("r_humerus_epicondyle", "b") \
        .replace("r_radius_styloid", "c")
    return lines


def blank_frame(lines: list[str]) -> list[str]:
    lines = list(lines)
    fields = lines[20].split("\t")
    lines[20] = "\t".join(fields[:2] + [""] * (len(fields) - 2))
    return lines


def glenoid_json(fields: dict) -> Callable[[Path, Path], None]:
    return write_text(json.dumps(fields))


def torque_csv(rows: list[str]) -> Callable[[Path, Path], None]:
    return write_text("\n".join(rows) + "\n")


class Files:
    """Variants built on first use into ``folder``: ``files["name"]`` is the path of the
    variant ``name`` of :data:`BUILDERS` (or of an extra builder registered with ``add``)."""

    def __init__(self, reference: Path, folder: Path, builders: dict):
        self.reference, self.folder, self.builders = reference, folder, builders
        self.paths: dict[str, Path] = {}

    def __getitem__(self, name: str) -> str:
        if name == "ref":
            return str(self.reference)
        if name not in self.paths:
            builder, suffix = self.builders[name]
            path = self.folder / f"{name}{suffix}"
            builder(self.reference, path)
            self.paths[name] = path
        return str(self.paths[name])
