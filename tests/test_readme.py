"""The Python examples of the README and the user guide run as written: as from the repository's
root, in a scratch folder (so files they write stay out of the repository)."""

import re

import pytest

from .conftest import REPO


@pytest.mark.parametrize("page", ["README.md", "docs/guide.md", "docs/compiled-code.md"])
def test_python_examples_run(page, reference, monkeypatch, tmp_path):
    text = (REPO / page).read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, f"{page} has no python example"
    monkeypatch.chdir(tmp_path)
    for block in blocks:
        exec(compile(block.replace("../shared/reference", str(reference)), page, "exec"), {})
