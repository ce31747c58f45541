"""Every Python case of the corpus (``api_cases.py``): a brachium error naming the culprit in one
line, or a value that agrees with its oracle; never another exception type, never a hang."""

from __future__ import annotations

import pytest

from .api_cases import CASES, Returns
from .conftest import time_limit
from .oracles import Context


@pytest.mark.parametrize("name, call, expect", CASES, ids=[c[0] for c in CASES])
def test_case(name, call, expect, corpus_files, oracles, tmp_path):
    context = Context(corpus_files, tmp_path / "out", oracles)
    with time_limit():
        if isinstance(expect, Returns):
            expect.check(call(context), context)
            return
        with pytest.raises(Exception) as caught:
            call(context)
    expect.check_error(caught.value)
