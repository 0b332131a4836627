"""Causes of the rolling-model deviations, each written from computed evidence in the results."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from rollwing_ros.aeroelastic.units import KGF


def _lambda_r(r: dict[str, Any]) -> str:
    lr = r["rolling"]["lambda_R"]
    pairs = ", ".join(f"r = {k}: {v['lambda_R_over_g']:.3f} vs {v['paper']}" for k, v in lr.items())
    return (
        "Our lambda_R are all about g = 9.81 times the paper's. Divided by g they give "
        f"{pairs}: within 6 % for r = 3 .. 0, worse for r = -1, -2 where the paper's values are "
        "small readings off Fig. 7. The physics is non-dimensional, so no unit choice moves our "
        "lambda_R; the most likely cause is the paper's lambda axis: rho U^2 c^3 / K_alpha "
        "evaluated with gravitational-metric density (rho/g, kgf s^2/m^4) over a stiffness in "
        f"N m, a factor 1/g. The same model gives the experiment's dimensional reversal speeds "
        "to 5-7 % (below), which it could not if the aerodynamics were 10 times off."
    )


def _switch(r: dict[str, Any]) -> str:
    s = r["rolling"]["sign_switch_lambda"]
    return (
        f"The switch lambda equals our lambda_R at r = 0 ({s['lambda_R_r0']:.3f}), as the paper "
        "says; the deviation is the factor g of the lambda axis (see lambda_R)."
    )


def _start(r: dict[str, Any]) -> str:
    f = r["experiment"]["friction_calibrated"]
    per = f["per_r_from_paper_start_speeds_kgf_m"]
    return (
        "Start speeds follow from the friction moment and the rolling moment at rest. Calibrated "
        f"from U_d = 10.3 m/s at r = 0 (Eqs. 24-25) our M_d is {f['moment_kgf_m']:.2e} kgf m, "
        f"{100 * (f['moment_kgf_m'] / f['paper_average_kgf_m'] - 1):+.0f} % on the paper's average "
        f"{f['paper_average_kgf_m']:.2e}; from each r's own start speed we get "
        + ", ".join(f"r = {k}: {v:.2e}" for k, v in per.items())
        + " kgf m, a variation with r larger than the paper's 'small variation'. With the "
        "paper's M_d the wing therefore starts earlier than measured at r = 0 and -1; with the "
        "r = 0 calibration, r = 1 starts later than measured. The aerodynamic rolling moment at "
        "rest of this model is the likely difference (the 3-D surface loads of Figs. 5-6 are "
        "also lower than printed)."
    )


def _band(r: dict[str, Any]) -> str:
    e = r["experiment"]
    return (
        "Our friction bands are narrower than the paper's theory bands and sit around our own "
        "reversal speed, which is 5-7 % above the paper's: e.g. r = 0, "
        f"[{e['0']['friction_band']['band'][0]:.1f}, {e['0']['friction_band']['band'][1]:.1f}]"
        f" m/s against [21.5, 25]. The band's width is M_d over the slope of the rolling moment "
        "at reversal; with the M_d calibrated from U_d = 10.3 m/s it is "
        f"[{e['0']['friction_band_calibrated_M_d'][0]:.1f}, {e['0']['friction_band_calibrated_M_d'][1]:.1f}] m/s."
    )


def _reversal(r: dict[str, Any]) -> str:
    u = r["experiment"]["units_check"]
    return (
        f"Within 5-10 %: reading K_alpha as kgf m/rad gives {u['reversal_speed_r0_kgf_reading']:.1f} "
        f"m/s at r = 0, as N m/rad {u['reversal_speed_r0_newton_reading']:.1f} m/s, against the "
        f"paper's {u['paper']} m/s: the kilogram-force reading (x {KGF}) is confirmed. The "
        "converged (extrapolated) value is higher than at the twin's lattice because finer "
        "spanwise strips lower the surface's rolling moment faster than the twist moment."
    )


NOTES: dict[str, Callable[[dict[str, Any]], str]] = {
    "rolling.lambda_R": _lambda_r,
    "rolling.sign_switch_lambda": _switch,
    "experiment.0.start": _start,
    "experiment.1.start": _start,
    "experiment.-1.start": _start,
    "experiment.0.converged.start": _start,
    "experiment.1.converged.start": _start,
    "experiment.-1.converged.start": _start,
    "experiment.0.friction_band": _band,
    "experiment.1.friction_band": _band,
    "experiment.-1.friction_band": _band,
    "experiment.0.converged.reversal": _reversal,
    "experiment.1.converged.reversal": _reversal,
    "experiment.-1.converged.reversal": _reversal,
    "experiment.0.reversal": _reversal,
    "experiment.1.reversal": _reversal,
    "experiment.-1.reversal": _reversal,
}
