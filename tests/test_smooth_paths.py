"""Smooth paths (brachium.path.smooth_path, brachium.analysis.smooth_geometry) against closed
forms.

A muscle runs from a point on ground to a point on a forearm that turns about the z axis
through the centre of a surface fixed to ground. Its shortest path around a cylinder (axis z) is
the geodesic of the unrolled cylinder: with both points at distance d from the axis, an angle γ
apart about it and Δz apart along it, sqrt((2 sqrt(d² − r²) + r (γ − 2 acos(r / d)))² + Δz²)
where the straight line cuts the cylinder, the straight line elsewhere; around a sphere in the
points' plane through its centre, the same great circle with Δz = 0. Moment arms are checked
against central differences of the smooth lengths, and against the closed form's derivative.
"""

import dataclasses
import math
import warnings

import numpy as np
import pandas as pd
import pytest

import brachium
from brachium import model as bm
from brachium.analysis import smooth_geometry
from brachium.analysis.smooth_geometry import SmoothPathWarning, smooth_lengths_and_moment_arms
from brachium.errors import InputError
from brachium.functions import LinearFunction
from brachium.model import WrapCylinder, WrapSphere, WrapTorus
from brachium.path.smooth_path import smooth_path_functions

R, A, B, DZ = 0.02, 0.024, 0.006, 0.01     # m: radius, half span, depth below the axis, rise
D = math.hypot(A, B)
ENGAGES = 2 * (math.acos(R / D) - math.atan2(A, B))
"""Flexion (rad) at which the straight line from (-A, -B) to the turned (A, -B) first touches
the surface: below it the line passes clear on the -y side."""


def _model(surface, z: float = 0.0, flexion=(-math.pi, math.pi)) -> bm.Model:
    joint = bm.Joint("elbow", bm.OffsetFrame("ground"), bm.OffsetFrame("forearm"),
                     (bm.Coordinate("flexion", range=flexion),),
                     (bm.TransformAxis("rotation", (0, 0, 1), ("flexion",), LinearFunction()),))
    path = bm.GeometryPath((bm.PathPoint("origin", "ground", (-A, -B, 0)),
                            bm.PathPoint("insertion", "forearm", (A, -B, z))),
                           (bm.PathWrap("w"),))
    forearm = bm.Body("forearm", 1.0, (0.1, 0, 0), (0.01, 0.01, 0.01, 0, 0, 0))
    return bm.Model("tiny", (forearm,), (joint,), (bm.Muscle("M", path, 100.0, 0.02, 0.01),),
                    (surface,))


def _closed_form(flexion, rise: float = 0.0):
    """Length (m) of the shortest path around the cylinder (or the sphere, rise 0) at flexion
    (rad; the insertion turned clockwise seen from +z, so the line sweeps towards the centre)."""
    flexion = np.asarray(flexion, float)
    gamma = 2 * math.atan2(A, B) + flexion          # the points' angle apart, -y side
    chord = 2 * D * np.sin(gamma / 2)
    wrapped = 2 * math.sqrt(D**2 - R**2) + R * (gamma - 2 * math.acos(R / D))
    flat = np.where(D * np.cos(gamma / 2) < R, wrapped, chord)
    return np.sqrt(flat**2 + rise**2)


CYLINDER = _model(WrapCylinder("w", "ground", radius=R, length=0.2, quadrant="-y"), DZ)
SPHERE = _model(WrapSphere("w", "ground", radius=R))


def _q(flexion):
    return np.asarray(flexion, float).reshape(-1, 1)


def _smooth(model, flexion):
    lengths, arms = brachium.lengths_and_moment_arms(model, _q(flexion), paths="smooth")
    return lengths[:, 0], arms[:, 0, 0]


@pytest.mark.parametrize("model, rise", [(CYLINDER, DZ), (SPHERE, 0.0)], ids=["cylinder",
                                                                             "sphere"])
def test_lengths_are_the_shortest_paths_closed_form(model, rise):
    flexion = ENGAGES + np.radians([-20, -5, 0.5, 5, 20, 40, 60])
    lengths, _ = _smooth(model, flexion)
    assert lengths == pytest.approx(_closed_form(flexion, rise), abs=3e-5)    # measured 1.4e-5


@pytest.mark.parametrize("model", [CYLINDER, SPHERE], ids=["cylinder", "sphere"])
def test_moment_arms_are_the_lengths_derivative(model):
    flexion = ENGAGES + np.radians([-10, 2, 15, 45])
    h = 1e-5
    _, arms = _smooth(model, flexion)
    up, _ = _smooth(model, flexion + h)
    down, _ = _smooth(model, flexion - h)
    assert arms == pytest.approx(-(up - down) / (2 * h), abs=2e-7)


def test_straight_where_the_line_misses_the_surface():
    flexion = ENGAGES - np.radians([1, 10, 30])
    lengths, arms = _smooth(CYLINDER, flexion)
    assert lengths == pytest.approx(_closed_form(flexion, DZ), abs=1e-12)
    h = 1e-6
    assert arms == pytest.approx(-(_closed_form(flexion + h, DZ) - _closed_form(flexion - h, DZ))
                                 / (2 * h), abs=1e-8)


def test_moment_arm_is_continuous_through_engagement():
    """Swept in 0.01 deg steps across the flexion where the surface first touches: the moment
    arm changes by at most 0.01 mm a step, and follows the closed form's derivative."""
    flexion = ENGAGES + np.radians(np.arange(-1, 1.0001, 0.01))
    _, arms = _smooth(CYLINDER, flexion)
    assert np.abs(np.diff(arms)).max() < 1e-5
    h = 1e-7
    exact = -(_closed_form(flexion + h, DZ) - _closed_form(flexion - h, DZ)) / (2 * h)
    assert np.abs(arms - exact).max() < 1e-5      # measured 3.3e-6 (and 0.96 um a step)


def _straight(flexion, rise: float = 0.0):
    """|insertion − origin| (m) at flexion (rad)."""
    flexion = np.asarray(flexion, float)
    x = A * np.cos(flexion) + B * np.sin(flexion) + A
    y = A * np.sin(flexion) - B * np.cos(flexion) + B
    return np.sqrt(x**2 + y**2 + rise**2)


def test_a_quadrant_keeps_the_other_half_from_pushing():
    """Restricted to +y, the cylinder lets the path, on its -y side, pass straight: OpenSim wraps
    it the long way round the +y side instead (tests/test_path_checks.py)."""
    plus_y = _model(WrapCylinder("w", "ground", radius=R, length=0.2, quadrant="+y"), DZ)
    flexion = ENGAGES + np.radians([5, 20, 40])
    lengths, _ = _smooth(plus_y, flexion)
    assert lengths == pytest.approx(_straight(flexion, DZ), abs=1e-12)


def test_end_inside_the_surface_turns_it_off():
    """A segment whose end lies inside the surface is not wrapped (as OpenSim): here the
    insertion sits inside a sphere around it, on the ground."""
    inside = dataclasses.replace(SPHERE, wrap_objects=(
        WrapSphere("w", "ground", radius=0.01, translation=(0.0205, -0.006, 0)),))
    lengths, _ = _smooth(inside, [0.0])
    assert lengths == pytest.approx(_straight([0.0]), abs=1e-12)


def test_torus_threads_the_path_through_its_hole():
    """A ring whose hole the straight line misses draws the path through it, over the inner side
    of its tube: about the path through the nearest point of the hole's rim (a 2 mm tube rounds
    that corner by 0.15 mm)."""
    centre = np.array([0.0, 0.01, 0.0])
    ring = dataclasses.replace(CYLINDER, wrap_objects=(WrapTorus(
        "w", "ground", translation=tuple(centre), xyz_body_rotation=(0, math.pi / 2, 0),
        inner_radius=0.002, outer_radius=0.006),))
    lengths, _ = _smooth(ring, [0.0])
    origin, insertion = np.array([-A, -B, 0.0]), np.array([A, -B, DZ])
    crossing = (origin + insertion) / 2
    rim = centre + 0.004 * (crossing - centre) / np.linalg.norm(crossing - centre)
    through_rim = np.linalg.norm(rim - origin) + np.linalg.norm(insertion - rim)
    assert lengths[0] > _straight([0.0], DZ)[0] + 0.005
    assert lengths[0] == pytest.approx(through_rim, abs=5e-4)


def test_unconverged_postures_are_nan_and_named(monkeypatch):
    monkeypatch.setattr(smooth_geometry, "STEPS", 1)
    with pytest.warns(SmoothPathWarning, match="muscle 'M': smooth path not found at 1 of 1"):
        lengths, arms = smooth_lengths_and_moment_arms(CYLINDER, _q([ENGAGES + 0.5]))
    assert np.isnan(lengths).all() and np.isnan(arms).all()


def test_unknown_path_mode_is_refused():
    with pytest.raises(InputError, match="paths='geodesic': use one of model, smooth"):
        brachium.lengths_and_moment_arms(CYLINDER, _q([0.0]), paths="geodesic")


def test_fitted_surrogate_follows_the_smooth_paths():
    """A polynomial fitted to the smooth paths over 90 deg across engagement."""
    fitted_over = ENGAGES + np.radians(np.linspace(-30, 60, 200))
    fit = brachium.fit_paths(CYLINDER, order=8, postures=_q(fitted_over), paths="smooth")
    flexion = ENGAGES + np.radians(np.linspace(-29, 59, 23))
    fitted, _ = fit.lengths_and_moment_arms(CYLINDER, _q(flexion))
    assert fitted[:, 0] == pytest.approx(_closed_form(flexion, DZ), abs=1e-4)


def test_muscles_without_wraps_keep_their_straight_path():
    plain = dataclasses.replace(CYLINDER, muscles=tuple(
        dataclasses.replace(m, path=dataclasses.replace(m.path, wraps=()))
        for m in CYLINDER.muscles))
    assert smooth_path_functions(plain, 0) is None
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        lengths, _ = _smooth(plain, [0.3])
    assert lengths == pytest.approx(_straight([0.3], DZ), abs=1e-12)


def test_cli_moment_arms_on_smooth_paths(tmp_path):
    """`brachium moment-arms --paths smooth` on the model whose +y quadrant makes OpenSim wrap the
    long way (tests/test_path_checks.py): the path passes the -y side unwrapped, nothing to
    repair."""
    from typer.testing import CliRunner

    from brachium.cli.main import app

    from .test_path_checks import TINY_OSIM

    path = tmp_path / "tiny.osim"
    path.write_text(TINY_OSIM)
    out = tmp_path / "ma.csv"
    result = CliRunner().invoke(app, ["moment-arms", str(path), "--coordinate", "flexion",
                                      "--from", "-20", "--to", "20", "--step", "5",
                                      "--paths", "smooth", "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert "warning" not in result.output
    table = pd.read_csv(out)
    assert table["M_path_ok"].all()
    at_zero = table.loc[table["flexion_deg"] == 0, "M_length_m"].item()
    assert at_zero == pytest.approx(2 * A, abs=1e-12)
    bad = CliRunner().invoke(app, ["moment-arms", str(path), "--paths", "geodesic"])
    assert bad.exit_code != 0 and "paths='geodesic': use one of model, smooth" in bad.output


@pytest.mark.parametrize("command", [["fit-paths", "ejc"], ["ballistic", "ejc", "--fit-order", "4"],
                                     ["reach", "ejc", "flexion"]])
def test_cli_refuses_an_unknown_path_mode_before_any_work(command, tmp_path):
    from typer.testing import CliRunner

    from brachium.cli.main import app

    result = CliRunner().invoke(app, [*command, "--paths", "geodesic", "-o", str(tmp_path / "x")])
    assert result.exit_code == 2
    assert result.output.strip() == "error: paths='geodesic': use one of model, smooth"
    assert not (tmp_path / "x").exists()


def test_fitted_model_for_optimal_control_on_smooth_paths():
    """`optimal_control.reduced.fitted(..., paths="smooth")`, as `ballistic` and `reaching` call
    it: the fitted polynomial follows the smooth path."""
    from brachium.optimal_control.reduced import fitted

    across = (ENGAGES - 0.5, ENGAGES + 1.0)
    cylinder = _model(WrapCylinder("w", "ground", radius=R, length=0.2, quadrant="-y"), DZ,
                      across)
    model, fit = fitted(cylinder, 8, samples=150, paths="smooth")
    assert fit.errors["length_rms_mm"].item() < 0.01          # measured 0.003 mm
    assert isinstance(model.muscles[0].path, bm.FunctionBasedPath)
    # a path that is a function of the coordinates is its own smooth path
    q = _q(ENGAGES + np.radians([0.0, 30.0]))
    smooth = brachium.lengths_and_moment_arms(model, q, paths="smooth")
    own = brachium.lengths_and_moment_arms(model, q)
    np.testing.assert_array_equal(smooth[0], own[0])
    np.testing.assert_array_equal(smooth[1], own[1])


def test_a_surface_smooth_paths_cannot_take_names_the_muscle_and_the_wrap():
    from dataclasses import dataclass

    from brachium.errors import ModelError

    @dataclass(frozen=True)
    class WrapCone(bm.WrapObject):
        pass

    cone = dataclasses.replace(CYLINDER, wrap_objects=(WrapCone("w", "ground"),))
    with pytest.raises(ModelError, match="muscle 'M': wrap 'w' is a WrapCone, which smooth "
                                         "paths do not support"):
        brachium.lengths_and_moment_arms(cone, _q([0.0]), paths="smooth")
