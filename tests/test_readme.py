"""The Python examples of the README and the user guide run as written (from the repository
root)."""

import re

import pytest

from .conftest import REPO


@pytest.mark.parametrize("page", ["README.md", "docs/guide.md", "docs/compiled-code.md"])
def test_python_examples_run(page, reference, monkeypatch):
    text = (REPO / page).read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, f"{page} has no python example"
    monkeypatch.chdir(REPO)
    for block in blocks:
        exec(compile(block, page, "exec"), {})
