"""The numbers the paper prints (reproduction targets), with where each comes from.

Values are as printed in Tang, Li & Dowell (see ../shared/docs/PAPER_NOTES.md); nothing here is
used by the physics, only compared with it.
"""

from __future__ import annotations

from typing import Any

#: Table 1, "present method" column (2-D thin airfoil, km = 40, 160 wake elements).
TABLE1 = {
    "CM_ac_alpha": -0.0037,
    "CM_ac_eta_te": -0.65,
    "CM_ac_eta_le": 0.165,
    "CL_alpha": 6.271,
    "CL_eta_te": 3.398,
    "CL_eta_le": 0.266,
}

#: Table 1, "Ref. 15" column (thin-airfoil theory), for the record; we compute these exactly.
TABLE1_REFERENCE = {
    "CM_ac_alpha": 0.0,
    "CM_ac_eta_te": -0.64,
    "CM_ac_eta_le": 0.16,
    "CL_alpha": 6.283185307179586,
    "CL_eta_te": 3.45,
    "CL_eta_le": 0.255,
}

#: 3-D numerical study, text with Figs. 5 and 6 (right wing, antisymmetric images).
WING3D: dict[str, Any] = {
    "CL_alpha": 1.97,
    "CL_eta_te": 0.73,
    "CL_eta_le": 0.021,
    "time_to_steady": 10.0,
    "midspan_peak_eta_le": {"value": -2.2, "x": 0.22},
    "midspan_peak_eta_te": {"value": 2.7, "x": 0.82},
    "local_lift_max": {
        "alpha": {"value": 2.06, "y": 0.55},
        "eta_le": {"value": 0.024, "y": 0.65},
        "eta_te": {"value": 1.06, "y": 0.75},
    },
    "local_moment_max": {
        "alpha": {"value": 0.11, "y": 0.25},
        "eta_le": {"value": 0.14, "y": 0.75},
        "eta_te": {"value": -0.47, "y": 0.75},
    },
}

#: Fig. 7 text: reversal lambda_R for each gearing ratio r (numerical study, M_d = 0).
LAMBDA_R = {"3": 1.1, "2": 0.6, "1": 0.4, "0": 0.3, "-1": 0.2, "-2": 0.15}

#: Theory vs experiment (Figs. 10-17 and their text), per r; speeds in m/s.
EXPERIMENT: dict[str, dict[str, Any]] = {
    "0": {
        "start_speed": 10.3,
        "stop_speed": 5.4,
        "reversal_speed_no_friction": 23.6,
        "friction_band": [21.5, 25.0],
        "experiment_band_rising": [21.6, 24.0],
        "experiment_band_falling": [21.5, 23.7],
    },
    "1": {
        "start_speed": 7.5,
        "stop_speed": 5.2,
        "reversal_speed_no_friction": 26.5,
        "friction_band": [25.0, 27.0],
        "experiment_band_rising": [26.5, 27.6],
    },
    "-1": {
        "start_speed": 12.0,
        "stop_speed": 19.1,
        "reversal_speed_no_friction": 21.5,
        "friction_band": [19.0, 23.0],
        "experiment_band_rising": [17.2, 21.0],
    },
}

#: U_d used for the friction calibration of Eqs. 24-25 (r = 0 case).
CALIBRATION_SPEED = 10.3
