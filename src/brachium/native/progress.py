"""Lines on stderr while native code is built: nothing for a build under two seconds; past that,
what is being built and an estimate, updated in place on a terminal, and the time it took.

``BRACHIUM_QUIET=1`` silences them."""

from __future__ import annotations

import os
import sys
import threading
import time

QUIET = "BRACHIUM_QUIET"
ANNOUNCE_AFTER = 2.0    # s: a build quicker than this says nothing


def _quiet() -> bool:
    return os.environ.get(QUIET, "") not in ("", "0")


def note(text: str) -> None:
    """One line on stderr, ``brachium: text``."""
    if not _quiet():
        print(f"brachium: {text}", file=sys.stderr, flush=True)


def duration(seconds: float) -> str:
    """``seconds`` for people: 8 s, 3.5 min."""
    return f"{seconds:.0f} s" if seconds < 90 else f"{seconds / 60:.1f} min"


class Build:
    """A build of ``what``, expected to take ``estimate`` s (None: unknown), whose result the
    cache keeps (``cached``): a context manager whose :meth:`step` reports progress (done of
    total parts)."""

    def __init__(self, what: str, estimate: float | None = None, cached: bool = True):
        self.what, self.estimate, self.cached = what, estimate, cached
        self.started = time.perf_counter()
        self.announced = False
        self.done, self.total = 0, 0
        self._lock = threading.Lock()
        self._timer = threading.Timer(ANNOUNCE_AFTER, self._announce)
        self._timer.daemon = True

    def __enter__(self) -> Build:
        self.started = time.perf_counter()
        self._timer.start()
        return self

    def __exit__(self, kind, value, traceback) -> None:
        self._timer.cancel()
        with self._lock:
            if self.announced:
                self._end_line()
                outcome = "built" if kind is None else "stopped building"
                note(f"{outcome} {self.what} in {duration(time.perf_counter() - self.started)}"
                     + ("; kept in the cache" if kind is None and self.cached else ""))

    def step(self, done: int, total: int) -> None:
        """``done`` of ``total`` parts are built."""
        with self._lock:
            self.done, self.total = done, total
            if self.announced and _terminal():
                self._redraw()

    def _announce(self) -> None:
        with self._lock:
            if _quiet():
                return
            self.announced = True
            about = f", about {duration(self.estimate)} in all" if self.estimate else ""
            note(f"building {self.what}{about}"
                 + (" (once: the result is cached)" if self.cached else ""))
            if _terminal():
                self._redraw()

    def _redraw(self) -> None:
        if not self.total:
            return
        elapsed = time.perf_counter() - self.started
        left = elapsed / max(self.done, 1) * (self.total - self.done) if self.done else None
        width = 30
        filled = width * self.done // self.total
        bar = "#" * filled + "-" * (width - filled)
        tail = f", {duration(left)} left" if left is not None else ""
        print(f"\r  [{bar}] {self.done}/{self.total}{tail}   ", end="", file=sys.stderr,
              flush=True)

    def _end_line(self) -> None:
        if _terminal() and self.total:
            print(file=sys.stderr, flush=True)


def _terminal() -> bool:
    return sys.stderr.isatty()
