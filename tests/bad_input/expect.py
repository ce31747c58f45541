"""What a corpus case expects: a clear one-line error naming the culprit, or a right answer
checked against an oracle (a clean run of the same work, OpenSim's own outputs, the model)."""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field

INTERNAL = 70


@dataclass(frozen=True)
class Fails:
    """Exit ``code`` with one line ``error: ...`` matching every pattern (case-sensitive
    regular expressions: the culprit's name, line, frame or value)."""

    code: int
    patterns: tuple[str, ...]

    def check(self, result, context) -> None:
        text = result.output
        assert "Traceback" not in text, text
        errors = [line for line in text.splitlines() if line.startswith("error: ")]
        assert result.exit_code == self.code, f"exit {result.exit_code}, expected {self.code}:\n{text}"
        assert len(errors) == 1, f"expected one error line:\n{text}"
        for pattern in self.patterns:
            assert re.search(pattern, errors[0]), f"{pattern!r} not in {errors[0]!r}"


def fails(code: int, *patterns: str) -> Fails:
    return Fails(code, patterns)


@dataclass(frozen=True)
class Works:
    """Exit ``code`` (0: done) and every ``check(result, context)`` holds; warnings, if any,
    are one line each and match ``warns`` where given."""

    checks: tuple[Callable, ...] = ()
    code: int = 0
    warns: tuple[str, ...] = field(default=())

    def check(self, result, context) -> None:
        text = result.output
        assert "Traceback" not in text, text
        assert result.exit_code == self.code, f"exit {result.exit_code}, expected {self.code}:\n{text}"
        warnings = [line for line in text.splitlines() if line.startswith("warning: ")]
        for pattern in self.warns:
            assert any(re.search(pattern, w) for w in warnings), f"no warning {pattern!r}:\n{text}"
        for check in self.checks:
            check(result, context)


def works(*checks: Callable, code: int = 0, warns: tuple[str, ...] = ()) -> Works:
    return Works(checks, code, warns)


@dataclass(frozen=True)
class Raises:
    """An API call raises ``error`` (a brachium error type) whose message matches every
    pattern, on one line."""

    error: type
    patterns: tuple[str, ...]

    def check_error(self, err: BaseException) -> None:
        assert isinstance(err, self.error), f"{type(err).__name__}: {err}"
        message = str(err)
        assert "\n" not in message.strip(), message
        for pattern in self.patterns:
            assert re.search(pattern, message), f"{pattern!r} not in {message!r}"


def raises(error: type, *patterns: str) -> Raises:
    return Raises(error, patterns)
