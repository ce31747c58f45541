"""The on-disk cache of compiled code: where it lives, what an entry's name depends on, and how an
entry is built safely.

Layout: ``<cache>/<environment>/<name>_<digest>.so`` with ``<name>_<digest>.json`` beside it (its
size and SHA-256, what it is, how long it took). ``<environment>`` is a hash of everything
compiled code depends on besides its source (:func:`environment`): the four-lane code
generator, CasADi's version, the C compiler and the CPU's instruction set, so one cache
folder can be shared by machines of a cluster, each finding only the entries made for it.

Building an entry (:func:`build_entry`) takes a lock on the entry (one process builds, the others
wait and reuse it), builds in a temporary folder inside the cache and publishes by renaming, so an
interrupted build leaves nothing half-written; an entry whose file does not match its record (a
truncated copy, a crash between the two renames) is rebuilt. A cache folder that cannot be
written to falls back, with one warning, to a temporary folder for this process.
"""

from __future__ import annotations

import contextlib
import contextvars
import fcntl
import functools
import hashlib
import json
import os
import platform
import shutil
import subprocess
import tempfile
import time
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TypeVar

import casadi as ca

from ..errors import BrachiumWarning
from ..io.atomic import umask

CACHE = "BRACHIUM_CACHE"
"""Environment variable: the cache folder (default ``~/.cache/brachium``)."""
COMPILERS = ("gcc", "cc", "clang")
LIBRARY, FUNCTION, RECORD, LOCK = ".so", ".casadi", ".json", ".lock"
T = TypeVar("T")


class CacheWarning(BrachiumWarning):
    """The cache cannot be used as configured (read-only, corrupt entry); work goes on."""


def cache_dir() -> Path:
    """The configured cache folder (``$BRACHIUM_CACHE``, default ``~/.cache/brachium``)."""
    return Path(os.environ.get(CACHE, Path.home() / ".cache" / "brachium"))


def compiler() -> str | None:
    """The first C compiler on PATH, or None."""
    return next((c for c in COMPILERS if shutil.which(c)), None)


@functools.lru_cache(maxsize=1)
def cpu_features() -> tuple[str, ...]:
    """The instruction set compiled code is built for: the machine and, on x86-64, whether it has
    AVX2 (four-lane code needs it; nothing is compiled for a particular CPU model)."""
    machine = platform.machine()
    features = [machine]
    if machine in ("x86_64", "AMD64"):
        try:
            flags = next((line for line in Path("/proc/cpuinfo").read_text().splitlines()
                          if line.startswith("flags")), "").split()
        except OSError:
            flags = []
        features += [f for f in ("avx2",) if f in flags]
    return tuple(features)


@functools.lru_cache(maxsize=4)
def _compiler_identity(cc: str | None) -> str:
    if cc is None:
        return "no compiler"
    try:
        version = subprocess.run([cc, "--version"], capture_output=True, text=True, timeout=30)
        return f"{shutil.which(cc)}: {version.stdout.splitlines()[0] if version.stdout else ''}"
    except (OSError, subprocess.SubprocessError):
        return f"{cc}: unknown version"


@functools.lru_cache(maxsize=1)
def _generator_digest() -> str:
    """What the four-lane code generator writes (:func:`.simd.generator_fingerprint`): code
    whose source is not in its entry's key (it is keyed by the function it comes from)."""
    from .simd import generator_fingerprint

    return generator_fingerprint()


@functools.lru_cache(maxsize=1)
def source_digest() -> str:
    """A hash of brachium's own Python source: what builds the expressions compiled code comes
    from. Index records (a model → its libraries) include it, so a changed brachium never loads
    a library made by another; the libraries themselves are keyed by their content."""
    digest = hashlib.sha256()
    package = Path(__file__).resolve().parents[1]
    for source in sorted(package.rglob("*.py")):
        digest.update(source.relative_to(package).as_posix().encode())
        digest.update(source.read_bytes())
    return digest.hexdigest()[:20]


def recorded_library(stem: str) -> Path:
    """The library of the valid entry ``stem`` (``<name>_<key>``, as an index records it); a
    KeyError where it is gone or no longer matches its record."""
    name, _, key = stem.rpartition("_")
    entry = find_entry(name, key)
    if entry is None:
        raise KeyError(stem)
    return entry.path


def recalled(name: str, key: str, load: Callable[[dict], T]) -> T | None:
    """What the index record ``name_key`` describes, by ``load(record)``, where the record is
    there and every library it names is still valid (:func:`recorded_library`); else None.
    Loaded once per process and cache folder."""
    held = (str(cache_dir()), name, key)
    if held in _RECALLED:
        return _RECALLED[held]
    record = read_record(name, key)
    if record is None:
        return None
    try:
        value = load(record)
    except (KeyError, OSError, TypeError, ValueError):
        return None                            # a library gone or corrupt
    _RECALLED[held] = value
    return value


_RECALLED: dict[tuple[str, str, str], object] = {}


def remembered(name: str, key: str, load: Callable[[dict], T], build: Callable[[], tuple[T, dict]]
               ) -> T:
    """:func:`recalled`, or where the cache has nothing valid ``build()`` -> (value, record),
    the record written for later processes. ``key`` must cover everything the value depends
    on, brachium's source included (:func:`source_digest`)."""
    value = recalled(name, key, load)
    if value is not None:
        return value
    value, record = build()
    write_record(name, key, record)
    _RECALLED[(str(cache_dir()), name, key)] = value
    return value


def environment() -> dict[str, str]:
    """What every entry depends on besides its own source."""
    return {"generator": _generator_digest()[:16], "casadi": ca.__version__,
            "compiler": _compiler_identity(compiler()), "cpu": " ".join(cpu_features()),
            "libc": " ".join(platform.libc_ver())}


def environment_key() -> str:
    """The name of this environment's subfolder of the cache."""
    text = json.dumps(environment(), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def digest(*parts: str | bytes) -> str:
    """A 20-character hash of ``parts``, for an entry's name."""
    h = hashlib.sha256()
    for part in parts:
        h.update(part.encode() if isinstance(part, str) else part)
        h.update(b"\0")
    return h.hexdigest()[:20]


@dataclass(frozen=True)
class Entry:
    """One entry of the cache (a compiled library or a serialized function) and its record."""

    path: Path

    @property
    def record(self) -> Path:
        return self.path.with_suffix(RECORD)

    def valid(self) -> bool:
        """The file exists and matches its record (size and SHA-256)."""
        return _matches_record(self.path, self.record)

    def read_record(self) -> dict:
        try:
            return json.loads(self.record.read_text())
        except (OSError, ValueError):
            return {}


def find_entry(name: str, key: str, suffix: str = LIBRARY) -> Entry | None:
    """The valid entry ``name_key`` of this environment (a library, or with ``suffix``
    :data:`FUNCTION` a serialized function), in the cache or this process's fallback folder;
    None if there is none."""
    for folder in _folders():
        entry = Entry(folder / f"{name}_{key}{suffix}")
        if entry.valid():
            _used(entry.record)
            return entry
    return None


def build_entry(name: str, key: str, build: Callable[[Path], Path], what: str,
                suffix: str = LIBRARY) -> Path:
    """The file of entry ``name_key``: found, or built by ``build(tmp)`` (which writes into
    the temporary folder ``tmp`` and returns the file it made) under the entry's lock, then
    published whole. ``what`` says what is built, for messages."""
    found = find_entry(name, key, suffix)
    if found is not None:
        return found.path
    folder = _writable_folder()
    entry = Entry(folder / f"{name}_{key}{suffix}")
    with _locked(folder / f"{name}_{key}{LOCK}", what):
        if entry.valid():                          # built by another process meanwhile
            return entry.path
        if entry.path.exists():
            warnings.warn(f"cache entry {entry.path} does not match its record (truncated or "
                          f"corrupt); rebuilding it", CacheWarning, stacklevel=3)
        started = time.perf_counter()
        with tempfile.TemporaryDirectory(dir=folder, prefix=".building-") as tmp:
            built = build(Path(tmp))
            record = Path(tmp) / "record.json"
            record.write_text(json.dumps({
                "what": what, "size": built.stat().st_size, "sha256": _sha256(built),
                "seconds": round(time.perf_counter() - started, 3), "built": time.time(),
                **environment()}, indent=1))
            os.chmod(built, 0o777 & ~umask())
            os.replace(built, entry.path)
            os.replace(record, entry.record)
    return entry.path


SIMPLIFIED = "_simplified"
"""Name suffix of a remembered function saved with its common subexpressions eliminated."""

_simplifying = contextvars.ContextVar("brachium_simplifying", default=False)


@contextlib.contextmanager
def simplifying(on: bool = True) -> Iterator[None]:
    """Within (where ``on``): :func:`remembered_function` saves what it builds or finds
    unsimplified with its common subexpressions eliminated, in place of the plain entry. For
    runs on compiled code, whose users have paid for speed: the elimination costs more than it
    saves in one run (MoBL-ARMS's path-repair candidates: 6.5 s to save 0.3 s a load)."""
    token = _simplifying.set(on)
    try:
        yield
    finally:
        _simplifying.reset(token)


def remembered_function(name: str, key: str, build: Callable[[], ca.Function], what: str,
                        simplify: bool = False) -> ca.Function:
    """A CasADi function kept serialized in the cache as entry ``name_key``: loaded (a few ms)
    where it is there, else ``build()`` and saved. For functions that are slow to build but
    not worth compiling (a model's path-repair candidates); ``key`` must cover everything the
    function depends on, brachium's source included (:func:`source_digest`). ``simplify``: an SX
    function saved as built, and simplified (:func:`simplifying`) once a run on compiled code
    asks for it; a simplified entry is taken wherever there is one."""
    if simplify and (found := find_entry(name + SIMPLIFIED, key, FUNCTION)) is not None:
        return ca.Function.load(str(found.path))
    if not (simplify and _simplifying.get()):
        return ca.Function.load(str(build_entry(name, key, _saver(build), what, FUNCTION)))
    plain = find_entry(name, key, FUNCTION)
    source = (lambda: ca.Function.load(str(plain.path))) if plain is not None else build
    path = build_entry(name + SIMPLIFIED, key, _saver(lambda: simplified(source())),
                       f"{what} (simplified)", FUNCTION)
    if plain is not None:
        for stale in (plain.path, plain.record):
            stale.unlink(missing_ok=True)
    return ca.Function.load(str(path))


def _saver(build: Callable[[], ca.Function]) -> Callable[[Path], Path]:
    def save(tmp: Path) -> Path:
        target = tmp / f"function{FUNCTION}"
        build().save(str(target))
        return target

    return save


def simplified(fn: ca.Function) -> ca.Function:
    """The SX function ``fn`` with its common subexpressions eliminated (the same numbers)."""
    inputs = fn.sx_in()
    return ca.Function(fn.name(), inputs, fn.call(inputs), fn.name_in(), fn.name_out(),
                       {"cse": True})


def write_record(name: str, key: str, data: dict) -> None:
    """A small JSON entry (an index of other entries), written atomically (to this process's
    fallback folder where the cache cannot be written)."""
    folder = _writable_folder()
    target = folder / f"{name}_{key}{RECORD}"
    with tempfile.NamedTemporaryFile("w", dir=folder, prefix=".writing-", delete=False) as out:
        json.dump(data, out)
    os.replace(out.name, target)


def read_record(name: str, key: str) -> dict | None:
    """The JSON entry written by :func:`write_record`, or None."""
    for folder in _folders():
        path = folder / f"{name}_{key}{RECORD}"
        try:
            record = json.loads(path.read_text())
            _used(path)
            return record
        except FileNotFoundError:
            continue
        except (OSError, ValueError):
            return None
    return None


def entries(root: Path | None = None) -> list[tuple[str, Path, dict]]:
    """Every entry (library or serialized function) under the cache: (environment key, path,
    record)."""
    root = root or cache_dir()
    found = []
    for path in sorted([*root.glob(f"*/*{LIBRARY}"), *root.glob(f"*/*{FUNCTION}")]):
        found.append((path.parent.name, path, Entry(path).read_record()))
    return found


def clear(root: Path | None = None) -> int:
    """Remove every environment folder of the cache (and files of the old flat layout); returns
    the bytes freed."""
    root = root or cache_dir()
    freed = 0
    if not root.exists():
        return 0
    for path in root.iterdir():
        freed += _size(path)
        if path.is_dir():
            shutil.rmtree(path, ignore_errors=True)
        else:
            path.unlink(missing_ok=True)
    return freed


USE_MARK = 24 * 3600
"""Seconds after which a use of an entry is marked again (its record's modification time)."""


def _used(record: Path) -> None:
    """Mark the entry of ``record`` as used now (at most once a day; not in a read-only cache),
    for :func:`prune`."""
    try:
        if time.time() - record.stat().st_mtime > USE_MARK:
            os.utime(record)
    except OSError:
        pass


def unused(days: float, root: Path | None = None) -> list[Path]:
    """The records of the entries not used for ``days`` days (what :func:`prune` removes)."""
    cutoff = time.time() - days * 24 * 3600
    found = []
    for record in sorted((root or cache_dir()).glob(f"*/*{RECORD}")):
        try:
            if record.stat().st_mtime < cutoff:
                found.append(record)
        except OSError:
            continue
    return found


def entry_files(record: Path) -> list[Path]:
    """The files of the entry whose record is ``record``: its library or serialized function,
    its lock and the record itself (those that exist)."""
    files = [record.with_suffix(s) for s in (LIBRARY, FUNCTION, LOCK)] + [record]
    return [f for f in files if f.exists()]


def prune(days: float, root: Path | None = None) -> tuple[int, int]:
    """Remove the entries (libraries, serialized functions, index records, with their records
    and locks) not used for ``days`` days, and build folders left by a killed process; returns
    (entries removed, bytes freed). A process that still needs a removed entry builds it
    again."""
    root = root or cache_dir()
    removed = freed = 0
    for record in unused(days, root):
        files = entry_files(record)
        freed += sum(_size(f) for f in files)
        for f in files:
            f.unlink(missing_ok=True)
        removed += 1
    for folder in root.glob("*/.building-*"):
        if folder.stat().st_mtime < time.time() - USE_MARK:
            freed += _size(folder)
            shutil.rmtree(folder, ignore_errors=True)
    return removed, freed


def _size(path: Path) -> int:
    if path.is_file():
        return path.stat().st_size
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())


def _folders() -> list[Path]:
    folders = [cache_dir() / environment_key()]
    if _FALLBACK:
        folders.append(_FALLBACK[0])
    return folders


_FALLBACK: list[Path] = []


def _writable_folder() -> Path:
    """This environment's folder of the cache, created; where it cannot be written, a temporary
    folder for this process (one warning)."""
    folder = cache_dir() / environment_key()
    if _can_write(folder):
        return folder
    if not _FALLBACK:
        _FALLBACK.append(Path(tempfile.mkdtemp(prefix="brachium-cache-")))
        warnings.warn(f"the cache folder {cache_dir()} cannot be written to; compiled code is "
                      f"kept in {_FALLBACK[0]} for this process only (set {CACHE} to a writable "
                      f"folder)", CacheWarning, stacklevel=4)
    return _FALLBACK[0]


def _can_write(folder: Path) -> bool:
    """``folder`` exists (made here if need be) and this process may write in it."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return os.access(folder, os.W_OK)


@contextlib.contextmanager
def _locked(path: Path, what: str) -> Iterator[None]:
    """An exclusive lock on ``path`` (flock: released if the holder dies); says so while waiting
    for another process."""
    from .progress import note

    with open(path, "a") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            note(f"waiting for another process building {what}")
            fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def _matches_record(path: Path, record: Path) -> bool:
    try:
        data = json.loads(record.read_text())
        if path.stat().st_size != data.get("size"):
            return False
    except (OSError, ValueError):
        return False
    return _verified(path, data.get("sha256"), path.stat().st_mtime_ns)


@functools.lru_cache(maxsize=1024)
def _verified(path: Path, sha256: str | None, mtime_ns: int) -> bool:
    """The file's SHA-256 is the recorded one (checked once per process and file version)."""
    return sha256 is not None and _sha256(path) == sha256


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as data:
        for block in iter(lambda: data.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()
