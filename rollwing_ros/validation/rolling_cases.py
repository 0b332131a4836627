"""The rolling cases: the numerical study of Figs. 7-9 and theory vs experiment, Figs. 10-17."""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.optimize import brentq

from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.aeroelastic.friction import calibrate_friction
from rollwing_ros.aeroelastic.roll_curves import RigCurves
from rollwing_ros.aeroelastic.steady import SteadyAeroelastic
from rollwing_ros.aeroelastic.units import KGF
from rollwing_ros.validation import paper
from rollwing_ros.validation.aero_cases import richardson
from rollwing_ros.validation.entry import entry

GEARINGS = (3.0, 2.0, 1.0, 0.0, -1.0, -2.0)
EXPERIMENT_GEARINGS = (-1.0, 0.0, 1.0)
CONVERGENCE_PATH = ((10, 5), (20, 10), (40, 20), (80, 40))


def _key(r: float) -> str:
    return str(int(r)) if float(r).is_integer() else str(r)


# ------------------------------------------------------------------ numerical study, Figs. 7-9
def rolling_study(n_lambda: int = 200) -> tuple[dict[str, Any], dict[str, Any]]:
    """RE, twist and P_tilde against lambda for each r; lambda_R beside the paper's values."""
    cfg = load_config("numerical_study")
    model = SteadyAeroelastic(cfg.build_lattice(), cfg.elastic_axis)
    eta = 1.0  # the model is linear in the surface rotations: results are per radian of eta_te
    lam_r = {_key(r): model.reversal_lambda(eta, r * eta) for r in GEARINGS}
    lam = np.linspace(12.0 / n_lambda, 12.0, n_lambda)
    rigid = model.solve(lam, eta, 0.0, spring_locked=True)
    curves: dict[str, Any] = {"lam": lam, "RE": {}, "twist": {}, "P_tilde": {}}
    for r in GEARINGS:
        flex = model.solve(lam, eta, r * eta)
        rig = model.solve(lam, eta, r * eta, spring_locked=True)
        curves["RE"][_key(r)] = flex.helix / rig.helix
        curves["twist"][_key(r)] = flex.alpha / eta
        curves["P_tilde"][_key(r)] = np.sqrt(lam) * flex.helix / eta

    # Where does flipping the sign of r pay? |P_tilde(-r)| overtakes |P_tilde(r)| (r = 2).
    def gain(lmb: float) -> float:
        up = model.solve(lmb, eta, 2.0 * eta).helix[0]
        down = model.solve(lmb, eta, -2.0 * eta).helix[0]
        return abs(down) - abs(up)

    switch = float(brentq(gain, 1e-3, lam_r["0"] * 1.5))
    res: dict[str, Any] = {
        "lambda_R": {
            k: entry(v, paper.LAMBDA_R[k], lambda_R_over_g=v / KGF) for k, v in lam_r.items()
        },
        "sign_switch_lambda": entry(
            switch,
            paper.LAMBDA_R["0"],
            lambda_R_r0=lam_r["0"],
            note="lambda above which r = -2 gives more |roll rate| than r = +2; the paper says "
            "near lambda_R at r = 0",
        ),
        "divergence_lambda": {
            "stuck": model.divergence_lambda(rolling=False),
            "rolling": model.divergence_lambda(rolling=True),
        },
        "rigid_helix_per_rad": float(rigid.helix[0] / eta),
    }
    return res, curves


# ------------------------------------------------------------------ experiment, Figs. 10-17
def _experiment_numbers(curves: RigCurves, r: float, calibrated: float) -> dict[str, float]:
    m = curves.cfg.friction_moment
    return {
        "reversal_speed_no_friction": curves.reversal_speed(r),
        "friction_band_low": curves.friction_band(r, m)[0],
        "friction_band_high": curves.friction_band(r, m)[1],
        "start_speed": curves.start_speed(r, m),
        "start_speed_calibrated": curves.start_speed(r, calibrated),
    }


def experiment() -> tuple[dict[str, Any], dict[str, Any]]:
    """Theory against the experiment's printed speeds for r = -1, 0, 1 (flexible and rigid)."""
    cfg = load_config("experimental_rig")
    curves = RigCurves(cfg)
    cal = calibrate_friction(curves.model, cfg, paper.CALIBRATION_SPEED, 0.0)
    res: dict[str, Any] = {
        "friction_calibrated": {
            "moment_N_m": cal,
            "moment_kgf_m": cal / KGF,
            "paper_average_kgf_m": cfg.friction_moment / KGF,
            "per_r_from_paper_start_speeds_kgf_m": {
                _key(r): calibrate_friction(
                    curves.model, cfg, paper.EXPERIMENT[_key(r)]["start_speed"], r
                )
                / KGF
                for r in EXPERIMENT_GEARINGS
            },
        }
    }
    # Convergence: the same numbers on a refinement path, steady only (no wake needed).
    conv_rows = []
    for km, kn in CONVERGENCE_PATH:
        c = cfg.with_(lattice=cfg.lattice.__class__(km=km, kn=kn, n_wake=1))
        cc = RigCurves(c)
        cal_c = calibrate_friction(cc.model, c, paper.CALIBRATION_SPEED, 0.0)
        row: dict[str, Any] = {
            "km": km,
            "kn": kn,
            "rigid_helix_per_rad": float(
                cc.model.solve(1.0, 1.0, 0.0, spring_locked=True).helix[0]
            ),
        }
        for r in EXPERIMENT_GEARINGS:
            row[_key(r)] = _experiment_numbers(cc, r, cal_c)
        conv_rows.append(row)

    figs: dict[str, Any] = {"U": np.linspace(0.5, 32.0, 316), "curves": {}}
    for r in EXPERIMENT_GEARINGS:
        k = _key(r)
        p = paper.EXPERIMENT[k]
        nums = _experiment_numbers(curves, r, cal)
        conv = {
            name: richardson([row[k][name] for row in conv_rows])["extrapolated"] for name in nums
        }
        res[k] = {
            "reversal_speed_no_friction": entry(
                nums["reversal_speed_no_friction"], p["reversal_speed_no_friction"]
            ),
            "friction_band": {
                "band": [nums["friction_band_low"], nums["friction_band_high"]],
                "paper_band": p["friction_band"],
                "low": entry(nums["friction_band_low"], p["friction_band"][0]),
                "high": entry(nums["friction_band_high"], p["friction_band"][1]),
            },
            "friction_band_calibrated_M_d": curves.friction_band(r, cal),
            "start_speed": entry(nums["start_speed"], p["start_speed"]),
            "start_speed_calibrated": entry(nums["start_speed_calibrated"], p["start_speed"]),
            "stop_speed_paper": p["stop_speed"],
            "converged": {
                "reversal_speed_no_friction": entry(
                    conv["reversal_speed_no_friction"], p["reversal_speed_no_friction"]
                ),
                "friction_band": [conv["friction_band_low"], conv["friction_band_high"]],
                "start_speed": entry(conv["start_speed"], p["start_speed"]),
                "start_speed_calibrated": entry(conv["start_speed_calibrated"], p["start_speed"]),
            },
        }
        U = figs["U"]
        figs["curves"][k] = {
            (locked, fr): curves.roll_rate(U, r, cfg.friction_moment if fr else 0.0, locked)
            for locked in (False, True)
            for fr in (False, True)
        }
        rigid = figs["curves"][k][(True, False)]
        res[k]["rigid_sign_changes"] = int(np.count_nonzero(np.diff(np.sign(rigid)) != 0))
    res["rigid_helix_per_rad"] = {
        "computed": float(curves.model.solve(1.0, 1.0, 0.0, spring_locked=True).helix[0]),
        "converged": richardson([row["rigid_helix_per_rad"] for row in conv_rows])["extrapolated"],
        "lattices": [(row["km"], row["kn"], row["rigid_helix_per_rad"]) for row in conv_rows],
    }
    res["convergence"] = conv_rows
    # Units check: the same model with the stiffness read as N m/rad instead of kgf m/rad.
    si = RigCurves(cfg.with_(torsional_stiffness=cfg.torsional_stiffness / KGF), curves.model)
    res["units_check"] = {
        "reversal_speed_r0_kgf_reading": curves.reversal_speed(0.0),
        "reversal_speed_r0_newton_reading": si.reversal_speed(0.0),
        "paper": paper.EXPERIMENT["0"]["reversal_speed_no_friction"],
    }
    res["lattice"] = {"km": cfg.lattice.km, "kn": cfg.lattice.kn}
    return res, figs


# ------------------------------------------------------------------ reduced-order model, Eq. 17
def rom_convergence(airspeed: float = 15.0, n_steps: int = 400) -> dict[str, Any]:
    """ROM against the full-order model: steady states and transients for growing R_a.

    Experimental rig, r = 0, flexible, the paper's zero-inertia equations from rest. The transient
    error is the largest roll-rate difference over tau = 1 .. n_steps dx, relative to the steady
    roll rate (the first steps are the impulsive added-mass response that no truncated modal set
    carries).
    """
    from rollwing_ros.aeroelastic.rom import ModalBasis, ReducedOrderStepper
    from rollwing_ros.aeroelastic.stepping import (
        AeroStepper,
        FullOrderStepper,
        march_to_steady,
        solve_zero_inertia,
    )

    cfg = load_config("experimental_rig")
    model = SteadyAeroelastic(cfg.build_lattice(), cfg.elastic_axis)
    lam = cfg.lam(airspeed)
    fr = cfg.friction_moment / cfg.dynamic_pressure_scale(airspeed)

    def history(st: AeroStepper) -> np.ndarray:
        st.reset()
        out = np.zeros(n_steps)
        for k in range(n_steps):
            s = solve_zero_inertia(st.predict(cfg.eta_te, 0.0), 1.0 / lam, 0.0, False)
            st.commit(s.alpha, s.p_bar)
            out[k] = s.p_bar
        return out

    full = history(FullOrderStepper(model.aero, cfg.elastic_axis))
    direct = model.solve(lam, cfg.eta_te, 0.0, fr).p_bar[0]
    p_ss = model.solve(lam, cfg.eta_te, 0.0).p_bar[0]
    basis = ModalBasis.compute(model.aero)
    first = model.lattice.km  # tau = 1
    rows = []
    for n in (8, 16, 32, 64, 128):
        rom = ReducedOrderStepper(model.aero, cfg.elastic_axis, n, basis)
        h = history(rom)
        steady, _ = march_to_steady(rom, 1.0 / lam, cfg.eta_te, 0.0, fr)
        rows.append(
            {
                "R_a": rom.n_modes,
                "transient_error": float(np.max(np.abs(h[first:] - full[first:])) / abs(p_ss)),
                "steady_error_with_friction": float(abs(steady.p_bar - direct) / abs(direct)),
                "least_damping_dropped": float(1.0 - abs(basis.z[rom.n_modes])),
            }
        )
    return {
        "airspeed": airspeed,
        "rows": rows,
        "nonzero_modes": int(np.sum(np.abs(basis.z) > 1e-9)),
        "unknowns": model.lattice.n_unknowns,
    }


# ------------------------------------------------------------------ adaptive gearing (issue 6)
def gearing_study(max_deg: float = 5.0) -> tuple[dict[str, Any], dict[str, Any]]:
    """Roll rate against U (5-35 m/s) for the max-roll schedule beside fixed r, same limits."""
    from rollwing_ros.aeroelastic import gearing as g

    cfg = load_config("experimental_rig")
    model = SteadyAeroelastic(cfg.build_lattice(), cfg.elastic_axis)
    u = np.linspace(5.0, 35.0, 121)
    s = g.sensitivities(model, cfg, u)
    lim = np.radians(max_deg)
    adaptive = g.max_roll_rate(s, lim, lim, cfg.chord)
    fixed = {
        _key(r): g.fixed_gearing(s, r, lim, lim, cfg.chord)
        for r in (-2.0, -1.0, 0.0, 1.0, 2.0, 3.0)
    }
    margin = min(float(np.min(adaptive.roll_rate - f.roll_rate)) for f in fixed.values())
    # Constant roll authority: one target over the whole range, least total deflection.
    target = 6.0
    const = g.least_deflection(s, target, lim, lim, cfg.chord)
    unreachable = u[~const.reachable]
    res = {
        "limits_deg": max_deg,
        "switching_speed": float(g.switching_speeds(s)[0]),
        "reversal_speed_r0": RigCurves(cfg, model).reversal_speed(0.0),
        "adaptive_minus_best_fixed_min": margin,
        "adaptive_keeps_sign": bool(np.all(adaptive.roll_rate > 0.0)),
        "constant_authority": {
            "target_roll_rate": target,
            "unreachable_below": float(unreachable.max()) if unreachable.size else None,
            "unreachable_speeds": unreachable.tolist(),
            "max_total_deflection_deg": float(
                np.degrees(np.max(np.abs(const.eta_te) + np.abs(const.eta_le)))
            ),
        },
        "table": [
            {
                "airspeed": float(u[i]),
                "adaptive": float(adaptive.roll_rate[i]),
                **{f"r={k}": float(f.roll_rate[i]) for k, f in fixed.items()},
            }
            for i in range(0, u.size, 10)
        ],
    }
    return res, {
        "U": u,
        "adaptive": adaptive.roll_rate,
        "fixed": {k: f.roll_rate for k, f in fixed.items()},
    }
