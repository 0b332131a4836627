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
