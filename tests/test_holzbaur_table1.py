"""The paper's Table 1 as data: checked against models that carry its parameters."""

import pytest

from brachium.analysis.holzbaur_table1 import TABLE1, table1_vs_model


def test_arm26_carries_table1(arm26):
    """OpenSim's arm26 was adapted from Holzbaur et al. (2005): its six muscles have Table 1's
    peak forces, fibre lengths, tendon slack lengths and pennations (to the table's digits)."""
    table = table1_vs_model(arm26).set_index("muscle")
    assert set(table.index) == set(arm26.muscle_names)
    # the table gives peak forces to 0.1 N: half that digit is 1.1e-4 of its smallest here
    # (BICshort, 435.6 N); measured 9.2e-5
    assert table.force_ratio.to_numpy() == pytest.approx(1.0, abs=1.5e-4)
    for column in ("optimal_fiber_length_m", "tendon_slack_length_m"):
        assert table[f"model_{column}"].to_numpy() == pytest.approx(
            table[f"paper_{column}"].to_numpy(), abs=5.01e-4)      # half the last digit
    assert table.model_pennation_deg.to_numpy() == pytest.approx(
        table.paper_pennation_deg.to_numpy(), abs=0.5)       # the table's whole degrees


def test_mobl_keeps_table1_architecture(reference):
    """MoBL-ARMS 4.1 keeps Table 1's fibre lengths and pennations for all 49 muscles the OCR
    gives (a check of the transcription), while its forearm muscles are 2-5.5 x as strong."""
    import warnings

    import brachium

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mobl = brachium.load_model(reference / "models" / "MOBL_ARMS_41.osim")
    table = table1_vs_model(mobl).set_index("muscle")
    assert len(table) == len(TABLE1) == 49
    assert (table.model_optimal_fiber_length_m - table.paper_optimal_fiber_length_m).abs().max() \
        < 1.5e-3
    assert (table.model_pennation_deg - table.paper_pennation_deg).abs().max() <= 1.0
    assert table.loc["FCR", "force_ratio"] == pytest.approx(407.9 / 74.0)
    assert table.loc[["FCR", "FCU", "PL", "FDSL"], "force_ratio"].min() > 3.5
    assert table.loc["SUPRA", "model_muscle"] == "SUPSP"
