"""What a command leaves on disk: a folder never mixes two runs, a failed or interrupted run
leaves the earlier results as they were, Ctrl-C ends a command with 130 and one line, and an
output folder that cannot be written is refused before any work."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from brachium.cli.main import app
from brachium.io.atomic import MANIFEST

from .test_cli_corpus import resolve


def run(files, *args, out: Path):
    result = CliRunner().invoke(app, [resolve(a, files, out) for a in args])
    assert "Traceback" not in result.output, result.output
    return result


def snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


def test_a_rerun_removes_what_it_no_longer_writes_and_keeps_the_users_files(corpus_files, tmp_path):
    """EALS writes emg_forces.*; an SLS run into the same folder afterwards removes them, keeps a
    file the user put there, and leaves the same tables as an SLS run into a fresh folder."""
    out = tmp_path / "so"
    eals = run(corpus_files, "so", "{arm26}", "{mot}", "--emg", "{emg}", "-o", str(out), out=tmp_path)
    assert eals.exit_code == 0, eals.output
    assert (out / "emg_forces.sto").is_file()
    (out / "notes.txt").write_text("mine")
    sls = run(corpus_files, "so", "{arm26}", "{mot}", "-o", str(out), out=tmp_path)
    fresh = run(corpus_files, "so", "{arm26}", "{mot}", "-o", str(tmp_path / "fresh"), out=tmp_path)
    assert sls.exit_code == 0 and fresh.exit_code == 0
    names = {p.name for p in out.iterdir()}
    assert not any(n.startswith("emg_forces") for n in names), names
    assert (out / "notes.txt").read_text() == "mine"
    ours = {k: v for k, v in snapshot(out).items() if k != "notes.txt" and not k.endswith(".png")}
    theirs = {k: v for k, v in snapshot(tmp_path / "fresh").items() if not k.endswith(".png")}
    assert ours.keys() == theirs.keys() and MANIFEST in ours
    for name in ours:
        if name != MANIFEST:
            assert ours[name] == theirs[name], name
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]      # nothing left


def test_a_failure_while_writing_leaves_the_earlier_results(corpus_files, tmp_path, monkeypatch):
    """A run that fails while writing its figures (after its tables): the folder holds the
    earlier run's files byte for byte, and no temporary folder is left beside it."""
    out = tmp_path / "so"
    first = run(corpus_files, "so", "{arm26}", "{mot}", "-o", str(out), out=tmp_path)
    assert first.exit_code == 0, first.output
    before = snapshot(out)

    def broken(*args, **kwargs):
        raise OSError(28, "No space left on device", str(out / "forces.png"))

    monkeypatch.setattr("brachium.load_sharing.report.plot_panels", broken)
    second = run(corpus_files, "so", "{arm26}", "{mot}", "--reserves", "5", "-o", str(out),
                 out=tmp_path)
    assert second.exit_code == 4, second.output
    assert second.output.strip().endswith("forces.png: No space left on device")
    assert snapshot(out) == before
    assert [p.name for p in tmp_path.iterdir()] == ["so"]


def _brachium(*args, **options) -> subprocess.Popen:
    """``python -m brachium ARGS`` with Ctrl-C as a terminal delivers it: SIGINT at its default
    even where this test runs as a background job (which inherits SIGINT ignored)."""
    return subprocess.Popen([sys.executable, "-m", "brachium", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, preexec_fn=_default_sigint,
                            **options)


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize("stage", ["python", "ipopt"])
def test_ctrl_c_ends_the_command_with_130_and_one_line(tmp_path, stage):
    """Ctrl-C during ``brachium demo``'s protocols (Python), and 8 s into a 30 s ``brachium
    ballistic`` (inside IPOPT's compiled solve, which reports the interrupt as its own stop and
    returns): exit 130 within a few seconds, one error line, no traceback, no output folder."""
    out = tmp_path / "results"
    if stage == "python":
        process = _brachium("demo", "-o", str(out))
        seen, deadline = "", time.time() + 240
        while "[2/4]" not in seen and time.time() < deadline:
            line = process.stdout.readline()
            if not line:
                break
            seen += line
        assert "[2/4]" in seen, seen
        time.sleep(0.5)
    else:
        process = _brachium("ballistic", "ejc", "--nodes", "120", "-o", str(out))
        time.sleep(8.0)
        assert process.poll() is None
    sent = time.time()
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=30)
    assert process.returncode == 130, stderr
    assert time.time() - sent < 10
    assert "Traceback" not in stderr
    errors = [line for line in stderr.splitlines() if line.startswith("error: ")]
    assert len(errors) == 1 and "interrupted" in errors[0], stderr
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


def test_an_output_folder_that_cannot_be_written_is_refused_before_any_work(corpus_files,
                                                                           tmp_path, monkeypatch):
    """/proc/sys cannot be written by anyone, root included: exit 2 with one line naming it,
    before the motion is read or the model compiled."""
    monkeypatch.setattr("brachium.load_sharing.static_optimization", _must_not_run)
    result = run(corpus_files, "so", "{arm26}", "{mot}", "-o", "/proc/sys/brachium/so", out=tmp_path)
    assert result.exit_code == 2, result.output
    assert result.output.strip() == ("error: --output /proc/sys/brachium/so: cannot write in "
                                     "/proc/sys (permission denied)")


def test_a_write_refused_by_the_file_system_is_one_line(corpus_files, tmp_path):
    """/sys passes the permission check for root but refuses the write itself: one line naming
    the path, exit 4 (for other users the check refuses it first: exit 2)."""
    result = run(corpus_files, "id", "{arm26}", "{mot}", "-o", "/sys/brachium-id.sto", out=tmp_path)
    assert result.exit_code == (4 if os.geteuid() == 0 else 2), result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "/sys" in lines[0], lines


def _must_not_run(*args, **kwargs):
    raise AssertionError("static optimization ran before the output folder was checked")
