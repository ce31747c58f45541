"""The documentation: every public name documented and on the API page; the site builds
strictly (broken links and references fail) and renders in a real browser.

The site test needs the docs extra (``pip install -e ".[docs]"``) and Chromium (Debian's
``chromium``); it skips without them and fails instead under BRACHIUM_REQUIRE_DOCS=1
(set by .ci/run)."""

from __future__ import annotations

import inspect
import shutil
import subprocess
import sys

import numpy as np
import pytest

import brachium

from .conftest import REPO, _skip_or_fail

FLAG = "BRACHIUM_REQUIRE_DOCS"
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                  "--no-first-run", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync", "--hide-scrollbars"]


def _public_members(cls) -> list[str]:
    return [name for name, value in vars(cls).items() if not name.startswith("_")
            and (inspect.isfunction(value) or isinstance(value, property | classmethod |
                                                         staticmethod))]


def test_every_public_name_has_a_docstring():
    """What interrogate counts, for brachium.__all__: each function and class, and each public
    method and property a public class defines."""
    missing = []
    for name in brachium.__all__:
        obj = getattr(brachium, name)
        if not isinstance(obj, dict) and not inspect.getdoc(obj):
            missing.append(name)
        if inspect.isclass(obj):
            missing += [f"{name}.{member}" for member in _public_members(obj)
                        if not inspect.getdoc(getattr(obj, member))]
    assert not missing, f"no docstring: {missing}"


def test_every_public_name_is_on_the_api_page():
    page = (REPO / "docs" / "reference" / "api.md").read_text()
    absent = [name for name in brachium.__all__ if f"::: brachium.{name}\n" not in page]
    assert not absent, f"not in docs/reference/api.md: {absent}"


def test_the_validation_table_is_what_the_tests_measured():
    """docs/validation.md's table is rendered from tests/validation/measured.json, whose every
    row names a test that exists (the tests themselves check their rows' tolerances)."""
    import importlib.util
    import json
    import re

    spec = importlib.util.spec_from_file_location("evidence", REPO / "docs" / "evidence.py")
    evidence = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(evidence)
    page = (REPO / "docs" / "validation.md").read_text()
    assert page == evidence.rendered(page), "run python docs/evidence.py"
    for row in json.loads(evidence.RECORD.read_text())["rows"]:
        path, name = row["test"].split("::")
        function = name.split("[")[0]
        assert re.search(rf"^def {function}\(", (REPO / path).read_text(), re.M), row["test"]


def test_the_citation_names_this_version():
    import re

    text = (REPO / "CITATION.cff").read_text()
    assert re.search(r"^version: (\S+)$", text, re.M).group(1) == brachium.__version__


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    try:
        import mkdocs  # noqa: F401
        import mkdocstrings  # noqa: F401
    except ImportError:
        _skip_or_fail(FLAG, 'mkdocs not installed (pip install -e ".[docs]")')
    out = tmp_path_factory.mktemp("docs") / "site"
    done = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(out)],
                          cwd=REPO, capture_output=True, text=True, timeout=600,
                          env={**__import__("os").environ, "NO_MKDOCS_2_WARNING": "1"})
    assert done.returncode == 0, done.stderr[-3000:]
    return out


def test_the_site_builds_strictly(site):
    for page in ("index.html", "tutorials/seed001-load-sharing.html", "reference/api.html",
                 "reference/cli.html", "changelog.html"):
        assert (site / page).is_file(), page
    api = (site / "reference" / "api.html").read_text()
    assert "static_optimization" in api and "Glenoid" in api
    cli = (site / "reference" / "cli.html").read_text()
    assert "brachium so" in cli and "--output" in cli


def _screenshot(page, target, tmp_path):
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        _skip_or_fail(FLAG, "no Chromium (apt install chromium)")
    done = subprocess.run([browser, *CHROMIUM_FLAGS, f"--user-data-dir={tmp_path / 'profile'}",
                           "--window-size=1280,2400", f"--screenshot={target}", page.as_uri()],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and target.is_file(), done.stderr[-2000:]
    import matplotlib.image

    return matplotlib.image.imread(target)[:, :, :3]


def test_the_site_renders_text_and_figures_in_chromium(site, tmp_path):
    """Screenshots (kept in the build folder, screenshots/): the home page shows text and its
    figure; a tutorial page shows its first figure (the biceps' line in matplotlib's purple,
    #9467bd, which nothing else on the page has)."""
    shots = site / "screenshots"
    shots.mkdir()
    home = _screenshot(site / "index.html", shots / "home.png", tmp_path)
    tutorial = _screenshot(site / "tutorials" / "moment-arms-and-strength.html",
                           shots / "tutorial.png", tmp_path)
    for image in (home, tutorial):
        dark = (image.mean(axis=2) < 0.35).mean()
        assert 0.005 < dark < 0.5, f"text fraction {dark:.4f}"       # neither blank nor black
    purple = np.abs(tutorial - np.array([0x94, 0x67, 0xbd]) / 255).max(axis=2) < 0.06
    assert purple.sum() > 300, f"{purple.sum()} pixels of the figure's purple"
