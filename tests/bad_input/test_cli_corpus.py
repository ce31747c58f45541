"""Every command-line case of the corpus (``cli_cases.py``): a one-line error naming the culprit
with the documented exit code, or a right answer against its oracle; never a traceback or an
internal error, never a hang."""

from __future__ import annotations

import re

import pytest
from typer.testing import CliRunner

from brachium.cli.main import app

from .cli_cases import CASES
from .conftest import time_limit
from .oracles import Context

PLACEHOLDER = re.compile(r"\{(\w+)\}")


def resolve(argument: str, files, out) -> str:
    def value(match):
        name = match[1]
        return str(out) if name == "out" else files[name]
    return PLACEHOLDER.sub(value, argument)


@pytest.mark.parametrize("name, args, expect", CASES, ids=[c[0] for c in CASES])
def test_case(name, args, expect, corpus_files, oracles, tmp_path):
    out = tmp_path / "out"
    command = [resolve(a, corpus_files, out) for a in args]
    with time_limit():
        result = CliRunner().invoke(app, command)
    assert not isinstance(result.exception, Exception) or isinstance(result.exception, SystemExit), \
        f"{type(result.exception).__name__}: {result.exception}\n{result.output}"
    expect.check(result, Context(corpus_files, out, oracles))


def test_corpus_size():
    """The README states the corpus's size; it holds at least 300 cases in all."""
    from .api_cases import CASES as API

    assert len(CASES) + len(API) >= 300
