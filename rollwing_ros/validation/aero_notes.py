"""Causes of the aerodynamic deviations, each written from computed evidence in the results.

Every figure in a note's text is read from the results and formatted here; every claim that rests
on a computed fact is checked, and when the fact does not hold the note says so and leaves the
deviations it concerns unexplained (report.Account).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rollwing_ros.validation.report import EXPLAIN_ABOVE, Account, Cause, Note, percent

#: The issue's tolerance on Table 1's moment coefficients (absolute).
ABSOLUTE_TOLERANCE = 0.01

#: A computed coefficient within this of an exact zero is zero to round-off.
ROUND_OFF = 1e-12


def _threshold() -> str:
    return percent(EXPLAIN_ABOVE, signed=False, digits=0)


def _names(entries: dict[str, dict[str, Any]]) -> dict[str, str]:
    """Input name (alpha, eta_te, eta_le) of each path, from its last component."""
    return {p: p.rsplit(".", 1)[-1].removeprefix("CL_") for p in entries}


def _half_strip(w: dict[str, Any]) -> float:
    """Half the spanwise strip width of the 3-D lattice (the wing of the study spans l = c)."""
    return 0.5 / w["lattice"]["kn"]


def _wing_totals(r: dict[str, Any], entries: dict[str, dict[str, Any]]) -> Cause:
    acc = Account(tuple(entries))
    names = _names(entries)
    w = r["wing3d"]
    ev = r["evidence"]
    acc.say(
        "Our 3-D totals differ from the printed ones by "
        + ", ".join(f"{percent(e['deviation'])} ({names[p]})" for p, e in entries.items())
        + "; the printed 3-D totals do not follow from the printed model."
    )
    # (1) The lattice code's own checks.
    helm = ev["helmbold"]
    t1 = r["table1"]["CL_alpha"]
    gap2d = t1["computed"] / t1["reference"] - 1.0
    facts = (
        f"the same lattice code gives a complete rectangular wing of aspect ratio "
        f"{helm['aspect_ratio']:g} C_L,alpha = {helm['vortex_lattice']:.3f} against Helmbold's "
        f"{helm['helmbold']:.3f} ({percent(helm['deviation'])}), and the 2-D lift slope "
        f"{t1['computed']:.4f} against 2 pi = {t1['reference']:.4f} ({gap2d:+.1e} relative)"
    )
    acc.claim(
        abs(helm["deviation"]) <= EXPLAIN_ABOVE and abs(gap2d) <= EXPLAIN_ABOVE,
        f"(1) {facts[0].upper()}{facts[1:]}, so the kernel and assembly are sound.",
        f"(1) {facts}: a check off by more than {_threshold()}, so the kernel and assembly are "
        "not shown sound.",
    )
    # (2) No image choice or root offset reproduces the printed totals.
    inputs = [k for k in next(iter(ev["image_variants"].values())) if f"CL_{k}" in w]

    def worst(values: dict[str, float]) -> tuple[float, str]:
        devs = {k: abs(values[k] / w[f"CL_{k}"]["paper"] - 1.0) for k in inputs}
        k = max(devs, key=lambda n: devs[n])
        return devs[k], k

    best = min(ev["image_variants"].items(), key=lambda kv: worst(kv[1])[0])
    best_dev, best_input = worst(best[1])
    listing = ", ".join(
        f"{best[1][k]:.4g} ({percent(best[1][k] / w[f'CL_{k}']['paper'] - 1.0)}, {k})"
        for k in inputs
    )
    acc.claim(
        best_dev > EXPLAIN_ABOVE,
        f"(2) No image choice or root offset reproduces the printed totals: the closest "
        f"({best[0]}) gives {listing}, still {percent(best_dev, signed=False)} off for {best_input}.",
        f"(2) the variant {best[0]} gives {listing}: every printed total within {_threshold()}, "
        "so the image choice, not the printed model, would account for them.",
    )
    # (3) The paper's totals against its own local peaks.
    ll = w["local_lift_max"]["alpha"]
    ratio_paper = w["CL_alpha"]["paper"] / ll["paper"]
    ratio_ours = w["CL_alpha"]["computed"] / ll["computed"]
    acc.claim(
        ratio_paper > ratio_ours,
        f"(3) The paper's own total-to-peak ratio C_L/max C_l,local = {ratio_paper:.3f} is that of "
        f"an almost uniform span loading, while a wing whose loading falls to the root gap and tip "
        f"gives {ratio_ours:.3f}; the printed totals are therefore most likely on a different "
        "(smaller) reference area or read off Fig. 5a differently from the locals.",
        f"(3) the paper's total-to-peak ratio C_L/max C_l,local = {ratio_paper:.3f} is not above "
        f"ours, {ratio_ours:.3f}, so its totals and locals are consistent with our span loading.",
    )
    # (4) Refinement moves each total away from the paper's.
    ext = r["convergence"]["extrapolated"]
    further: list[tuple[str, str]] = []
    closer: list[tuple[str, str]] = []
    for p, e in entries.items():
        x = ext[names[p]]["extrapolated"]
        item = f"{x:.4g} ({percent((x - e['paper']) / abs(e['paper']))}, {names[p]})"
        (further if abs(x - e["paper"]) > abs(e["computed"] - e["paper"]) else closer).append(
            (p, item)
        )
    if further:
        acc.say(
            "(4) Refining the lattice moves our values further away (extrapolated C_L = "
            + ", ".join(i for _, i in further)
            + ")."
        )
    if closer:
        acc.refute(
            "(4) refining the lattice moves these totals towards the paper's (extrapolated C_L = "
            + ", ".join(i for _, i in closer)
            + "), so the lattice, not the printed model, may account for them.",
            [p for p, _ in closer],
        )
    acc.say("Nothing was scaled.")
    return acc.cause()


def _local(r: dict[str, Any], entries: dict[str, dict[str, Any]]) -> Cause:
    acc = Account(tuple(entries))
    names = _names(entries)
    w = r["wing3d"]
    half = _half_strip(w)
    at = [p for p, e in entries.items() if abs(e["y"] - e["paper_y"]) <= half]
    off = [p for p in entries if p not in at]
    if at:
        acc.say(
            "Local maxima sit at the paper's span stations ("
            + ", ".join(f"y = {entries[p]['y']:.2f} for {names[p]}" for p in at)
            + ")."
        )
    if off:
        acc.refute(
            "the local maxima of "
            + ", ".join(
                f"{names[p]} (y = {entries[p]['y']:.2f}, the paper's {entries[p]['paper_y']:g})"
                for p in off
            )
            + " are not at the paper's stations.",
            off,
        )
    lower = [p for p, e in entries.items() if e["deviation"] < 0.0]
    higher = [p for p in entries if p not in lower]
    if lower:
        devs = sorted(lower, key=lambda p: abs(entries[p]["deviation"]))
        lo, hi = devs[0], devs[-1]
        span = f"{percent(abs(entries[lo]['deviation']), signed=False, digits=0)} ({names[lo]})" + (
            f" to {percent(abs(entries[hi]['deviation']), signed=False, digits=0)} ({names[hi]})"
            if hi != lo
            else ""
        )
        acc.say(f"They are {span} lower.")
    if higher:
        acc.refute(
            "the local maxima of "
            + ", ".join(f"{names[p]} ({percent(entries[p]['deviation'])})" for p in higher)
            + " are above the paper's, not short of it.",
            higher,
        )
    same: list[tuple[str, str]] = []
    unlike: list[tuple[str, str]] = []
    for p, e in entries.items():
        total = w[f"CL_{names[p]}"]
        ok = e["deviation"] * total["deviation"] > 0.0 and abs(e["deviation"]) < abs(
            total["deviation"]
        )
        (same if ok else unlike).append(
            (p, f"{percent(e['deviation'])} against {percent(total['deviation'])} ({names[p]})")
        )
    if same:
        acc.say(
            "This is the same shortfall as the totals ("
            + ", ".join(i for _, i in same)
            + "), smaller because the locals are not affected by the reference area."
        )
    if unlike:
        acc.refute(
            "the local deviation is not a smaller share of the total's ("
            + ", ".join(i for _, i in unlike)
            + ").",
            [p for p, _ in unlike],
        )
    le = [p for p in entries if names[p] == "eta_le"]
    if le:
        locals_ = w["local_lift_max"]
        km = r["convergence"]["km_at_kn10"]
        moves = {k: abs(km[-1][k] / km[0][k] - 1.0) for k in locals_}
        figures = (
            f"its local deviation is {percent(locals_['eta_le']['deviation'])} and km "
            f"{km[0]['km']} -> {km[-1]['km']} at fixed kn moves its C_L by "
            f"{percent(moves['eta_le'], signed=False)} (alpha "
            f"{percent(moves['alpha'], signed=False, digits=2)}, eta_te "
            f"{percent(moves['eta_te'], signed=False)})"
        )
        most = all(
            abs(locals_["eta_le"]["deviation"]) >= abs(v["deviation"]) for v in locals_.values()
        ) and all(moves["eta_le"] >= m for m in moves.values())
        acc.claim(
            most,
            "The LE surface, whose lift is a small difference of large, opposite loads on either "
            f"side of its hinge, is the most sensitive: {figures}.",
            f"the LE surface is not the most sensitive of the three inputs: {figures}.",
            le,
        )
    return acc.cause()


def _moment(r: dict[str, Any], entries: dict[str, dict[str, Any]]) -> Cause:
    acc = Account(tuple(entries))
    names = _names(entries)
    w = r["wing3d"]
    mm = w["local_moment_max"]
    half = _half_strip(w)
    acc.say(
        "The paper does not state the axis of its local moment; ours is about the "
        f"{w['local_moment_reference_axis']}."
    )
    short: list[tuple[str, str]] = []
    unlike: list[tuple[str, str]] = []
    for p in (p for p in entries if names[p] != "alpha"):
        e, lift = entries[p], w["local_lift_max"][names[p]]
        fig = (
            f"{names[p]} peaks at y = {e['y']:.2f} (paper {e['paper_y']:g}), "
            f"{percent(abs(e['computed']) / abs(e['paper']) - 1.0)} in magnitude, its local lift "
            f"{percent(abs(lift['computed']) / abs(lift['paper']) - 1.0)}"
        )
        ok = (
            abs(e["y"] - e["paper_y"]) <= half
            and abs(e["computed"]) < abs(e["paper"])
            and abs(lift["computed"]) < abs(lift["paper"])
        )
        (short if ok else unlike).append((p, fig))
    if short:
        acc.say(
            "The surface moments peak at the paper's stations and fall short as the lift does: "
            + "; ".join(f for _, f in short)
            + "."
        )
    if unlike:
        acc.refute(
            "these surface moments are not at the paper's station or not short of the paper's "
            "as the lift is: " + "; ".join(f for _, f in unlike) + ".",
            [p for p, _ in unlike],
        )
    if "alpha" in mm:
        a = mm["alpha"]
        text = (
            f"For alpha we get {a['computed']:.3f} peaking at y = {a['y']:.2f} against "
            f"{a['paper']:g} at y = {a['paper_y']:g}"
        )
        sl = w.get("span_loading")
        if sl is not None:
            y = np.asarray(sl["y"])
            cm_a = np.asarray(sl["cm_quarter"]["alpha"])
            at_paper = float(cm_a[int(np.argmin(np.abs(y - a["paper_y"])))])
            drop = 1.0 - at_paper / a["computed"]
            text += (
                f"; at the paper's station ours is {at_paper:.3f}, "
                f"{percent(drop, signed=False)} below our peak"
                + (" (a flat distribution)" if abs(drop) <= EXPLAIN_ABOVE else "")
            )
        acc.say(text + ".")
    # One reference axis for all three inputs? cm(x) = cm(c/4) + (x - 1/4) C_l, per strip.
    sl = w.get("span_loading")
    if sl is None:
        acc.refute(
            "the results hold no span loading (wing3d.span_loading) to test a shift of the "
            "reference axis with."
        )
        return acc.cause()
    shifts = np.linspace(-0.25, 0.75, 1001)  # reference axes from the leading to the trailing edge
    worst = np.zeros_like(shifts)
    devs: dict[str, np.ndarray] = {}
    for k, e in mm.items():
        cm = np.asarray(sl["cm_quarter"][k])[None, :] + shifts[:, None] * np.asarray(
            sl["cl_local"][k]
        )
        peak = np.take_along_axis(cm, np.argmax(np.sign(e["paper"]) * cm, axis=1)[:, None], axis=1)[
            :, 0
        ]
        devs[k] = (peak - e["paper"]) / abs(e["paper"])
        worst = np.maximum(worst, np.abs(devs[k]))
    i = int(np.argmin(worst))
    at_best = ", ".join(f"{percent(float(v[i]))} ({k})" for k, v in devs.items())
    acc.claim(
        float(worst[i]) > EXPLAIN_ABOVE,
        "No single reference axis between the leading and trailing edges brings all three within "
        f"{_threshold()} of the paper's at once: the best, x = {0.25 + shifts[i]:.2f} c, leaves "
        f"{at_best}.",
        f"about x = {0.25 + shifts[i]:.2f} c all three are within {_threshold()} of the paper's "
        f"({at_best}): the paper's axis, not the model, would account for them.",
    )
    return acc.cause()


def _time(r: dict[str, Any], entries: dict[str, dict[str, Any]]) -> Cause:
    acc = Account(tuple(entries))
    t = r["wing3d"]["time_to_steady"]
    c = r["convergence"]
    rows = c["wake"] + c["relaxation"]
    acc.say(
        f"Our 3-D lift ({t['criterion']}) is steady after tau = {t['computed']:.2f} ("
        + ", ".join(f"{k} {v:.2f}" for k, v in t["per_input"].items())
        + f"), against the paper's 'steady when tau > {t['paper']:g}'."
    )
    wake = c["wake"]
    tau5 = [row["CL_alpha_tau5"] for row in wake]
    slow = [row for row in rows if row["time_to_steady"] >= t["paper"]]
    study = (
        f"the wake-length study (C_L,alpha at tau = 5 from {tau5[0]:.4f} to {tau5[-1]:.4f}, "
        f"{percent(abs(tau5[-1] / tau5[0] - 1.0), signed=False, digits=2)}, for "
        f"{wake[0]['n_wake']} to {wake[-1]['n_wake']} wake elements) and relaxations "
        f"{min(row['relaxation'] for row in c['relaxation']):g} to "
        f"{max(row['relaxation'] for row in c['relaxation']):g} settle by tau = "
        f"{max(row['time_to_steady'] for row in rows):.2f}"
    )
    acc.claim(
        not slow,
        f"{study[0].upper()}{study[1:]}: no slow mode.",
        f"{study}; with "
        + ", ".join(
            f"{row['n_wake']} wake elements, relaxation {row['relaxation']:g}" for row in slow
        )
        + f" the lift is steady only after the paper's tau = {t['paper']:g}.",
    )
    acc.say(
        "For this very low effective aspect ratio (one wing of l = c with an antisymmetric image) "
        "the trailing vortices dominate and the shed wake barely lags, as slender-wing theory "
        "predicts (Fig. 3 sets the 2-D case of the same code beside Wagner's function). The "
        f"paper's 'steady when tau > {t['paper']:g}' reads as an upper bound of its plot axis, not "
        "a settling time."
    )
    return acc.cause()


def _cm_alpha(r: dict[str, Any], entries: dict[str, dict[str, Any]]) -> Cause:
    acc = Account(tuple(entries))
    e = r["table1"]["CM_ac_alpha"]
    acc.claim(
        abs(e["computed"] - e["reference"]) <= ROUND_OFF,
        f"The paper prints {e['paper']:g} against an exact {e['reference']:g}; the lumped-vortex "
        f"lattice gives CM_ac = {e['computed']:.1e}, the exact value to round-off for a flat "
        "plate, so the relative deviation is meaningless.",
        f"the lattice gives CM_ac = {e['computed']:.3g} against the exact {e['reference']:g}, "
        "more than round-off.",
    )
    acc.claim(
        abs(e["difference"]) <= ABSOLUTE_TOLERANCE,
        f"The absolute difference is {abs(e['difference']):.4f}, within {ABSOLUTE_TOLERANCE:g}.",
        f"the absolute difference {abs(e['difference']):.4f} exceeds {ABSOLUTE_TOLERANCE:g}.",
    )
    return acc.cause()


NOTES: dict[str, Note] = {
    "table1.CM_ac_alpha": _cm_alpha,
    "wing3d.CL_": _wing_totals,
    "wing3d.local_lift_max": _local,
    "wing3d.local_moment_max": _moment,
    "wing3d.time_to_steady": _time,
}
