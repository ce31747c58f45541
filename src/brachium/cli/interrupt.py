"""Ctrl-C that always ends a command, promptly and cleanly.

Python handles SIGINT only between bytecodes, so a long call into compiled code (an IPOPT solve,
a CVODES run) would hold it back, and a compiled library that reports the interrupt as its own
error could let the command carry on. The guard watches for the signal on a second thread
(``signal.set_wakeup_fd``: the interpreter's C handler writes to it at once); if the command has
not ended :data:`GRACE` seconds after Ctrl-C, the watcher removes the temporary files being
written (``io.atomic.PENDING``), says so and exits with 130. Finished results are never touched:
files are only ever renamed into place whole.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import socket
import sys
import threading
from collections.abc import Iterator
from pathlib import Path

from ..io.atomic import INTERRUPTED, PENDING

GRACE = 2.0     # s from Ctrl-C to a forced exit where the command has not ended by itself
EXIT_INTERRUPTED = 130


@contextlib.contextmanager
def interrupt_guard() -> Iterator[threading.Event]:
    """Within the block, Ctrl-C ends the process within :data:`GRACE` s (main thread only);
    yields :data:`~brachium.io.atomic.INTERRUPTED`, set from the moment Ctrl-C arrives, so a
    command that carries on (a compiled solver may swallow the interrupt) is still ended as
    interrupted, and nothing is renamed into place after it."""
    INTERRUPTED.clear()
    if threading.current_thread() is not threading.main_thread():
        yield INTERRUPTED
        return
    reader, writer = socket.socketpair()
    writer.setblocking(False)
    try:
        previous = signal.set_wakeup_fd(writer.fileno(), warn_on_full_buffer=False)
    except ValueError:                   # not the main interpreter
        reader.close(), writer.close()
        yield INTERRUPTED
        return
    done = threading.Event()
    watcher = threading.Thread(target=_watch, args=(reader, done), daemon=True)
    watcher.start()
    hook, sys.unraisablehook = sys.unraisablehook, _quiet_interrupt(sys.unraisablehook)
    try:
        yield INTERRUPTED
    finally:
        done.set()
        sys.unraisablehook = hook
        signal.set_wakeup_fd(previous)
        with contextlib.suppress(OSError):
            writer.send(b"\0")           # wakes the watcher, which then sees ``done``
        watcher.join(1.0)
        reader.close(), writer.close()


def _quiet_interrupt(hook):
    """``sys.unraisablehook`` that says nothing of a Ctrl-C raised where Python cannot pass it
    on (a weakref callback, a destructor): the interrupt is already recorded, and the watcher
    ends the command; anything else goes to ``hook``."""
    def quiet(unraisable):
        if not isinstance(unraisable.exc_value, KeyboardInterrupt):
            hook(unraisable)
    return quiet


def _watch(reader: socket.socket, done: threading.Event) -> None:
    while not done.is_set():
        try:
            data = reader.recv(64)
        except OSError:
            return
        if done.is_set() or not data:
            return
        if signal.SIGINT not in data:
            continue
        INTERRUPTED.set()
        if not done.wait(GRACE):
            _remove_pending()
            sys.stderr.write("error: interrupted; nothing half-written, earlier results left "
                             "as they were\n")
            sys.stderr.flush()
            os._exit(EXIT_INTERRUPTED)


def _remove_pending() -> None:
    for path in list(PENDING):
        if Path(path).is_dir():
            shutil.rmtree(path, ignore_errors=True)
        else:
            Path(path).unlink(missing_ok=True)
