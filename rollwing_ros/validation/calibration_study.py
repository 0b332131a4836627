"""The paper's experiment as a measurement (REPRODUCTION.md): the twin calibrated on the r = 0
speeds alone predicts r = +1 and r = -1, held out, against the experiment and the paper's own
theory; then calibrated on every printed speed (rollwing_ros.calibration, paper_speeds.yaml)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.calibration import output
from rollwing_ros.calibration.fit import FitResult, calibrate, match_event
from rollwing_ros.calibration.measurements import Run
from rollwing_ros.calibration.parameters import DEFAULT_FIT, PARAMETERS
from rollwing_ros.calibration.speeds import PAPER_SPEEDS, read_speeds
from rollwing_ros.calibration.stick_model import StickModel, starting_point
from rollwing_ros.rig.twin_config import twin_from_dict
from rollwing_ros.validation import paper

#: The paper's theory (with friction) beside each printed experimental event, where it prints one.
THEORY_KEYS = {
    "rising band low (stop)": ("friction_band", 0),
    "rising band high (start)": ("friction_band", 1),
    "falling band high (stop)": ("friction_band", 1),
    "falling band low (start)": ("friction_band", 0),
}


def _events(model: StickModel, run: Run, theta: dict[str, float]) -> list[float | None]:
    _, events = model.scan(theta, run.path)
    used: set[int] = set()
    out = []
    for e in run.events:
        m = match_event(events, e.kind, e.position, used)
        out.append(None if m is None else round(m.airspeed, 2))
    return out


def _params(res: FitResult) -> dict[str, Any]:
    return {
        n: {
            "value": res.values[n],
            "ci95": res.ci95.get(n),
            "held": res.held.get(n),
        }
        for n in DEFAULT_FIT
    }


def run_study(out: Path) -> tuple[dict[str, Any], list[str], list[str]]:
    """Fit, predict, tabulate; returns (results, markdown lines, figure names)."""
    cfg = load_config("experimental_rig")
    model = StickModel(cfg)
    start = starting_point(model, cfg, twin_from_dict(cfg.extra["twin"]))
    runs = read_speeds(PAPER_SPEEDS)
    r0 = [r for r in runs if r.name == "r0_flexible"]
    fit_r0 = calibrate(model, r0, start, DEFAULT_FIT)
    fit_all = calibrate(model, runs, start, DEFAULT_FIT)
    rows: list[dict[str, Any]] = []
    for run in runs:
        r = run.name.split("_")[0][1:]
        ev = {
            k: _events(model, run, th)
            for k, th in (("twin", start), ("r0", fit_r0.values), ("all", fit_all.values))
        }
        for i, e in enumerate(run.events):
            label = e.label.removeprefix(run.name + " ")
            key = THEORY_KEYS.get(label)
            theory = None
            if key is not None:
                theory = paper.EXPERIMENT[r][key[0]][key[1]]
            rows.append(
                {
                    "run": run.name,
                    "event": label,
                    "experiment": e.speed,
                    "paper_theory": theory,
                    "twin": ev["twin"][i],
                    "calibrated_r0": ev["r0"][i],
                    "calibrated_all": ev["all"][i],
                    "held_out": run.name != "r0_flexible",
                }
            )

    def rms(key: str, held_out: bool | None) -> float | None:
        d = [
            (row[key] - row["experiment"]) ** 2
            for row in rows
            if row[key] is not None and (held_out is None or row["held_out"] == held_out)
        ]
        return round((sum(d) / len(d)) ** 0.5, 3) if d else None

    summary = {
        key: {"r0": rms(key, False), "held_out": rms(key, True), "all": rms(key, None)}
        for key in ("paper_theory", "twin", "calibrated_r0", "calibrated_all")
    }
    excluded = [why for run in runs for why in run.excluded]
    results = {
        "start": start,
        "calibrated_r0": _params(fit_r0),
        "calibrated_all": _params(fit_all),
        "chi2_reduced": {"r0": fit_r0.chi2_reduced, "all": fit_all.chi2_reduced},
        "events": rows,
        "rms": summary,
        "excluded": excluded,
    }
    out.mkdir(parents=True, exist_ok=True)
    fig = out / "calibration_paper_speeds"
    s = output.summary(model, runs, fit_all, {"config": cfg.name})
    labels = ("calibrated on r = 0", "calibrated on all")
    output.figure(model, runs, s, fit_r0.values, fit_all.values, fig, labels)
    return results, markdown(results), [fig.with_suffix(".png").name]


def _fmt(v: float | None, nd: int = 2) -> str:
    return "-" if v is None else f"{v:.{nd}f}"


def markdown(res: dict[str, Any]) -> list[str]:
    md = [
        "## The paper's experiment as a measurement: calibration and held-out prediction",
        "",
        "`python -m rollwing_ros.calibrate --speeds paper` fits the stick model (the steady "
        "model with the twin's breakaway and sliding friction, rollwing_ros.calibration) to the "
        "experimental speeds the paper prints (rollwing_ros/calibration/paper_speeds.yaml, each "
        "taken as +-0.3 m/s). Calibrated on r = 0 alone, the twin predicts r = +1 and r = -1, "
        "which it has not seen; then it is calibrated on all of them.",
        "",
        "| parameter | twin (paper's model) | calibrated on r = 0 | calibrated on all |",
        "|---|---|---|---|",
    ]
    for n in DEFAULT_FIT:
        unit = PARAMETERS[n].unit
        cells = [f"{res['start'][n]:.4g}"]
        for key in ("calibrated_r0", "calibrated_all"):
            p = res[key][n]
            cells.append(
                f"{p['value']:.4g} (held: {p['held']})"
                if p["held"]
                else f"{p['value']:.4g} +- {p['ci95']:.2g}"
            )
        md.append(f"| {n}{' [' + unit + ']' if unit else ''} | " + " | ".join(cells) + " |")
    chi = res["chi2_reduced"]
    md += [
        "",
        f"Reduced chi-square: {chi['r0']:.2f} (r = 0), {chi['all']:.2f} (all).",
        "",
        "| run | event | experiment | paper's theory | twin | calibrated r = 0 | calibrated all |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in res["events"]:
        held = " (held out)" if row["held_out"] else ""
        md.append(
            f"| {row['run']}{held} | {row['event']} | {row['experiment']:.1f} | "
            f"{_fmt(row['paper_theory'], 1)} | {_fmt(row['twin'])} | {_fmt(row['calibrated_r0'])} | "
            f"{_fmt(row['calibrated_all'])} |"
        )
    r = res["rms"]
    md += [
        "",
        "RMS distance from the experiment's speeds, m/s (r = 0 / held-out r = +-1 / all): "
        + "; ".join(
            f"{name} {_fmt(r[key]['r0'])} / {_fmt(r[key]['held_out'])} / {_fmt(r[key]['all'])}"
            for key, name in (
                ("paper_theory", "paper's theory (bands only)"),
                ("twin", "twin"),
                ("calibrated_r0", "calibrated on r = 0"),
                ("calibrated_all", "calibrated on all"),
            )
        )
        + ".",
        "",
    ]
    md += interpretation(res)
    for why in res["excluded"]:
        md.append(f"Left out: {why}.")
    md += ["", "![calibration](calibration_paper_speeds.png)", ""]
    return md


def interpretation(res: dict[str, Any]) -> list[str]:
    """What the numbers say, from the numbers."""
    k0 = res["start"]["torsional_stiffness"]
    k1 = res["calibrated_r0"]["torsional_stiffness"]["value"]
    le = res["calibrated_all"]["effectiveness.leading_edge"]
    rms = res["rms"]
    starts = {
        row["run"]: row
        for row in res["events"]
        if row["event"] == "rising start" and row["held_out"]
    }
    miss = ", ".join(
        f"{run.split('_')[0]} predicted {_fmt(row['calibrated_r0'], 1)} m/s against "
        f"{row['experiment']:.1f}"
        for run, row in starts.items()
    )
    out = [
        f"What it says. Calibrated on r = 0 the stiffness falls from {k0:.4g} to {k1:.4g} N m/rad "
        f"({100 * (k1 / k0 - 1):+.0f} %): the measured reversal band lies below the model's, and "
        f"the r = 0 speeds come within {_fmt(rms['calibrated_r0']['r0'])} m/s RMS. The held-out "
        f"r = +-1 speeds are then predicted within {_fmt(rms['calibrated_r0']['held_out'])} m/s "
        f"RMS (the twin with the paper's parameters: {_fmt(rms['twin']['held_out'])}). The "
        f"prediction misses the starts most ({miss}): the leading edge's share of the moment "
        "at rest is not the model's.",
    ]
    if le["held"] is None:
        out += [
            "",
            f"On every speed the fit takes the leading-edge factor to {le['value']:.2f} +- "
            f"{le['ci95']:.2f}. Speeds decide only ratios of the surfaces' factors and the "
            "friction moments (the trailing edge's factor is held at 1 and reported as "
            "inseparable), so this is the same as a trailing-edge factor of "
            f"{1 / le['value']:.2f} with a leading-edge factor of 1 and both friction moments "
            f"times {1 / le['value']:.2f}. The physical reading is that one: a trailing edge "
            "doing less than thin-airfoil theory, as hinge-gap and viscous losses make it (plain-flap corrections are typically "
            "0.7-0.9, rollwing_ros.aero.lattice). The remaining misfit (reduced chi-square "
            f"{res['chi2_reduced']['all']:.1f} at +-0.3 m/s) is the model's shape: with one "
            "breakaway moment the fit finds no setting that starts r = +1 at 7.5 m/s and "
            "r = -1 at 12 m/s while r = 0 starts at 10.3 m/s and the bands stay where they "
            "are measured.",
        ]
    return out
