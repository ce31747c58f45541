"""Let OpenSim 4.6 and brachium share one Python process.

OpenSim 4.6's Python package bundles its own build of CasADi (a development version between
3.6 and 3.7) as ``libcasadi.so.3.7``, the library name (soname) the casadi wheel uses for
3.6.x to 3.8.x. The dynamic linker loads a soname once per process, so whichever package comes
second binds to the other's library and fails on symbols that differ: ``import opensim`` after
casadi stops at ``libosimMoco.so: undefined symbol`` and ``import casadi`` after opensim finds
274 symbols missing (reported as ``No module named '_casadi'``). No released casadi matches
OpenSim's build (3.6.0, 3.6.3, 3.6.5, 3.6.7, 3.7.2 and 3.8.2 tried, both orders).

:func:`share_process` gives OpenSim's copy its own soname, ``libcasadi_osim.so.3.7``, and
points OpenSim's libraries and CasADi plugins at it (``patchelf``, file by file, each written
to a temporary file and renamed over the original). Both packages then load their own CasADi,
in either order, Moco's CasADi solver included. :func:`undo` puts the names back. Nothing is
done at import time; the change stays until OpenSim is reinstalled.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

from .errors import BrachiumError

SHARED_NAME = "libcasadi.so.3.7"
OWN_NAME = "libcasadi_osim.so.3.7"


class CompatError(BrachiumError, RuntimeError):
    """OpenSim's installation cannot be changed (not found, no patchelf, not writable)."""


@dataclass(frozen=True)
class Installation:
    """OpenSim's package folder and what its libraries link: ``sharing`` the libraries that
    still name the shared soname, ``own`` those that name OpenSim's own."""

    folder: Path
    sharing: tuple[Path, ...]
    own: tuple[Path, ...]

    @property
    def state(self) -> str:
        if not self.sharing:
            return "fixed" if self.own else "no bundled CasADi"
        return "partly fixed" if self.own else "clashes with casadi"


def opensim_folder() -> Path:
    """The installed ``opensim`` package's folder, found without importing it."""
    spec = importlib.util.find_spec("opensim")
    if spec is None or not spec.submodule_search_locations:
        raise CompatError("opensim is not installed in this Python (pip install opensim==4.6)")
    return Path(next(iter(spec.submodule_search_locations)))


def inspect(folder: Path | None = None) -> Installation:
    """Which of OpenSim's libraries name the shared soname, and which OpenSim's own."""
    folder = folder or opensim_folder()
    sharing, own = [], []
    for library in _libraries(folder):
        needed = _needed(library)
        if SHARED_NAME in needed:
            sharing.append(library)
        elif OWN_NAME in needed:
            own.append(library)
    return Installation(folder, tuple(sharing), tuple(own))


def share_process(folder: Path | None = None) -> Installation:
    """Give OpenSim's bundled CasADi its own soname (see the module docstring); returns the
    installation as it is afterwards. Doing it twice changes nothing."""
    found = inspect(folder)
    if not found.sharing:
        return found
    source = found.folder / SHARED_NAME
    if not source.is_file():
        raise CompatError(f"{source}: OpenSim's CasADi library is missing")
    own = found.folder / OWN_NAME
    if not own.is_file():
        _rewrite(source, own, ["--set-soname", OWN_NAME])
    for library in found.sharing:
        _rewrite(library, library, ["--replace-needed", SHARED_NAME, OWN_NAME])
    return inspect(found.folder)


def undo(folder: Path | None = None) -> Installation:
    """Point OpenSim's libraries at the shared soname again and remove its renamed copy."""
    found = inspect(folder)
    for library in found.own:
        _rewrite(library, library, ["--replace-needed", OWN_NAME, SHARED_NAME])
    (found.folder / OWN_NAME).unlink(missing_ok=True)
    return inspect(found.folder)


def _libraries(folder: Path) -> list[Path]:
    """OpenSim's shared libraries (its Python extensions included), not its CasADi itself."""
    return sorted(p for p in folder.iterdir()
                  if ".so" in p.name and p.name not in (SHARED_NAME, OWN_NAME)
                  and not p.name.startswith("libcasadi.so") and p.is_file())


def _patchelf() -> str:
    beside = Path(sys.executable).with_name("patchelf")
    found = str(beside) if beside.exists() else shutil.which("patchelf")
    if found is None:
        raise CompatError("patchelf is needed to change OpenSim's libraries: pip install "
                          "patchelf (it comes with brachium's opensim extra)")
    return found


def _needed(library: Path) -> list[str]:
    """The sonames ``library`` links (empty if it is not an ELF file patchelf can read)."""
    done = subprocess.run([_patchelf(), "--print-needed", str(library)], capture_output=True,
                          text=True)
    return done.stdout.split() if done.returncode == 0 else []


def _rewrite(source: Path, target: Path, arguments: list[str]) -> None:
    """``target`` := ``source`` changed by patchelf ``arguments``, through a temporary file in
    the target's folder renamed over it (a symlink is replaced, its target left alone)."""
    tmp = None
    try:
        handle, tmp = tempfile.mkstemp(dir=target.parent, prefix=".brachium-", suffix=".so")
        os.close(handle)
        shutil.copy2(source, tmp)
        done = subprocess.run([_patchelf(), *arguments, tmp], capture_output=True, text=True)
        if done.returncode != 0:
            raise CompatError(f"{target}: patchelf {' '.join(arguments)} failed: "
                              f"{done.stderr.strip() or done.stdout.strip()}")
        os.replace(tmp, target)
    except OSError as error:
        raise CompatError(f"{target}: cannot be written ({error.strerror}); run as the owner "
                          "of the Python environment") from None
    finally:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
