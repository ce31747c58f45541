"""Holzbaur, Murray & Delp (2005), Table 1: the muscle parameters of the paper's model, as data,
and a table setting a loaded model's parameters beside them.

Transcribed from the OCR text of seed 002 (peak force, optimal fibre length, tendon slack
length, pennation); the OCR's rows for pronator quadratus are missing, so PQ is not listed.
Abbreviations are the paper's; ALIASES gives the names MoBL-ARMS and wrist.osim use.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..model import Model

#: abbreviation: (peak force N, optimal fibre length cm, tendon slack length cm, pennation deg)
TABLE1: dict[str, tuple[float, float, float, float]] = {
    "DELT1": (1142.6, 9.8, 9.3, 22), "DELT2": (1142.6, 10.8, 11.0, 15),
    "DELT3": (259.9, 13.7, 3.8, 18), "SUPRA": (487.8, 6.8, 4.0, 7),
    "INFRA": (1210.8, 7.6, 3.1, 19), "SUBSCAP": (1377.8, 8.7, 3.3, 20),
    "TMIN": (354.3, 7.4, 7.1, 24), "TMAJ": (425.4, 16.2, 2.0, 16),
    "PMAJ1": (364.4, 14.4, 0.3, 17), "PMAJ2": (515.4, 13.8, 8.9, 25),
    "PMAJ3": (390.5, 13.8, 13.2, 25), "LAT1": (389.1, 25.4, 12.0, 25),
    "LAT2": (389.1, 23.2, 17.7, 19), "LAT3": (281.7, 27.9, 14.0, 21),
    "CORB": (242.5, 9.3, 9.7, 27),
    "TRIlong": (798.5, 13.4, 14.3, 12), "TRIlat": (624.3, 11.4, 9.8, 9),
    "TRImed": (624.3, 11.4, 9.1, 9), "ANC": (350.0, 2.7, 1.8, 0), "SUP": (476.0, 3.3, 2.8, 0),
    "BIClong": (624.3, 11.6, 27.2, 0), "BICshort": (435.6, 13.2, 19.2, 0),
    "BRA": (987.3, 8.6, 5.4, 0), "BRD": (261.3, 17.3, 13.3, 0),
    "ECRL": (304.9, 8.1, 22.4, 0), "ECRB": (100.5, 5.9, 22.2, 9), "ECU": (93.2, 6.2, 22.8, 4),
    "FCR": (74.0, 6.3, 24.4, 3), "FCU": (128.9, 5.1, 26.5, 12), "PL": (26.7, 6.4, 26.9, 4),
    "PT": (566.2, 4.9, 9.8, 10),
    "FDSL": (16.5, 5.2, 33.8, 5), "FDSR": (57.9, 7.4, 32.8, 4), "FDSM": (91.0, 7.5, 29.5, 7),
    "FDSI": (61.2, 8.4, 27.5, 6), "FDPL": (79.7, 7.5, 28.2, 8), "FDPR": (64.1, 8.0, 28.2, 7),
    "FDPM": (81.7, 8.4, 29.3, 6), "FDPI": (68.3, 7.5, 29.4, 7), "EDCL": (13.1, 6.5, 29.7, 2),
    "EDCR": (34.0, 6.3, 32.7, 3), "EDCM": (35.3, 7.2, 33.5, 3), "EDCI": (18.3, 7.0, 32.2, 3),
    "EDM": (25.3, 6.8, 32.2, 3), "EIP": (21.7, 5.9, 18.6, 6), "EPL": (39.5, 5.4, 22.1, 6),
    "EPB": (14.2, 6.8, 11.5, 7), "FPL": (77.2, 5.5, 19.4, 7), "APL": (59.5, 7.1, 13.0, 8),
}

#: The paper's abbreviation -> names models use for the same muscle (first found is used).
ALIASES: dict[str, tuple[str, ...]] = {
    "SUPRA": ("SUPSP",), "INFRA": ("INFSP",), "SUBSCAP": ("SUBSC",), "PMAJ1": ("PECM1",),
    "PMAJ2": ("PECM2",), "PMAJ3": ("PECM3",), "ECU": ("ECU_pre-surgery",),
}


def table1_vs_model(model: Model) -> pd.DataFrame:
    """One row per Table 1 muscle the model has: paper and model peak force (N), optimal fibre
    length and tendon slack length (m), pennation (deg), and the model / paper force ratio."""
    rows = []
    for name, (force, fibre, slack, pennation) in TABLE1.items():
        found = next((n for n in (name, *ALIASES.get(name, ())) if n in model.muscle_names), None)
        if found is None:
            continue
        m = model.muscle(found)
        rows.append({"muscle": name, "model_muscle": found, "paper_max_isometric_force_N": force,
                     "model_max_isometric_force_N": m.max_isometric_force,
                     "force_ratio": m.max_isometric_force / force,
                     "paper_optimal_fiber_length_m": fibre / 100,
                     "model_optimal_fiber_length_m": m.optimal_fiber_length,
                     "paper_tendon_slack_length_m": slack / 100,
                     "model_tendon_slack_length_m": m.tendon_slack_length,
                     "paper_pennation_deg": float(pennation),
                     "model_pennation_deg": float(np.degrees(m.pennation_angle_at_optimal))})
    return pd.DataFrame(rows)
