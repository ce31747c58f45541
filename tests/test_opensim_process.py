"""OpenSim 4.6 and brachium in one Python process (brachium.opensim_compat): on a copy of the
installed opensim package (the installation itself is not touched), both import orders fail
before the fix and work after it: OpenSim's muscle lengths equal brachium's in that process, and
Moco's CasADi solver solves a problem with a known optimum. Undo puts the names back."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from brachium import opensim_compat

from .conftest import REPO

ORDERS = ("import brachium\nimport opensim", "import opensim\nimport brachium")

WORK = """
import numpy as np
model = opensim.Model({model!r})
state = model.initSystem()          # arm26's default pose: both coordinates 0
theirs = [model.getMuscles().get(i).getLength(state) for i in range(model.getMuscles().getSize())]
ours_model = brachium.load_model({model!r})
ours = brachium.muscle_tendon_lengths(ours_model, [[0.0] * len(ours_model.coordinates)])[0]
assert np.max(np.abs(np.array(theirs) - ours)) < 1e-6, (theirs, ours)   # 2.7e-9 m: TRIlong's wrap
# Moco's CasADi solver: a 2 kg mass moved 1 m in 1 s from rest to rest, least squared force:
# u = m (6 - 12 t), so the integral of u^2 is 48 N^2 s.
slide = opensim.Model()
body = opensim.Body("b", 2.0, opensim.Vec3(0), opensim.Inertia(0))
slide.addBody(body)
joint = opensim.SliderJoint("s", slide.getGround(), body)
joint.updCoordinate().setName("x")
slide.addJoint(joint)
force = opensim.CoordinateActuator()
force.setCoordinate(joint.updCoordinate())
force.setName("a")
force.setOptimalForce(1)
slide.addForce(force)
slide.finalizeConnections()
study = opensim.MocoStudy()
problem = study.updProblem()
problem.setModel(slide)
problem.setTimeBounds(0, 1.0)
problem.setStateInfo("/jointset/s/x/value", [-5, 5], 0, 1)
problem.setStateInfo("/jointset/s/x/speed", [-50, 50], 0, 0)
problem.setControlInfo("/forceset/a", [-50, 50])
problem.addGoal(opensim.MocoControlGoal())
solver = study.initCasADiSolver()
solver.set_num_mesh_intervals(20)
solver.set_verbosity(0)
solution = study.solve()
assert solution.success() and abs(solution.getObjective() - 48) < 1e-6, solution.getObjective()
print("same process: ok")
"""


@pytest.fixture
def opensim_copy(opensim_python, tmp_path) -> Path:
    """A folder on sys.path holding the installed opensim package as symlinks to its files
    (what the fix rewrites becomes a real file; the installation stays as it is)."""
    installed = opensim_compat.opensim_folder()
    opensim_compat._patchelf()                    # the opensim extra brings it
    site = tmp_path / "site"
    (site / "opensim").mkdir(parents=True)
    for path in installed.iterdir():
        if path.is_file():
            (site / "opensim" / path.name).symlink_to(path)
    libs = installed.parent / "opensim.libs"
    if libs.exists():
        (site / "opensim.libs").symlink_to(libs)
    return site / "opensim"


def _run(order: str, site: Path, reference: Path) -> subprocess.CompletedProcess:
    script = order + "\n" + textwrap.dedent(WORK.format(
        model=str(reference / "models" / "arm26.osim")))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), str(REPO / "src")]),
           "BRACHIUM_QUIET": "1"}
    return subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          env=env, timeout=300)


def test_opensim_and_brachium_share_a_process_after_the_fix(opensim_copy, reference):
    site = opensim_copy.parent
    before = opensim_compat.inspect(opensim_copy)
    assert before.state == "clashes with casadi" and before.sharing
    for order in ORDERS:                           # the clash, as users meet it
        done = _run(order, site, reference)
        assert done.returncode != 0 and ("undefined symbol" in done.stderr
                                          or "brachium opensim-compat" in done.stderr), order
    after = opensim_compat.share_process(opensim_copy)
    assert after.state == "fixed" and len(after.own) == len(before.sharing)
    assert opensim_compat.share_process(opensim_copy) == after          # twice: no change
    for order in ORDERS:
        done = _run(order, site, reference)
        assert done.returncode == 0, (order, done.stderr[-2000:])
        assert "same process: ok" in done.stdout
    assert opensim_compat.inspect().state == "clashes with casadi"     # the installation
    undone = opensim_compat.undo(opensim_copy)
    assert undone.state == "clashes with casadi" and len(undone.sharing) == len(before.sharing)
    assert not (opensim_copy / opensim_compat.OWN_NAME).exists()


def test_the_fix_says_what_stops_it(monkeypatch, tmp_path):
    with pytest.raises(opensim_compat.CompatError, match=r"/proc/none.so: cannot be written"):
        opensim_compat._rewrite(Path("/proc/version"), Path("/proc/none.so"), ["--version"])
    monkeypatch.setattr(opensim_compat.sys, "executable", str(tmp_path / "python"))
    monkeypatch.setenv("PATH", str(tmp_path))
    (tmp_path / "libosimCommon.so").write_bytes(b"")
    with pytest.raises(opensim_compat.CompatError, match="patchelf is needed.*pip install"):
        opensim_compat.inspect(tmp_path)
