"""Parameter determination on the built-in EJC (seed 000's method).

1. Known parameters: perturb the flexors' l_o^M, l_s^T and F_o, generate the 8 protocols' torque
   curves with the true model, fit from the perturbed start: recovered within 1 %.
2. Cross-model: fit the EJC flexors to the flexor-group curve OpenSim computes for arm26
   (../shared/reference/opensim/arm26_max_isometric.csv, shoulder 0, elbow 0-130 deg) as the
   flexion-at-full-supination protocol, and report the error reached.
"""

import dataclasses

import numpy as np
import pandas as pd
import pytest

import brachium
from brachium.analysis.calibration import TorqueCurve, calibrate
from brachium.analysis.protocols import run_protocol

FLEXORS = ["BIC", "BRA", "BRD"]
PERTURBATION = {"BIC": (1.04, 0.98, 1.05), "BRA": (0.96, 1.03, 0.95), "BRD": (1.03, 1.02, 1.04)}


@pytest.fixture(scope="module")
def ejc():
    return brachium.load_model("ejc")


def _perturbed(model):
    return dataclasses.replace(model, muscles=tuple(
        dataclasses.replace(m, optimal_fiber_length=m.optimal_fiber_length * PERTURBATION[m.name][0],
                            tendon_slack_length=m.tendon_slack_length * PERTURBATION[m.name][1],
                            max_isometric_force=m.max_isometric_force * PERTURBATION[m.name][2])
        if m.name in PERTURBATION else m for m in model.muscles))


def test_recovers_known_parameters_within_one_percent(ejc):
    curves = [TorqueCurve(p, np.array(p.angles_deg), run_protocol(ejc, p).moment)
              for p in brachium.PROTOCOLS["ejc"].values()]
    result = calibrate(_perturbed(ejc), curves, FLEXORS, force="free")
    assert result.success, result.message
    truth = {(m.name, p): getattr(m, p) for m in ejc.muscles
             for p in ("optimal_fiber_length", "tendon_slack_length", "max_isometric_force")}
    fitted = result.parameters
    expected = np.array([truth[k] for k in zip(fitted.muscle, fitted.parameter, strict=True)])
    np.testing.assert_allclose(fitted.fitted, expected, rtol=0.01)      # the target
    # measured 8.4e-13: least_squares stops at xtol = 1e-12 (its path depends on the BLAS)
    np.testing.assert_allclose(fitted.fitted, expected, rtol=1e-10)
    assert result.fiber_length_range[0] >= 0.5 - 1e-6 and result.fiber_length_range[1] <= 1.5 + 1e-6


def test_fit_to_opensim_arm26_flexor_curve(ejc, reference, capsys):
    oracle = pd.read_csv(reference / "opensim" / "arm26_max_isometric.csv")
    protocol = dataclasses.replace(brachium.PROTOCOLS["ejc"]["flexion_supinated"],
                                   angles_deg=tuple(oracle.elbow_deg))
    curve = TorqueCurve(protocol, oracle.elbow_deg.to_numpy(float),
                        oracle.flexor_sum_moment_flexors_active.to_numpy(float))
    result = calibrate(ejc, [curve], ["BIC", "BRA", "BRD", "PRT"], force="proportional")
    row = result.errors.iloc[0]
    with capsys.disabled():
        print(f"\nEJC flexors fitted to OpenSim's arm26 flexor curve: RMS {row.rms_before_Nm:.2f} "
              f"-> {row.rms_after_Nm:.2f} N m, E {row.E_before:.3f} -> {row.E_after:.3f}")
    assert row.rms_after_Nm < row.rms_before_Nm
    assert row.E_after < 0.1
