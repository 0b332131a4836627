"""Causes of the rolling-model deviations, each written from computed evidence in the results.

Every figure in a note's text is read from the results and formatted here; every claim that rests
on a computed fact is checked, and when the fact does not hold the note says so and leaves the
deviations it concerns unexplained (report.Account).
"""

from __future__ import annotations

from typing import Any

from rollwing_ros.aeroelastic.units import KGF
from rollwing_ros.validation.report import EXPLAIN_ABOVE, Account, Cause, Note, percent


def _half_unit(printed: float) -> float:
    """Half a unit of the last digit the paper prints: the precision of a rounded value."""
    digits = f"{abs(printed):.10f}".rstrip("0").split(".")[1]
    return 0.5 * 10.0 ** (-len(digits))


def _r(path: str) -> str:
    """The gearing ratio key of an ``experiment.<r>....`` or ``rolling.lambda_R.<r>`` path."""
    return path.split(".")[1] if path.startswith("experiment.") else path.rsplit(".", 1)[-1]


def _rs(keys: list[str]) -> str:
    return ", ".join(keys)


def _g_residual(over_g: float, printed: float) -> tuple[bool, str]:
    """Whether a lambda divided by g rounds to the paper's printed value, and the figures."""
    half = _half_unit(printed)
    return abs(over_g - printed) <= half, (
        f"{over_g:.3f} against {printed:g} +- {half:g} ({percent(over_g / printed - 1.0)})"
    )


def _reversal_corroboration(r: dict[str, Any], acc: Account) -> None:
    """The experiment's dimensional reversal speeds: a factor g in the aerodynamics would show."""
    e = r["experiment"]
    u = e["units_check"]
    devs = [
        e[k]["reversal_speed_no_friction"]["deviation"]
        for k in e
        if isinstance(e[k], dict) and "reversal_speed_no_friction" in e[k]
    ]
    kgf, si, paper = (
        u["reversal_speed_r0_kgf_reading"],
        u["reversal_speed_r0_newton_reading"],
        u["paper"],
    )
    facts = (
        f"the same model gives the experiment's dimensional reversal speeds to "
        f"{percent(min(devs))} .. {percent(max(devs))} (below); with the stiffness g times "
        f"smaller, as a factor g in its aerodynamics would act, it gives {si:.1f} m/s at r = 0 "
        f"instead of {kgf:.1f} against the paper's {paper:g} m/s"
    )
    acc.claim(
        max(abs(d) for d in devs) < abs(si / paper - 1.0),
        f"{facts[0].upper()}{facts[1:]}: the aerodynamics are not g times off.",
        f"{facts}: the reading with a factor g is as close to the paper as ours.",
    )


def _lambda_r(r: dict[str, Any], entries: dict[str, dict[str, Any]]) -> Cause:
    acc = Account(tuple(entries))
    lr = r["rolling"]["lambda_R"]
    ratios = {_r(p): e["computed"] / e["paper"] for p, e in entries.items()}
    lo, hi = min(ratios, key=lambda k: ratios[k]), max(ratios, key=lambda k: ratios[k])
    acc.say(
        f"Our lambda_R are {ratios[lo]:.2f} (r = {lo}) to {ratios[hi]:.2f} (r = {hi}) times the "
        f"paper's, about g = {KGF:.2f}. Divided by g they give "
        + ", ".join(f"r = {k}: {v['computed'] / KGF:.3f} vs {v['paper']:g}" for k, v in lr.items())
        + "."
    )
    held: list[tuple[str, str]] = []
    failed: list[tuple[str, str]] = []
    for p in entries:
        ok, figs = _g_residual(entries[p]["computed"] / KGF, entries[p]["paper"])
        (held if ok else failed).append((p, figs))
    if held:
        acc.say(
            f"To the paper's printed precision (half a unit of its last digit) that is the paper's "
            f"value for r = {_rs([_r(p) for p, _ in held])}: " + "; ".join(f for _, f in held) + "."
        )
    if failed:
        acc.refute(
            f"for r = {_rs([_r(p) for p, _ in failed])} the factor g leaves "
            + "; ".join(f for _, f in failed)
            + ", beyond the paper's printed precision, and nothing in the results accounts for "
            "the rest.",
            [p for p, _ in failed],
        )
    acc.say(
        "The physics is non-dimensional, so no unit choice moves our lambda_R; the most likely "
        "cause is the paper's lambda axis: rho U^2 c^3 / K_alpha evaluated with gravitational-metric "
        "density (rho/g, kgf s^2/m^4) over a stiffness in N m, a factor 1/g."
    )
    _reversal_corroboration(r, acc)
    return acc.cause()


def _switch(r: dict[str, Any], entries: dict[str, dict[str, Any]]) -> Cause:
    acc = Account(tuple(entries))
    s = r["rolling"]["sign_switch_lambda"]
    gap = s["computed"] / s["lambda_R_r0"] - 1.0
    acc.claim(
        abs(gap) <= EXPLAIN_ABOVE,
        f"The switch lambda, {s['computed']:.3f}, is our lambda_R at r = 0 ({s['lambda_R_r0']:.3f}, "
        f"{gap:+.1e} relative), as the paper says; the paper's switch is its own lambda_R at "
        "r = 0, so the deviation is that of lambda_R (see lambda_R).",
        f"the switch lambda {s['computed']:.3f} is {percent(gap)} from our lambda_R at r = 0 "
        f"({s['lambda_R_r0']:.3f}), not near it as the paper says.",
    )
    ok, figs = _g_residual(s["computed"] / KGF, s["paper"])
    acc.claim(
        ok,
        f"Divided by g = {KGF:.2f} it is {figs}: the paper's value to its printed precision.",
        f"divided by g = {KGF:.2f} it is {figs}, beyond the paper's printed precision.",
    )
    return acc.cause()


def _start(r: dict[str, Any], entries: dict[str, dict[str, Any]]) -> Cause:
    acc = Account(tuple(entries))
    e = r["experiment"]
    f = e["friction_calibrated"]
    per = f["per_r_from_paper_start_speeds_kgf_m"]
    cal, avg = f["moment_kgf_m"], f["paper_average_kgf_m"]
    u_d = e["0"]["start_speed_calibrated"]
    spread = max(per.values()) / min(per.values())
    hi, lo = max(per, key=lambda k: per[k]), min(per, key=lambda k: per[k])
    acc.say(
        "Start speeds follow from the friction moment and the rolling moment at rest. Calibrated "
        f"to start r = 0 at U_d = {u_d['computed']:.1f} m/s (measured {u_d['paper']:g}; Eqs. 24-25) "
        f"our M_d is {cal:.2e} kgf m, {percent(cal / avg - 1.0, digits=0)} on the paper's average "
        f"{avg:.2e}; from each r's own start speed we get "
        + ", ".join(f"r = {k}: {v:.2e}" for k, v in per.items())
        + " kgf m."
    )
    acc.claim(
        spread > 1.0 + EXPLAIN_ABOVE,
        f"That is a factor {spread:.2f} between r = {hi} and r = {lo}, a variation with r larger "
        "than the paper's 'small variation': no one M_d starts every r at its measured speed.",
        f"the moments each r's start speed needs agree to a factor {spread:.2f} (r = {hi} and "
        f"r = {lo}), so one M_d would start every r near its measured speed.",
    )
    # Each start deviates the way its moment mismatch says: too little friction starts it early.
    agree: list[tuple[str, str]] = []
    disagree: list[tuple[str, str]] = []
    for p, x in entries.items():
        k = _r(p)
        used, kind = (cal, "calibrated M_d") if p.endswith("_calibrated") else (avg, "paper's M_d")
        lattice = "converged" if ".converged." in p else "twin"
        item = (
            f"r = {k} ({lattice}, {kind} {used / per[k]:.2f} times what its start needs): "
            f"{percent(x['deviation'])}"
        )
        (agree if (used - per[k]) * x["deviation"] > 0.0 else disagree).append((p, item))
    if agree:
        acc.say(
            "Each start deviates the way its moment mismatch says (less friction than the start "
            "needs starts early, more starts late; the needed moments are the twin lattice's): "
            + "; ".join(i for _, i in agree)
            + "."
        )
    if disagree:
        acc.refute(
            "these starts deviate against their moment mismatch: "
            + "; ".join(i for _, i in disagree)
            + ".",
            [p for p, _ in disagree],
        )
    ll = r["wing3d"]["local_lift_max"]
    surf = {k: ll[k]["deviation"] for k in ("eta_te", "eta_le") if k in ll}
    figs = ", ".join(f"{percent(v)} ({k})" for k, v in surf.items())
    acc.claim(
        all(v < 0.0 for v in surf.values()),
        "The aerodynamic rolling moment at rest of this model is the likely difference (the 3-D "
        f"surface loads of Figs. 5-6 are also lower than printed: local peaks {figs}).",
        f"the 3-D surface loads of Figs. 5-6 are not all lower than printed (local peaks {figs}), "
        "so they do not point to a low rolling moment at rest.",
    )
    return acc.cause()


def _band(r: dict[str, Any], entries: dict[str, dict[str, Any]]) -> Cause:
    acc = Account(tuple(entries))
    e = r["experiment"]
    acc.say(
        "Our friction-band edges differ from the paper's theory by "
        + ", ".join(
            f"{percent(x['deviation'])} (r = {_r(p)}, {p.rsplit('.', 1)[-1]})"
            for p, x in entries.items()
        )
        + "."
    )
    keys = list(dict.fromkeys(_r(p) for p in entries))
    held: list[tuple[str, str]] = []
    failed: list[tuple[str, str]] = []
    for k in keys:
        band, pband = e[k]["friction_band"]["band"], e[k]["friction_band"]["paper_band"]
        rev = e[k]["reversal_speed_no_friction"]
        width, pwidth = band[1] - band[0], pband[1] - pband[0]
        item = (
            f"r = {k}: [{band[0]:.1f}, {band[1]:.1f}] m/s (width {width:.2f}) around "
            f"{rev['computed']:.2f} against [{pband[0]:g}, {pband[1]:g}] (width {pwidth:.2f}) "
            f"around {rev['paper']:g} ({percent(rev['deviation'])})"
        )
        ok = width < pwidth and band[0] <= rev["computed"] <= band[1] and rev["deviation"] > 0.0
        (held if ok else failed).append((k, item))
    if held:
        acc.say(
            "Our friction bands are narrower than the paper's theory bands and sit around our own "
            "reversal speed, which is above the paper's: " + "; ".join(i for _, i in held) + "."
        )
    if failed:
        acc.refute(
            "these bands are not narrower than the paper's around a reversal speed above the "
            "paper's: " + "; ".join(i for _, i in failed) + ".",
            [p for p in entries if _r(p) in {k for k, _ in failed}],
        )
    f = e["friction_calibrated"]
    ratio = f["moment_kgf_m"] / f["paper_average_kgf_m"]
    widen = {}
    for k in keys:
        band, cal = e[k]["friction_band"]["band"], e[k]["friction_band_calibrated_M_d"]
        widen[k] = ((cal[1] - cal[0]) / (band[1] - band[0]), cal)
    figs = "; ".join(
        f"r = {k}: [{c[0]:.1f}, {c[1]:.1f}] m/s, {w:.2f} times as wide"
        for k, (w, c) in widen.items()
    )
    acc.claim(
        all((w - 1.0) * (ratio - 1.0) > 0.0 for w, _ in widen.values()),
        "To first order the band's width is M_d over the slope of the rolling moment at reversal; "
        f"with the M_d calibrated from U_d ({ratio:.2f} times the paper's) it is {figs}.",
        f"with the M_d calibrated from U_d ({ratio:.2f} times the paper's) the bands do not widen "
        f"with M_d: {figs}.",
    )
    return acc.cause()


def _reversal(r: dict[str, Any], entries: dict[str, dict[str, Any]]) -> Cause:
    acc = Account(tuple(entries))
    e = r["experiment"]
    u = e["units_check"]
    devs = [x["deviation"] for x in entries.values()]
    acc.say(
        f"Our reversal speeds are {percent(min(devs))} .. {percent(max(devs))} off the paper's "
        "theory: "
        + ", ".join(
            f"r = {_r(p)}{' converged' if '.converged.' in p else ''} {percent(x['deviation'])}"
            for p, x in entries.items()
        )
        + "."
    )
    kgf, si, paper = (
        u["reversal_speed_r0_kgf_reading"],
        u["reversal_speed_r0_newton_reading"],
        u["paper"],
    )
    facts = (
        f"reading K_alpha as kgf m/rad gives {kgf:.1f} m/s at r = 0, as N m/rad {si:.1f} m/s, "
        f"against the paper's {paper:g} m/s"
    )
    acc.claim(
        abs(kgf - paper) < abs(si - paper),
        f"{facts[0].upper()}{facts[1:]}: the kilogram-force reading (x {KGF}) is confirmed.",
        f"{facts}: the kilogram-force reading is not the closer one.",
    )
    rows = e["convergence"]
    keys = list(dict.fromkeys(_r(p) for p in entries))
    lattice = f"{e['lattice']['km']}x{e['lattice']['kn']}"
    acc.say(
        "On the refinement path: "
        + "; ".join(
            f"r = {k}: "
            + ", ".join(
                f"{percent(row[k]['reversal_speed_no_friction'] / e[k]['reversal_speed_no_friction']['paper'] - 1.0)}"
                f" at {row['km']}x{row['kn']}"
                for row in rows
            )
            + f", {percent(e[k]['reversal_speed_no_friction']['deviation'])} at the twin's {lattice}, "
            f"{percent(e[k]['converged']['reversal_speed_no_friction']['deviation'])} extrapolated"
            for k in keys
        )
        + "."
    )
    conv = [p for p in entries if ".converged." in p]
    higher = [
        p
        for p in conv
        if e[_r(p)]["converged"]["reversal_speed_no_friction"]["computed"]
        > e[_r(p)]["reversal_speed_no_friction"]["computed"]
    ]
    if higher:
        acc.say(
            f"The converged (extrapolated) value is higher than at the twin's lattice (r = "
            f"{_rs([_r(p) for p in higher])}), most likely because finer spanwise strips lower "
            "the surface's rolling moment faster than the twist moment."
        )
    lower = [p for p in conv if p not in higher]
    if lower:
        acc.refute(
            f"for r = {_rs([_r(p) for p in lower])} the converged value is not higher than at "
            "the twin's lattice.",
            lower,
        )
    return acc.cause()


NOTES: dict[str, Note] = {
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
