"""Atomic writes: a file through a temporary file and a rename; a folder of results through a
temporary folder, published at the end, so a folder never mixes two runs and an interrupted
run leaves the previous results as they were.

Files get the usual permissions (0666 less the umask), not the 0600 of temporary files.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO

MANIFEST = ".brachium-files.json"
"""The list of files a run wrote into a folder, so the next run into it can remove those it no
longer writes (and leaves everything else alone)."""

PENDING: set[Path] = set()
"""Temporary files and folders being written now (removed by the CLI on a hard interrupt)."""
INTERRUPTED = threading.Event()
"""Set by the command line's interrupt guard when Ctrl-C arrives: from then on nothing is
renamed into place (a compiled solver that swallowed the interrupt must not publish what it
returned after it)."""


def _refuse_if_interrupted() -> None:
    if INTERRUPTED.is_set():
        raise KeyboardInterrupt


def umask() -> int:
    """The process's umask (read by setting and restoring it)."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


def file_mode() -> int:
    """0666 less the process's umask: the mode ``open()`` would give a new file."""
    return 0o666 & ~umask()


def folder_mode() -> int:
    """0777 less the umask: the mode ``mkdir`` would give a new folder."""
    return 0o777 & ~umask()


def write_atomic(path: str | Path, write: Callable[[IO[str]], None]) -> Path:
    """Call ``write(handle)`` on a temporary text file beside ``path`` and rename it to
    ``path``, so a crash never leaves half a file (nor destroys the previous one)."""
    def to_file(tmp: Path) -> None:
        with open(tmp, "w", newline="") as handle:
            write(handle)
    return write_binary_atomic(path, to_file)


def write_binary_atomic(path: str | Path, write: Callable[[Path], None]) -> Path:
    """Call ``write(temporary_path)`` (e.g. a figure's ``savefig``) and rename the result to
    ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix or ".tmp",
                               dir=path.parent)
    os.close(fd)
    PENDING.add(Path(tmp))
    try:
        write(Path(tmp))
        os.chmod(tmp, file_mode())
        _refuse_if_interrupted()
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    finally:
        PENDING.discard(Path(tmp))
    return path


@contextlib.contextmanager
def results_folder(folder: str | Path) -> Iterator[Path]:
    """A fresh temporary folder beside ``folder`` to write a run's files into; on success they
    are published in ``folder`` (:func:`publish`), on any error or interrupt the temporary
    folder is removed and ``folder`` is left as it was."""
    folder = Path(folder)
    folder.absolute().parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", suffix=".tmp",
                                    dir=folder.absolute().parent))
    PENDING.add(staging)
    try:
        yield staging
        _refuse_if_interrupted()
        publish(staging, folder)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
        PENDING.discard(staging)


def publish(staging: Path, folder: Path) -> None:
    """Move the files of ``staging`` into ``folder``: where ``folder`` does not exist, by one
    rename; else file by file (each an atomic replace), then remove the files the previous run
    listed in :data:`MANIFEST` that this run did not write."""
    files = sorted(str(p.relative_to(staging)) for p in staging.rglob("*") if p.is_file())
    _write_manifest(staging, files)
    os.chmod(staging, folder_mode())
    if not folder.exists():
        os.replace(staging, folder)
        return
    stale = set(_read_manifest(folder)) - set(files)
    for name in files + [MANIFEST]:
        target = folder / name
        target.parent.mkdir(parents=True, exist_ok=True)
        os.replace(staging / name, target)
    for name in stale:
        if not Path(name).is_absolute() and ".." not in Path(name).parts:
            (folder / name).unlink(missing_ok=True)


def _write_manifest(folder: Path, files: list[str]) -> None:
    (folder / MANIFEST).write_text(json.dumps({"files": files}, indent=1))
    os.chmod(folder / MANIFEST, file_mode())


def _read_manifest(folder: Path) -> list[str]:
    try:
        return list(json.loads((folder / MANIFEST).read_text())["files"])
    except (OSError, ValueError, KeyError, TypeError):
        return []
