"""The aerodynamic validation cases: Table 1 and Figs. 3-4 (2-D), Figs. 5-6 (3-D), convergence."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from rollwing_ros.aero import loads
from rollwing_ros.aero import thin_airfoil as ta
from rollwing_ros.aero.lattice import ControlSurface, Lattice
from rollwing_ros.aero.uvlm import VortexLattice
from rollwing_ros.validation import paper
from rollwing_ros.validation.entry import entry

#: The three unit step inputs of the validation (alpha = 1 rad, eta_le = 1 rad, eta_te = 1 rad).
STEP_INPUTS = {"alpha": {"alpha": 1.0}, "eta_te": {"eta_te": 1.0}, "eta_le": {"eta_le": 1.0}}

#: Chord of both validation surfaces (20 % c).
VALIDATION_SURFACE_CHORD = 0.2


def airfoil_lattice(km: int = 40, n_wake: int = 160, relaxation: float = 0.992) -> Lattice:
    """The 2-D airfoil of Table 1: km = 40, 160 wake elements, 20 % chord surfaces."""
    s = ControlSurface(VALIDATION_SURFACE_CHORD)
    return Lattice.airfoil(km=km, n_wake=n_wake, relaxation=relaxation, te=s, le=s)


def wing_lattice(
    km: int = 40, kn: int = 10, n_wake: int = 80, relaxation: float = 0.992, **kw: Any
) -> Lattice:
    """The 3-D wing of the numerical study: l = c, root at r_f/c = 0.125, 20 % chord surfaces on the
    outer half span, antisymmetric images (the defaults)."""
    s = ControlSurface(VALIDATION_SURFACE_CHORD, 0.5, 1.0)
    return Lattice.wing(
        span=1.0,
        root=1.27 / 10.16,
        km=km,
        kn=kn,
        n_wake=n_wake,
        relaxation=relaxation,
        te=s,
        le=s,
        **kw,
    )


@dataclass
class SteadyLoads:
    """Steady loads of one unit input: pressure (kn, km), local and total lift, local moments."""

    dp: np.ndarray
    cl_local: np.ndarray
    cm_quarter: np.ndarray
    cl_total: float


def steady_loads(model: VortexLattice) -> dict[str, SteadyLoads]:
    """Direct steady solution (Gamma^{t+1} = Gamma^t) for each unit input."""
    lat = model.lattice
    rhs = np.column_stack([model.downwash(**kw) for kw in STEP_INPUTS.values()])
    g = model.steady(rhs)
    out = {}
    for k, name in enumerate(STEP_INPUTS):
        dp = loads.pressure(lat, g[:, k])
        cl = loads.local_lift_coefficient(lat, dp)
        out[name] = SteadyLoads(
            dp,
            cl,
            loads.local_moment_coefficient(lat, dp, 0.25),
            loads.total_lift_coefficient(lat, cl),
        )
    return out


def lift_history(model: VortexLattice, n_steps: int) -> dict[str, np.ndarray]:
    """Total lift coefficient after each unit step input, Eq. 11 with Eqs. 19-22; index k is tau = k dx."""
    lat = model.lattice
    marcher = model.marcher()
    out = {}
    for name, kw in STEP_INPUTS.items():
        g = marcher.step_response(model.downwash(**kw), n_steps)
        cl = np.zeros(n_steps + 1)
        for k in range(1, n_steps + 1):
            dp = loads.pressure(lat, g[k], g[k - 1])
            cl[k] = loads.total_lift_coefficient(lat, loads.local_lift_coefficient(lat, dp))
        out[name] = cl
    return out


def settling_time(tau: np.ndarray, cl: np.ndarray, steady: float, tol: float = 0.01) -> float:
    """First tau after which the lift stays within ``tol`` (relative) of its steady value."""
    outside = np.nonzero(np.abs(cl - steady) > tol * abs(steady))[0]
    if outside.size == 0:
        return float(tau[0])
    last = outside[-1]
    return float(tau[min(last + 1, tau.size - 1)])


# ---------------------------------------------------------------------------------- Table 1
def table1() -> tuple[dict[str, Any], dict[str, Any]]:
    """Table 1 (steady 2-D coefficients) and the data of Figs. 3-4.

    Returns (table entries for the JSON, figure data).
    """
    lat = airfoil_lattice()
    model = VortexLattice.assemble(lat)
    st = steady_loads(model)
    e = VALIDATION_SURFACE_CHORD
    exact = {
        "CL_alpha": 2.0 * np.pi,
        "CL_eta_te": ta.te_flap_cl(e),
        "CL_eta_le": ta.le_flap_cl(e),
        "CM_ac_alpha": 0.0,
        "CM_ac_eta_te": ta.te_flap_cm_quarter(e),
        "CM_ac_eta_le": ta.le_flap_cm_quarter(e),
    }
    computed = {
        "CL_alpha": st["alpha"].cl_total,
        "CL_eta_te": st["eta_te"].cl_total,
        "CL_eta_le": st["eta_le"].cl_total,
        "CM_ac_alpha": float(st["alpha"].cm_quarter[0]),
        "CM_ac_eta_te": float(st["eta_te"].cm_quarter[0]),
        "CM_ac_eta_le": float(st["eta_le"].cm_quarter[0]),
    }
    table = {k: entry(computed[k], paper.TABLE1[k], exact[k]) for k in paper.TABLE1}
    n_steps = 40 * lat.km
    hist = lift_history(model, n_steps)
    tau = np.arange(n_steps + 1) * lat.dx
    figs = {
        "tau": tau,
        "cl": hist,
        "wagner": 2.0 * np.pi * ta.wagner(2.0 * tau),
        "x": lat.x_vortex[: lat.km],
        "dp": {k: v.dp[0] for k, v in st.items()},
    }
    table["lattice"] = {"km": lat.km, "n_wake": lat.n_wake, "relaxation": lat.relaxation}
    table["time_marched_at_tau_40"] = {k: float(v[-1]) for k, v in hist.items()}
    return table, figs


# ---------------------------------------------------------------------------------- 3-D wing
def _peak(values: np.ndarray, where: np.ndarray, sign: float) -> tuple[float, float]:
    i = int(np.argmax(sign * values))
    return float(values[i]), float(where[i])


def wing3d() -> tuple[dict[str, Any], dict[str, Any]]:
    """The 3-D numerical study (Figs. 5-6) at the paper's lattice; returns (entries, figure data)."""
    lat = wing_lattice()
    model = VortexLattice.assemble(lat)
    st = steady_loads(model)
    res: dict[str, Any] = {}
    for name in STEP_INPUTS:
        res[f"CL_{name}"] = entry(st[name].cl_total, paper.WING3D[f"CL_{name}"])

    n_steps = 20 * lat.km
    hist = lift_history(model, n_steps)
    tau = np.arange(n_steps + 1) * lat.dx
    t_ss = {k: settling_time(tau, hist[k], st[k].cl_total) for k in STEP_INPUTS}
    res["time_to_steady"] = entry(
        max(t_ss.values()),
        paper.WING3D["time_to_steady"],
        per_input=t_ss,
        criterion="lift stays within 1 % of the direct steady solution",
    )
    res["steady_march_vs_direct"] = {
        k: float(abs(hist[k][-1] - st[k].cl_total) / abs(st[k].cl_total)) for k in STEP_INPUTS
    }

    x = lat.x_vortex[: lat.km]
    # "Midspan": the strip just outboard of y = l/2, the first one that carries the surfaces.
    mid = int(np.searchsorted(lat.span_station, 0.5))
    aft = x > 0.1
    le_val, le_x = _peak(st["eta_le"].dp[mid][aft], x[aft], -1.0)
    p_le = paper.WING3D["midspan_peak_eta_le"]
    res["midspan_peak_eta_le"] = entry(
        le_val, p_le["value"], x=le_x, paper_x=p_le["x"], strip_y=float(lat.span_station[mid])
    )
    aft = x > 0.5
    te_val, te_x = _peak(st["eta_te"].dp[mid][aft], x[aft], 1.0)
    p_te = paper.WING3D["midspan_peak_eta_te"]
    res["midspan_peak_eta_te"] = entry(
        te_val, p_te["value"], x=te_x, paper_x=p_te["x"], strip_y=float(lat.span_station[mid])
    )
    y = lat.span_station
    for kind, attr in (("local_lift_max", "cl_local"), ("local_moment_max", "cm_quarter")):
        res[kind] = {}
        for name in STEP_INPUTS:
            target = paper.WING3D[kind][name]
            vals = getattr(st[name], attr)
            val, where = _peak(vals, y, np.sign(target["value"]))
            res[kind][name] = entry(val, target["value"], y=where, paper_y=target["y"])
    res["local_moment_reference_axis"] = "quarter chord, nose up positive, on (1/2) rho U^2 c^2"
    res["lattice"] = {
        "km": lat.km,
        "kn": lat.kn,
        "n_wake": lat.n_wake,
        "unknowns": lat.n_unknowns,
        "relaxation": lat.relaxation,
    }
    figs = {
        "tau": tau,
        "cl": hist,
        "x": x,
        "y": y,
        "mid_y": float(y[mid]),
        "dp_mid": {k: v.dp[mid] for k, v in st.items()},
        "cl_local": {k: v.cl_local for k, v in st.items()},
        "cm_local": {k: v.cm_quarter for k, v in st.items()},
    }
    return res, figs


def image_variants() -> dict[str, dict[str, float]]:
    """Steady C_L of the 3-D wing with each image choice and root offset: evidence for the report."""
    out = {}
    for images in ("antisymmetric", "symmetric", "none"):
        for root in (1.27 / 10.16, 0.0):
            st = steady_loads(_wing_variant(images, root))
            out[f"{images}, root {root:.3f}"] = {k: v.cl_total for k, v in st.items()}
    return out


def _wing_variant(images: str, root: float) -> VortexLattice:
    s = ControlSurface(VALIDATION_SURFACE_CHORD, 0.5, 1.0)
    lat = Lattice.wing(span=1.0, root=root, km=40, kn=10, n_wake=80, te=s, le=s, images=images)  # type: ignore[arg-type]
    return VortexLattice.assemble(lat)


def helmbold_check(aspect_ratio: float = 2.0) -> dict[str, float]:
    """A second, independent check of the 3-D lattice: a complete rectangular wing (symmetric images,
    no fuselage gap) against Helmbold's low-aspect-ratio formula 2 pi A / (2 + sqrt(A^2 + 4))."""
    lat = Lattice.wing(
        span=aspect_ratio / 2.0, root=0.0, km=40, kn=20, n_wake=80, images="symmetric"
    )
    model = VortexLattice.assemble(lat)
    g = model.steady(model.downwash(alpha=1.0))
    cl = loads.total_lift_coefficient(
        lat, loads.local_lift_coefficient(lat, loads.pressure(lat, g))
    )
    helm = 2.0 * np.pi * aspect_ratio / (2.0 + np.sqrt(aspect_ratio**2 + 4.0))
    return {
        "aspect_ratio": aspect_ratio,
        "vortex_lattice": cl,
        "helmbold": float(helm),
        "deviation": float((cl - helm) / helm),
    }


# ---------------------------------------------------------------------------------- convergence
def richardson(values: list[float], ratio: float = 2.0) -> dict[str, float]:
    """Richardson extrapolation from the last three values of a refinement by ``ratio``.

    The observed order p = log_ratio((f1 - f2)/(f2 - f3)); when the differences do not shrink
    monotonically, p = 1 is assumed and said so.
    """
    f1, f2, f3 = values[-3:]
    d1, d2 = f1 - f2, f2 - f3
    if d1 != 0.0 and d2 != 0.0 and d1 * d2 > 0.0 and abs(d2) < abs(d1):
        p = float(np.log(d1 / d2) / np.log(ratio))
        assumed = False
    else:
        p, assumed = 1.0, True
    ext = f3 + (f3 - f2) / (ratio**p - 1.0)
    return {
        "extrapolated": float(ext),
        "order": p,
        "order_assumed": assumed,
        "last_change": float(abs(d2) / abs(f3)) if f3 != 0.0 else float(abs(d2)),
    }


def _steady_cl(km: int, kn: int) -> dict[str, float]:
    # The steady solution does not depend on the wake (it vanishes), so one wake element suffices.
    st = steady_loads(VortexLattice.assemble(wing_lattice(km=km, kn=kn, n_wake=1)))
    return {k: v.cl_total for k, v in st.items()}


def convergence() -> dict[str, Any]:
    """Steady 3-D coefficients against km and kn, and the transient against wake length and relaxation."""
    out: dict[str, Any] = {}
    path = [(10, 5), (20, 10), (40, 20), (80, 40)]
    rows = [{"km": km, "kn": kn, **_steady_cl(km, kn)} for km, kn in path]
    out["refinement"] = rows
    out["extrapolated"] = {name: richardson([r[name] for r in rows]) for name in STEP_INPUTS}
    out["km_at_kn10"] = [{"km": km, **_steady_cl(km, 10)} for km in (10, 20, 40, 80)]
    out["kn_at_km40"] = [{"kn": kn, **_steady_cl(40, kn)} for kn in (5, 10, 20, 40)]
    out["wake"] = [_transient(n_wake=n, relaxation=0.992) for n in (40, 80, 160, 320)]
    out["relaxation"] = [_transient(n_wake=80, relaxation=r) for r in (0.95, 0.98, 0.992, 0.998)]
    out["note"] = (
        "Steady coefficients are exactly independent of wake length and relaxation (the steady wake "
        "vanishes); those two only shape the transient, reported as C_L,alpha at tau = 1 and 5 and "
        "the time to steady state."
    )
    return out


def _transient(n_wake: int, relaxation: float) -> dict[str, float]:
    lat = wing_lattice(n_wake=n_wake, relaxation=relaxation)
    model = VortexLattice.assemble(lat)
    n_steps = 20 * lat.km
    g = model.marcher().step_response(model.downwash(alpha=1.0), n_steps)
    cl = np.zeros(n_steps + 1)
    for k in range(1, n_steps + 1):
        dp = loads.pressure(lat, g[k], g[k - 1])
        cl[k] = loads.total_lift_coefficient(lat, loads.local_lift_coefficient(lat, dp))
    steady = steady_loads(model)["alpha"].cl_total
    tau = np.arange(n_steps + 1) * lat.dx
    return {
        "n_wake": n_wake,
        "relaxation": relaxation,
        "CL_alpha_tau1": float(cl[lat.km]),
        "CL_alpha_tau5": float(cl[5 * lat.km]),
        "time_to_steady": settling_time(tau, cl, steady),
    }


def airfoil_convergence() -> list[dict[str, float]]:
    """Steady 2-D coefficients against km (the steady solution does not depend on the wake)."""
    rows = []
    for km in (20, 40, 80, 160):
        st = steady_loads(VortexLattice.assemble(airfoil_lattice(km=km, n_wake=1)))
        rows.append(
            {
                "km": km,
                **{f"CL_{k}": v.cl_total for k, v in st.items()},
                **{f"CM_ac_{k}": float(v.cm_quarter[0]) for k, v in st.items()},
            }
        )
    return rows
