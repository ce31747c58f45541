"""Input files and output files or folders, checked before any work is done, so a long run
never ends in an error about where to put its results."""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import InputError


def input_file(path: str | Path, what: str) -> Path:
    """``path`` as a readable file; else an error saying whether it is missing or a folder."""
    path = Path(path)
    if path.is_dir():
        raise InputError(f"{what} {path}: is a folder, not a file")
    if not path.is_file():
        raise InputError(f"{what} {path}: no such file")
    if not os.access(path, os.R_OK):
        raise InputError(f"{what} {path}: cannot be read (permission denied)")
    return path


def output_file(path: str | Path, what: str = "--output") -> Path:
    """``path`` as a file that can be written: not a folder, in a folder that exists or can be
    made and that we may write in."""
    path = Path(path)
    if path.is_dir():
        raise InputError(f"{what} {path}: is a folder; give a file name (e.g. {path / 'out'}"
                         f"{path.suffix or ''})")
    _check_writable_parent(path, what)
    return path


def output_folder(path: str | Path, what: str = "--output") -> Path:
    """``path`` as a folder that can be made (or exists) and be written in; not a file."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InputError(f"{what} {path}: is a file; give a folder for the results")
    if path.is_dir():
        _check_access(path, what)
    else:
        _check_writable_parent(path, what)
    return path


def _check_writable_parent(path: Path, what: str) -> None:
    """The nearest existing folder above ``path`` must be a folder we may write in."""
    parent = path.absolute().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise InputError(f"{what} {path}: {parent} is a file, not a folder")
    _check_access(parent, what, path)


def _check_access(folder: Path, what: str, target: Path | None = None) -> None:
    if not os.access(folder, os.W_OK | os.X_OK):
        target = target or folder
        raise InputError(f"{what} {target}: cannot write in {folder} (permission denied)")
