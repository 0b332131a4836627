"""Causes of the aerodynamic deviations, each written from computed evidence in the results."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any


def _wing_totals(r: dict[str, Any]) -> str:
    ev = r["evidence"]
    helm = ev["helmbold"]
    var = ev["image_variants"]
    best = max(var.items(), key=lambda kv: kv[1]["alpha"])
    w = r["wing3d"]
    ratio_paper = w["CL_alpha"]["paper"] / w["local_lift_max"]["alpha"]["paper"]
    ratio_ours = w["CL_alpha"]["computed"] / w["local_lift_max"]["alpha"]["computed"]
    conv = r["convergence"]["extrapolated"]["alpha"]["extrapolated"]
    return (
        "The printed 3-D totals do not follow from the printed model. (1) The same lattice code gives a "
        f"complete rectangular wing of aspect ratio {helm['aspect_ratio']:g} C_L,alpha = "
        f"{helm['vortex_lattice']:.3f} against Helmbold's {helm['helmbold']:.3f} "
        f"({100 * helm['deviation']:+.1f} %), and the 2-D limit to 0.2 %, so the kernel and "
        "assembly are sound. (2) No image choice reaches the paper: the largest C_L,alpha of the "
        f"variants is {best[1]['alpha']:.3f} ({best[0]}). (3) The paper's own total-to-peak ratio "
        f"C_L/max C_l,local = {ratio_paper:.3f} is that of an almost uniform span loading, while a "
        f"wing whose loading falls to the root gap and tip gives {ratio_ours:.3f}; the printed totals "
        "are therefore most likely on a different (smaller) reference area or read off Fig. 5a "
        "differently from the locals. (4) Refining the lattice moves our value further away "
        f"(extrapolated C_L,alpha = {conv:.3f}). Nothing was scaled."
    )


def _local(r: dict[str, Any]) -> str:
    w = r["wing3d"]["local_lift_max"]
    return (
        "Local maxima sit at the paper's span stations, but are "
        f"{100 * abs(w['alpha']['deviation']):.0f} % (alpha) to "
        f"{100 * abs(w['eta_le']['deviation']):.0f} % (eta_le) lower; this is the same shortfall as the "
        "totals, smaller because the locals are not affected by the reference area. The LE surface, "
        "whose lift is a small difference of large, opposite loads on either side of its hinge, "
        "is the most sensitive (its value also moves most with km, see convergence)."
    )


def _moment(r: dict[str, Any]) -> str:
    m = r["wing3d"]["local_moment_max"]
    return (
        "The paper does not state the axis of its local moment. About c/4 (Table 1's axis) the "
        "surface moments peak at the paper's station y = 0.75 and differ by "
        f"{100 * abs(m['eta_te']['deviation']):.0f} % (eta_te) and "
        f"{100 * abs(m['eta_le']['deviation']):.0f} % (eta_le), in line with the lift shortfall; "
        f"for alpha we get a flat {m['alpha']['computed']:.3f} peaking at y = {m['alpha']['y']:.2f} "
        "against 0.11 at y = 0.25, which a shift of the reference axis cannot produce for all three "
        "inputs at once (the alpha moment about x_e = 0.3 is larger still)."
    )


def _time(r: dict[str, Any]) -> str:
    t = r["wing3d"]["time_to_steady"]
    wake = r["convergence"]["wake"]
    return (
        f"Our 3-D lift is within 1 % of steady after tau = {t['computed']:.2f}, and the wake-length "
        f"study (C_L,alpha at tau = 5 from {wake[0]['CL_alpha_tau5']:.4f} to "
        f"{wake[-1]['CL_alpha_tau5']:.4f} for {wake[0]['n_wake']} to {wake[-1]['n_wake']} wake "
        "elements) shows no slow mode. For this very low effective aspect ratio (one wing of l = c "
        "with an antisymmetric image) the trailing vortices dominate and the shed wake barely "
        "lags, as slender-wing theory predicts; the 2-D case of the same code follows Wagner's "
        "function (Fig. 3). The paper's 'steady when tau > 10' reads as an upper bound of its plot "
        "axis, not a settling time."
    )


def _cm_alpha(r: dict[str, Any]) -> str:
    return (
        "The paper prints -0.0037 against an exact 0; the lumped-vortex lattice gives CM_ac = 0 to "
        "round-off for a flat plate, so the relative deviation is meaningless; the absolute "
        "difference is 0.0037, within 0.01."
    )


NOTES: dict[str, Callable[[dict[str, Any]], str]] = {
    "table1.CM_ac_alpha": _cm_alpha,
    "wing3d.CL_": _wing_totals,
    "wing3d.local_lift_max": _local,
    "wing3d.local_moment_max": _moment,
    "wing3d.time_to_steady": _time,
}
