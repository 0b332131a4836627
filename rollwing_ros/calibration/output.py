"""What calibrate writes: calibration.json (everything), calibration.yaml (a ROS 2 params file
for the sim node and the experiment), calibration.md (tables) and calibration.png/.svg (the runs
before and after)."""

from __future__ import annotations

import json
import math
from pathlib import Path as FilePath
from typing import Any

import numpy as np
import yaml

from rollwing_ros.calibration.fit import FitResult, Objective, matched_events
from rollwing_ros.calibration.measurements import Run, branch_name
from rollwing_ros.calibration.parameters import DEFAULT_FIT, PARAMETERS
from rollwing_ros.calibration.posterior import Posterior
from rollwing_ros.calibration.stick_model import StickModel, roll_rate_along

NODE = "rollwing_sim"


def _num(v: float | None) -> float | None:
    return None if v is None or not math.isfinite(v) else float(v)


def event_table(
    model: StickModel, runs: list[Run], before: dict[str, float], after: dict[str, float]
) -> list[dict[str, Any]]:
    """Each measured event beside the model's nearest one of the same kind, before and after."""
    rows = []
    for run in runs:
        if not run.events:
            continue
        found = {
            name: matched_events(model, run, th)
            for name, th in (("before", before), ("after", after))
        }
        for i, e in enumerate(run.events):
            b, a = found["before"][i], found["after"][i]
            rows.append(
                {
                    "run": run.name,
                    "branch": branch_name(e.branch),
                    "event": e.label,
                    "kind": e.kind,
                    "measured": [round(e.lo, 3), round(e.hi, 3)] if e.hi > e.lo else round(e.lo, 3),
                    "sigma": round(e.sigma, 3),
                    "before": None if b is None else round(b.airspeed, 3),
                    "after": None if a is None else round(a.airspeed, 3),
                }
            )
    return rows


def point_table(
    model: StickModel, runs: list[Run], before: dict[str, float], after: dict[str, float]
) -> list[dict[str, Any]]:
    """Each steady point's measured roll rate beside the stick model's, before and after."""
    rows = []
    for run in runs:
        if not run.points:
            continue
        p_b = roll_rate_along(model, before, run.path)
        p_a = roll_rate_along(model, after, run.path)
        for p in run.points:
            rows.append(
                {
                    "run": run.name,
                    "airspeed": round(p.airspeed, 4),
                    "branch": branch_name(p.branch),
                    "measured": round(p.roll_rate, 4),
                    "sign_group": p.sign_group,
                    "before": _num(round(float(p_b[p.index]), 4)),
                    "after": _num(round(float(p_a[p.index]), 4)),
                }
            )
    return rows


def sign_groups(
    objective: Objective, runs: list[Run], theta: dict[str, float]
) -> list[dict[str, Any]]:
    """Each sign group (points after a stop close to the R30A's peak) with its cause and the
    sign the fit gave it."""
    rows = []
    for run, signs in zip(runs, objective.signs(theta), strict=True):
        for k, cause in sorted(run.sign_groups.items()):
            rows.append(
                {
                    "run": run.name,
                    "group": k,
                    "points": sum(1 for p in run.points if p.sign_group == k and p.direction),
                    "cause": cause,
                    "sign": "mirrored" if signs.get(k, 1) < 0 else "as measured",
                }
            )
    return rows


def summary(
    model: StickModel,
    runs: list[Run],
    res: FitResult,
    inputs: dict[str, Any],
    recorded: dict[str, float] | None = None,
    posterior: Posterior | None = None,
) -> dict[str, Any]:
    """calibration.json's content (no NaN: missing values are null). With a posterior, each
    fitted parameter's ``value`` is its posterior median, ``interval95`` its central 95 %
    credible interval and ``ci95`` that interval's half-width; without, the least-squares value
    and its linearised interval (calibration.fit)."""
    objective = Objective(model, runs)
    events = event_table(model, runs, res.start, res.values)
    points = point_table(model, runs, res.start, res.values)

    def speed_rms(key: str) -> float | None:
        d = [
            (
                r[key]
                - (np.mean(r["measured"]) if isinstance(r["measured"], list) else r["measured"])
            )
            for r in events
            if r[key] is not None
        ]
        return _num(float(np.sqrt(np.mean(np.square(d))))) if d else None

    names = list(res.fitted)

    def value(n: str) -> float:
        return res.values[n] if posterior is None else posterior.median(n)

    def interval(n: str) -> list[float] | None:
        if posterior is None:
            ci = res.ci95.get(n)
            return None if ci is None else [res.values[n] - ci, res.values[n] + ci]
        return list(posterior.interval(n))

    def half(n: str) -> float | None:
        iv = interval(n)
        return None if iv is None else _num(0.5 * (iv[1] - iv[0]))

    out = {
        "inputs": inputs,
        "fitted": {
            n: {
                "value": value(n),
                "least_squares": res.values[n],
                "ci95": half(n),
                "interval95": interval(n),
                "unit": PARAMETERS[n].unit,
                "start": res.start[n],
                "recorded": None if recorded is None else _num(recorded.get(n)),
                "at_bound": n in res.at_bound,
            }
            for n in names
        },
        "held": {
            n: {"value": res.values[n], "unit": PARAMETERS[n].unit, "reason": why}
            for n, why in res.held.items()
        },
        "correlation": {"parameters": names, "matrix": res.correlation},
        "excluded": [why for run in runs for why in run.excluded],
        "sign_groups": sign_groups(objective, runs, res.values),
        "fit": {
            "chi2_reduced": _num(res.chi2_reduced),
            "degrees_of_freedom": res.dof,
            "residuals": res.residuals,
            "evaluations": res.nfev,
            "message": res.message,
        },
        "rms": {
            "roll_rate_before": _num(objective.rate_rms(res.start)),
            "roll_rate_after": _num(objective.rate_rms(res.values)),
            "event_speed_before": speed_rms("before"),
            "event_speed_after": speed_rms("after"),
        },
        "events": events,
        "points": points,
    }
    if posterior is not None:
        out["posterior"] = {
            "sampler": "emcee (affine-invariant ensemble)",
            "walkers": posterior.walkers,
            "steps": posterior.steps,
            "samples": int(posterior.samples.shape[0]),
            "acceptance": _num(posterior.acceptance),
            "autocorrelation_steps": _num(posterior.autocorrelation),
            "sigma_event_median": _num(float(np.median(posterior.sigma_event))),
            "sigma_rate_median": _num(float(np.median(posterior.sigma_rate))),
            "rate_scale_median": _num(float(np.median(posterior.rate_scale)))
            if posterior.rate_scale.size
            else None,
            "drawn_from_prior": list(posterior.from_prior),
        }
    return out


def params_yaml(values: dict[str, float], config: str, header: str) -> str:
    """A ROS 2 params file of the calibrated parameters (every identifiable one)."""
    params: dict[str, Any] = {"config": config}
    names = [*DEFAULT_FIT, "elastic_axis"]
    names += [n for n, p in PARAMETERS.items() if p.node and n not in names and n in values]
    params.update({n: float(values[n]) for n in names})
    body = yaml.safe_dump({NODE: {"ros__parameters": params}}, sort_keys=False)
    return "".join(f"# {line}\n" for line in header.splitlines()) + body


def markdown(s: dict[str, Any]) -> str:
    lines = ["# Calibration", ""]
    form = s["inputs"].get("form")
    lines += [
        f"Inputs: {', '.join(s['inputs'].get('bags', [])) or '-'}; speeds: "
        f"{s['inputs'].get('speeds') or '-'}; configuration {s['inputs']['config']}"
        + (f"; model form `{form}` (rollwing_ros/calibration/forms.py)" if form else "")
        + (f"; fitted on {', '.join(s['fit_runs'])}" if s.get("fit_runs") else "")
        + ".",
        "",
        "Values are posterior medians, intervals the shortest holding 95 % of the posterior "
        "(MCMC, with a model-discrepancy scale estimated beside the parameters).",
        "",
        "| parameter | start | fitted | 95 % interval | unit | recorded |",
        "|---|---|---|---|---|---|",
    ]
    for n, f in s["fitted"].items():
        iv = f.get("interval95")
        ci = "-" if iv is None else f"{iv[0]:.4g} - {iv[1]:.4g}"
        rec = "-" if f["recorded"] is None else f"{f['recorded']:.4g}"
        bound = " (at its bound)" if f["at_bound"] else ""
        lines.append(
            f"| {n} | {f['start']:.4g} | {f['value']:.4g}{bound} | {ci} | {f['unit']} | {rec} |"
        )
    for n, h in s["held"].items():
        lines.append(f"| {n} | {h['value']:.4g} | held | {h['reason']} | {h['unit']} | - |")
    fit = s["fit"]
    chi = "-" if fit["chi2_reduced"] is None else f"{fit['chi2_reduced']:.3g}"
    lines += ["", f"Reduced chi-square {chi} on {fit['degrees_of_freedom']} degrees of freedom."]
    c = s["correlation"]
    if c["parameters"]:
        lines += ["", "Correlation:", "", "| | " + " | ".join(c["parameters"]) + " |"]
        lines.append("|---" * (len(c["parameters"]) + 1) + "|")
        for n, row in zip(c["parameters"], c["matrix"], strict=True):
            lines.append(f"| {n} | " + " | ".join(f"{v:+.3f}" for v in row) + " |")
    for why in s["excluded"]:
        lines += ["", f"- **left out**: {why}"]
    for g in s["sign_groups"]:
        lines += [
            "",
            f"- **sign not measured** ({g['run']}, {g['points']} rolling points, taken "
            f"{g['sign']}): {g['cause']}",
        ]
    if s["events"]:
        lines += ["", "| run | event | measured m/s | before | after |", "|---|---|---|---|---|"]
        for r in s["events"]:
            m = r["measured"]
            ms = f"{m[0]:.2f}-{m[1]:.2f}" if isinstance(m, list) else f"{m:.2f}"
            b = "-" if r["before"] is None else f"{r['before']:.2f}"
            a = "-" if r["after"] is None else f"{r['after']:.2f}"
            lines.append(f"| {r['run']} | {r['event']} | {ms} | {b} | {a} |")
    rms = s["rms"]
    lines += [
        "",
        "RMS before -> after: "
        + ", ".join(f"{k} {'-' if v is None else f'{v:.4g}'}" for k, v in rms.items()),
    ]
    if "tunnel.ramp_rate" in s["fitted"]:
        lines += [
            "",
            "tunnel.ramp_rate is a property of the test, not of the twin: it is not in "
            "calibration.yaml; give it to the sweep (its profile's ramp).",
        ]
    lines += _prediction_lines(s)
    return "\n".join(lines) + "\n"


def _f(v: float | None) -> str:
    return "-" if v is None else f"{v:.2f}"


def _prediction_lines(s: dict[str, Any]) -> list[str]:
    """The held-out events' prediction and the cross-validation, where there are any."""
    lines: list[str] = []
    held = [r for r in s.get("prediction", []) if r["held_out"]]
    for why in s.get("readings", []):
        lines += ["", f"- **read as**: {why}"]
    if held:
        lines += [
            "",
            "## Prediction of the runs not fitted",
            "",
            "Median and 95 % prediction interval of a measurement (model, reading error and "
            "discrepancy), beside a theory where the speeds file gives one.",
            "",
            "| run | event | measured | predicted | 95 % interval | inside | theory |",
            "|---|---|---|---|---|---|---|",
        ]
        for r in held:
            iv, inside = "-", "-"
            if r["low"] is not None:
                iv = f"{r['low']:.2f}-{r['high']:.2f}"
                inside = "yes" if r["low"] <= r["measured"] <= r["high"] else "no"
            lines.append(
                f"| {r['run']} | {r['event']} | {r['measured']:.2f} | {_f(r['predicted'])} | "
                f"{iv} | {inside} | {_f(r.get('theory'))} |"
            )
    cv = s.get("cross_validation")
    if cv:
        lines += [
            "",
            f"## Cross-validation of `{cv['form']}`",
            "",
            "| fold | fitted on | RMS m/s | inside 95 % | mean half-width | theory RMS (bands) "
            "| twin RMS (bands) |",
            "|---|---|---|---|---|---|---|",
        ]
        for f in cv["folds"]:
            c = f["coverage"]
            lines.append(
                f"| {f['name']} | {', '.join(f['fit_runs'])} | {_f(f['rms'])} | "
                f"{c['inside']}/{c['events']} | {_f(c['mean_half_width'])} | "
                f"{_f(f['theory_rms'])} | {_f(f['rms_where_theory'])} |"
            )
        lo = cv["leave_one_run_out"]
        lines += [
            "",
            f"Leave-one-run-out: RMS {_f(lo['rms'])} m/s, {lo['coverage']['inside']}/"
            f"{lo['coverage']['events']} inside their intervals; the theory on the band events "
            f"{_f(lo['theory_rms'])}, the twin there {_f(lo['rms_where_theory'])}.",
        ]
    return lines


def figure(
    model: StickModel,
    runs: list[Run],
    s: dict[str, Any],
    before: dict[str, float],
    after: dict[str, float],
    out: FilePath,
    labels: tuple[str, str] = ("before", "after"),
) -> None:
    """One panel per run: measured points and events, the model before (dashed) and after."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(runs)
    fig, axes = plt.subplots(n, 1, figsize=(7.5, 2.6 * n), squeeze=False)
    for ax, run in zip(axes[:, 0], runs, strict=True):
        u = run.path.airspeed
        for theta, style, label in ((before, "--", labels[0]), (after, "-", labels[1])):
            p = roll_rate_along(model, theta, run.path)
            up = np.arange(u.size) <= int(np.argmax(u))
            ax.plot(u[up], p[up], style, color="C0", lw=1, label=f"model {label}, rising")
            ax.plot(u[~up], p[~up], style, color="C3", lw=1, label=f"model {label}, falling")
        if run.points:
            for br, color in ((0, "C0"), (1, "C3")):
                pts = [q for q in run.points if q.branch == br]
                ax.plot(
                    [q.airspeed for q in pts],
                    [q.roll_rate for q in pts],
                    "o",
                    ms=3,
                    mfc="none",
                    color=color,
                    label=f"measured {branch_name(br)}",
                )
        for e in run.events:
            color = "C0" if e.branch == 0 else "C3"
            ax.errorbar(
                [e.speed],
                [0.0],
                xerr=[[e.speed - e.lo + e.sigma], [e.hi - e.speed + e.sigma]],
                fmt="|",
                color=color,
                capsize=2,
            )
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_title(FilePath(run.name).name, fontsize=8)
        ax.set_ylabel("p, rad/s", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[-1, 0].set_xlabel("U, m/s", fontsize=8)
    axes[0, 0].legend(fontsize=6, ncol=3)
    fig.tight_layout()
    fig.savefig(out.with_suffix(".png"), dpi=110)
    fig.savefig(out.with_suffix(".svg"))
    plt.close(fig)


def write(out: FilePath, s: dict[str, Any], yaml_text: str) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / "calibration.json").write_text(json.dumps(s, indent=1, allow_nan=False))
    (out / "calibration.yaml").write_text(yaml_text)
    (out / "calibration.md").write_text(markdown(s))
