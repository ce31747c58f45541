"""The command line's one error path: every subcommand runs inside :func:`handled`, which turns
brachium's errors, OS errors and interrupts into one line on stderr and a documented exit code,
and prints each warning as one line (repeats summarised).

Exit codes (``brachium --help`` lists them):

====  ==========================================================================================
0     done
1     done, but not everything succeeded (failed frames, an integration that stopped early,
      fibres that did not equilibrate): the results are written and the message says which
2     bad input: a file, option, column, frame or model element (named in the message)
3     a numerical method failed on valid input (nothing written)
4     a file could not be read or written (permissions, disk full)
70    an internal error: a bug in brachium (``BRACHIUM_DEBUG=1`` shows the traceback)
130   interrupted (Ctrl-C): nothing half-written, earlier results left as they were
====  ==========================================================================================
"""

from __future__ import annotations

import contextlib
import functools
import os
import re
import warnings
from collections import Counter
from collections.abc import Callable, Iterator

import typer

from ..errors import BrachiumError, InputError, SolverError
from .interrupt import interrupt_guard

DONE, PARTIAL, BAD_INPUT, SOLVER_FAILED, FILE_ERROR, INTERNAL, INTERRUPTED = 0, 1, 2, 3, 4, 70, 130
EXIT_CODES = {DONE: "done", PARTIAL: "done, not everything succeeded (results written)",
              BAD_INPUT: "bad input (named in the message)",
              SOLVER_FAILED: "a numerical method failed", FILE_ERROR: "a file could not be read "
              "or written", INTERNAL: "internal error (a bug; BRACHIUM_DEBUG=1 shows it)",
              INTERRUPTED: "interrupted (Ctrl-C), nothing half-written"}
REPEATS_SHOWN = 3
"""Warnings of one kind (the same text but for its numbers) printed before the rest are
summarised."""
DEBUG = "BRACHIUM_DEBUG"


def fail(message: str, code: int = BAD_INPUT):
    """Print ``error: message`` (one line) on stderr and exit with ``code``."""
    typer.echo(f"error: {one_line(message)}", err=True)
    raise typer.Exit(code)


def one_line(text: str) -> str:
    return " ".join(str(text).split())


def handled(command: Callable) -> Callable:
    """``command`` with the one error path (see the module docstring)."""

    @functools.wraps(command)
    def run(*args, **kwargs):
        with warnings_as_lines(), interrupt_guard() as interrupted:
            try:
                value = command(*args, **kwargs)
                if interrupted.is_set():           # a compiled solver swallowed Ctrl-C
                    raise KeyboardInterrupt
                return value
            except typer.Exit as done:
                if interrupted.is_set() and done.exit_code != INTERRUPTED:
                    fail("interrupted; nothing half-written, earlier results left as they "
                         "were", INTERRUPTED)
                raise
            except KeyboardInterrupt:
                fail("interrupted; nothing half-written, earlier results left as they were",
                     INTERRUPTED)
            except SolverError as err:
                fail(str(err), SOLVER_FAILED)
            except BrachiumError as err:
                fail(str(err), BAD_INPUT)
            except OSError as err:
                fail(_os_message(err), FILE_ERROR)
            except Exception as err:  # noqa: BLE001  (the last line of defence: no traceback)
                if os.environ.get(DEBUG):
                    raise
                fail(f"internal error ({type(err).__name__}: {err}); this is a bug in brachium, "
                     f"please report it (set {DEBUG}=1 for the traceback)", INTERNAL)

    return run


def command(app: typer.Typer, name: str | None = None):
    """``app.command(name)`` for a function run inside :func:`handled`."""
    return lambda function: app.command(name)(handled(function))


def _os_message(err: OSError) -> str:
    where = err.filename or ""
    reason = err.strerror or str(err)
    return f"{where}: {reason}" if where else reason


def parse_assignments(items: list[str], option: str, unit: str = "degrees"
                      ) -> dict[str, float]:
    """``NAME=VALUE`` items of a repeatable option (e.g. ``--set elbow=90``) as a dict."""
    parsed = {}
    for item in items:
        name, sep, value = item.partition("=")
        try:
            number = float(value)
        except ValueError:
            number = None
        if not sep or not name.strip() or number is None:
            raise InputError(f"{option} '{item}': expected NAME=VALUE ({unit}), e.g. "
                             f"{option} r_shoulder_elev=45")
        parsed[name.strip()] = number
    return parsed


@contextlib.contextmanager
def warnings_as_lines() -> Iterator[None]:
    """Print each warning as ``warning: <text>`` on one line; after :data:`REPEATS_SHOWN` of one
    kind, count the rest and say how many at the end."""
    seen: Counter[str] = Counter()
    first: dict[str, str] = {}

    def show(message, category, filename, lineno, file=None, line=None):
        text = one_line(message)
        kind = re.sub(r"\d+(\.\d+)?(e[-+]?\d+)?", "#", text)
        seen[kind] += 1
        first.setdefault(kind, text)
        if seen[kind] <= REPEATS_SHOWN:
            typer.echo(f"warning: {text}", err=True)

    with warnings.catch_warnings():
        warnings.simplefilter("always", UserWarning)     # brachium's and OsimWarning: count all
        warnings.showwarning = show
        try:
            yield
        finally:
            for kind, count in seen.items():
                if count > REPEATS_SHOWN:
                    typer.echo(f"warning: {count - REPEATS_SHOWN} more like "
                               f"'{first[kind][:80]}'", err=True)
