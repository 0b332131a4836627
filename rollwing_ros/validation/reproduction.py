"""The paper's numbers and figures from the physics core, beside the printed ones (the library
behind ``python -m rollwing_ros.reproduce``)."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from rollwing_ros.validation import aero_cases, figures, paper, rolling_cases
from rollwing_ros.validation.aero_notes import NOTES as AERO_NOTES
from rollwing_ros.validation.calibration_study import run_study
from rollwing_ros.validation.report import Note, deviations, entry_table
from rollwing_ros.validation.rolling_notes import NOTES as ROLLING_NOTES


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, np.floating | np.integer | np.bool_):
        return obj.item()
    return obj


def run_aero(out: Path, log: Any) -> tuple[dict[str, Any], list[str]]:
    """Table 1, Figs. 3-6, convergence and the independent checks."""
    res: dict[str, Any] = {}
    figs: list[str] = []
    log("Table 1 and Figs. 3-4 (2-D airfoil)")
    res["table1"], f34 = aero_cases.table1()
    figs += [figures.fig3(f34, out), figures.fig4(f34, out)]
    log("Figs. 5-6 (3-D wing)")
    res["wing3d"], f56 = aero_cases.wing3d()
    # The spanwise loads the local maxima come from: the moment note tests other reference axes.
    res["wing3d"]["span_loading"] = {
        "y": f56["y"],
        "cl_local": f56["cl_local"],
        "cm_quarter": f56["cm_local"],
    }
    figs += figures.fig5(f56, out) + figures.fig6(f56, out)
    log("convergence study")
    res["convergence"] = aero_cases.convergence()
    res["convergence"]["airfoil"] = aero_cases.airfoil_convergence()
    res["evidence"] = {
        "helmbold": aero_cases.helmbold_check(),
        "image_variants": aero_cases.image_variants(),
    }
    return res, figs


def aero_markdown(res: dict[str, Any]) -> list[str]:
    """The aerodynamic sections of REPRODUCTION.md."""
    t1 = res["table1"]
    conv2d = res["convergence"]["airfoil"]
    md = ["## Table 1: 2-D thin airfoil (km = 40, 160 wake elements, relaxation 0.992)", ""]
    md += entry_table(res, "table1")
    md += [
        "",
        "Exact theory: 2 pi and Glauert's flap formulas for 20 % chord surfaces, computed in "
        "`rollwing_ros/aero/thin_airfoil.py`. Steady values from the direct solve; the time-marched "
        f"values at tau = 40 agree to {abs(t1['time_marched_at_tau_40']['alpha'] / t1['CL_alpha']['computed'] - 1):.1e}.",
        "",
        f"`CM_ac_eta_te` differs from the paper by {abs(t1['CM_ac_eta_te']['difference']):.4f} "
        "(the issue asks for 0.01): ours is "
        f"{abs(t1['CM_ac_eta_te']['computed'] - t1['CM_ac_eta_te']['reference']):.4f} from Glauert's "
        "exact -0.64 and converges to it with km (below), while the paper's -0.65 lies beyond the "
        "exact value; a lattice of this kind approaches -0.64 from above, so the printed -0.65 is "
        "most likely a rounding or reading of its Fig. 4 rather than a value of this model.",
        "",
        "| km | CL_alpha | CL_eta_te | CL_eta_le | CM_ac_eta_te | CM_ac_eta_le |",
        "|---|---|---|---|---|---|",
    ]
    md += [
        f"| {r['km']} | {r['CL_alpha']:.4f} | {r['CL_eta_te']:.4f} | {r['CL_eta_le']:.4f} | "
        f"{r['CM_ac_eta_te']:.4f} | {r['CM_ac_eta_le']:.4f} |"
        for r in conv2d
    ]
    md += ["", "![Fig. 3](fig3_airfoil_step_lift.png) ![Fig. 4](fig4_airfoil_pressure.png)", ""]
    w = res["wing3d"]
    md += [
        "## Figs. 5-6: 3-D wing (km = 40, kn = 10, 80 wake elements, antisymmetric images)",
        "",
    ]
    md += entry_table(res, "wing3d")
    md += [
        "",
        "Time-marched steady state against the direct steady solve (relative): "
        + ", ".join(f"{k} {v:.1e}" for k, v in w["steady_march_vs_direct"].items())
        + ".",
        "Midspan is the strip centred at y = 0.55 of the span, the first that carries the surfaces "
        "(surfaces on the outer half; kn = 10 puts no strip centre at 0.5).",
        "",
        "![Fig. 5a](fig5a_wing_step_lift.png) ![Fig. 5b](fig5b_wing_midspan_pressure.png)",
        "![Fig. 6a](fig6a_wing_local_lift.png) ![Fig. 6b](fig6b_wing_local_moment.png)",
        "",
        "## Convergence of the 3-D coefficients",
        "",
        "| km | kn | CL_alpha | CL_eta_te | CL_eta_le |",
        "|---|---|---|---|---|",
    ]
    c = res["convergence"]
    md += [
        f"| {r['km']} | {r['kn']} | {r['alpha']:.4f} | {r['eta_te']:.4f} | {r['eta_le']:.5f} |"
        for r in c["refinement"]
    ]
    ex = c["extrapolated"]
    md += [
        "| extrapolated | | "
        + " | ".join(
            f"{ex[k]['extrapolated']:.4f} (p = {ex[k]['order']:.2f})"
            for k in ("alpha", "eta_te", "eta_le")
        )
        + " |",
        "",
        "Richardson extrapolation from the three finest lattices (refinement ratio 2, observed order p). "
        "Separately at kn = 10, km 10 -> 80 changes CL_alpha by "
        f"{100 * abs(c['km_at_kn10'][-1]['alpha'] / c['km_at_kn10'][0]['alpha'] - 1):.2f} %; at km = 40, "
        f"kn 5 -> 40 changes it by {100 * abs(c['kn_at_km40'][-1]['alpha'] / c['kn_at_km40'][0]['alpha'] - 1):.1f} %: "
        "the spanwise resolution dominates.",
        "",
        c["note"],
        "",
        "| wake elements | relaxation | CL_alpha at tau = 1 | at tau = 5 | time to steady |",
        "|---|---|---|---|---|",
    ]
    md += [
        f"| {r['n_wake']} | {r['relaxation']} | {r['CL_alpha_tau1']:.4f} | {r['CL_alpha_tau5']:.4f} | "
        f"{r['time_to_steady']:.2f} |"
        for r in c["wake"] + c["relaxation"]
    ]
    ev = res["evidence"]
    md += [
        "",
        "## Independent checks",
        "",
        f"- Complete rectangular wing, aspect ratio {ev['helmbold']['aspect_ratio']:g}: "
        f"C_L,alpha = {ev['helmbold']['vortex_lattice']:.4f}, Helmbold {ev['helmbold']['helmbold']:.4f} "
        f"({100 * ev['helmbold']['deviation']:+.1f} %).",
        "- Steady C_L of the 3-D wing for each image choice and root offset:",
        "",
        "| variant | CL_alpha | CL_eta_te | CL_eta_le |",
        "|---|---|---|---|",
    ]
    md += [
        f"| {k} | {v['alpha']:.4f} | {v['eta_te']:.4f} | {v['eta_le']:.5f} |"
        for k, v in ev["image_variants"].items()
    ]
    return md


def run_rolling(out: Path, log: Any) -> tuple[dict[str, Any], list[str]]:
    """Figs. 7-9 (numerical study), Figs. 10-17 (experiment) and the ROM convergence."""
    res: dict[str, Any] = {}
    log("Figs. 7-9 (rolling study)")
    res["rolling"], f79 = rolling_cases.rolling_study()
    figs = figures.rolling_figs(f79, out)
    log("Figs. 10-17 (theory vs experiment) with convergence")
    res["experiment"], f1017 = rolling_cases.experiment()
    figs += figures.experiment_figs(f1017, paper.EXPERIMENT, out)
    log("adaptive gearing")
    res["gearing"], fg = rolling_cases.gearing_study()
    figs.append(figures.gearing_fig(fg, out))
    log("reduced-order model convergence")
    res["rom"] = rolling_cases.rom_convergence()
    return res, figs


def rolling_markdown(res: dict[str, Any]) -> list[str]:
    """The rolling sections of REPRODUCTION.md."""
    ro = res["rolling"]
    md = ["## Figs. 7-9: rolling study (x_e = 0.3, K_alpha = 0.131 kgf m/rad, M_d = 0)", ""]
    md += entry_table(res, "rolling")
    md += [
        "",
        f"Torsional divergence: lambda = {ro['divergence_lambda']['stuck']:.2f} with the wing held, "
        f"{ro['divergence_lambda']['rolling']:.1f} rolling freely. The rigid wing's p l/U per radian "
        f"of eta_te is {ro['rigid_helix_per_rad']:.4f}.",
        "",
        "![Fig. 7](fig7_rolling_effectiveness.png) ![Fig. 8](fig8_twist.png) ![Fig. 9](fig9_p_tilde.png)",
        "",
        "## Figs. 10-17: theory against the experiment (17 % surfaces, x_e = c/4, K_alpha = 0.032 kgf m/rad, eta_te = 5 deg)",
        "",
    ]
    md += entry_table(res, "experiment")
    ex = res["experiment"]
    md += [
        "",
        "Friction band: the speeds around reversal between which the aerodynamic moment at rest "
        "is within the paper's M_d (the wing is held still). `converged.*`: Richardson "
        "extrapolation over lattices "
        + ", ".join(f"{r['km']}x{r['kn']}" for r in ex["convergence"])
        + ".",
        f"Rigid rig, r = 0, no friction: p l/U per radian of eta_te = {ex['rigid_helix_per_rad']['computed']:.4f} "
        f"(twin lattice), {ex['rigid_helix_per_rad']['converged']:.4f} extrapolated. The rigid roll rate "
        "changes sign "
        + ", ".join(f"{ex[k]['rigid_sign_changes']} times (r = {k})" for k in ("-1", "0", "1"))
        + ": the rigid rig has no reversal.",
        "Stop speeds on the falling branch (paper: 5.4, 5.2, 19.1 m/s): where the stop below "
        "the start comes from (sliding friction below the breakaway, or the wing's inertia while "
        "the tunnel slows, the paper's reading) is measured in the calibration section below.",
        "",
        "![Fig. 10](fig10_roll_rate_r0_flexible.png) ![Fig. 11](fig11_roll_rate_r0_rigid.png)",
        "![Fig. 12](fig12_roll_rate_r1_flexible.png) ![Fig. 13](fig13_roll_rate_r1_rigid.png)",
        "![Fig. 14](fig14_roll_rate_r-1_flexible.png) ![Fig. 15](fig15_roll_rate_r-1_rigid.png)",
        "![Fig. 16](fig16_summary_flexible.png) ![Fig. 17](fig17_summary_rigid.png)",
        "",
        "## Reduced-order model (Eq. 17) against the full order",
        "",
        f"Experimental rig, r = 0, U = {res['rom']['airspeed']} m/s, zero-inertia equations from rest; "
        f"{res['rom']['unknowns']} unknowns, {res['rom']['nonzero_modes']} non-zero eigenvalues.",
        "",
        "| R_a | transient error (tau >= 1) | steady error, with friction | 1 - abs(z) of first dropped mode |",
        "|---|---|---|---|",
    ]
    md += [
        f"| {r['R_a']} | {100 * r['transient_error']:.3f} % | {r['steady_error_with_friction']:.1e} | "
        f"{r['least_damping_dropped']:.3f} |"
        for r in res["rom"]["rows"]
    ]
    md += ["", "The static correction makes the steady state exact for every R_a.", ""]
    gr = res["gearing"]
    keys = [k for k in gr["table"][0] if k != "airspeed"]
    md += [
        "## Adaptive gearing (maximum roll rate within the deflection limits)",
        "",
        f"Limits +-{gr['limits_deg']:g} deg on both surfaces, experimental rig, no friction. The schedule "
        f"flips r at {gr['switching_speed']:.2f} m/s, the r = 0 reversal speed "
        f"({gr['reversal_speed_r0']:.2f} m/s), as the paper advises; it is at or above every fixed r "
        f"at every speed (smallest margin {gr['adaptive_minus_best_fixed_min']:.2e} rad/s) and keeps its "
        f"sign: {gr['adaptive_keeps_sign']}.",
        "",
        "| U (m/s) | " + " | ".join(keys) + " |",
        "|---|" + "---|" * len(keys),
    ]
    md += [
        f"| {row['airspeed']:.1f} | " + " | ".join(f"{row[k]:.2f}" for k in keys) + " |"
        for row in gr["table"]
    ]
    ca = gr["constant_authority"]
    md += [
        "",
        f"Constant roll authority p = {ca['target_roll_rate']:g} rad/s with the least total rotation: "
        + (
            f"not reachable within the limits at {', '.join(f'{v:.2f}' for v in ca['unreachable_speeds'])} m/s; "
            if ca["unreachable_speeds"]
            else "reachable over the whole range; "
        )
        + f"the largest total rotation used is {ca['max_total_deflection_deg']:.2f} deg.",
        "",
        "![gearing](gearing_adaptive_vs_fixed.png)",
    ]
    return md


def write_reproduction(
    out: Path,
    log: Callable[[str], None],
    forms: list[str] | None = None,
    steps: int | None = None,
) -> list[str]:
    """Compute everything, write ``out``/reproduction.json, REPRODUCTION.md and the figures;
    returns the figure paths."""
    out.mkdir(parents=True, exist_ok=True)
    results, figs = run_aero(out, log)
    rolling, rfigs = run_rolling(out, log)
    results.update(rolling)
    figs += rfigs
    notes: dict[str, Note] = {**AERO_NOTES, **ROLLING_NOTES}
    md = [
        "# Reproduction of Tang, Li & Dowell",
        "",
        "Generated by `python -m rollwing_ros.reproduce`; every number is computed by this run. "
        "Deviation = (computed - paper)/|paper|.",
        "",
    ]
    md += aero_markdown(results)
    md += ["", *rolling_markdown(results)]
    log("calibration on the paper's experimental speeds")
    study, study_md, study_figs = run_study(out, forms, steps)
    results["calibration"] = study
    figs += study_figs
    md += ["", *study_md]
    md += ["", "## Deviations over 5 % and their most likely causes", ""]
    md += deviations(results, notes)
    results["figures"] = figs
    (out / "reproduction.json").write_text(json.dumps(_jsonable(results), indent=2) + "\n")
    (out / "REPRODUCTION.md").write_text("\n".join(md) + "\n")
    return figs
