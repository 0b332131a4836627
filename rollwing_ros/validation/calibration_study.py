"""The paper's experiment as a measurement (REPRODUCTION.md): every candidate model form
(rollwing_ros.calibration.forms) cross-validated on the paper's printed speeds, each run left out
in turn and the r = 0 run alone (the paper's own calibration), against the paper's own theory on
the same events; the r = -1 falling stop at 19.1 m/s read both ways; the chosen form's prediction
of the held-out runs with 95 % intervals (calibration.prediction, calibration.posterior)."""

from __future__ import annotations

import math
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.calibration import crossval as cv
from rollwing_ros.calibration import prediction
from rollwing_ros.calibration.forms import DEFAULT_FORM, FORMS
from rollwing_ros.calibration.parameters import LOAD_FACTOR, PARAMETERS
from rollwing_ros.calibration.prediction_figure import prediction_figure
from rollwing_ros.calibration.speeds import PAPER_SPEEDS, read_speeds
from rollwing_ros.calibration.stick_model import StickModel, starting_point
from rollwing_ros.rig.twin_config import twin_from_dict
from rollwing_ros.validation import friction_per_run as fpr

#: MCMC steps per walker in the study (half burn-in).
STEPS = 400


def _setup() -> tuple[StickModel, dict[str, float]]:
    cfg = load_config("experimental_rig")
    model = StickModel(cfg)
    return model, starting_point(model, cfg, twin_from_dict(cfg.extra["twin"]))


def form_row(name: str, reading: str = "band", steps: int = STEPS) -> dict[str, Any]:
    """One form's line of the table: in-sample fit on every run, the cross-validation."""
    model, base = _setup()
    runs = read_speeds(PAPER_SPEEDS, reading)
    f = FORMS[name]
    full = cv.fit_form(model, runs, base, f)
    in_rows = cv.event_rows(model, runs, full.values, held_out=False)
    xv = prediction.cross_validation(model, runs, base, f, steps)
    r0 = next(x for x in xv["folds"] if x["name"] == cv.R0_FOLD)
    return {
        "form": name,
        "description": f.description,
        "option": f.option,
        "reading": reading,
        "parameters": f.n_parameters,
        "fitted_all": {n: full.values[n] for n in full.fitted},
        "held_all": list(full.held),
        "chi2_reduced_all": full.chi2_reduced,
        "in_sample_rms": prediction.rms(in_rows),
        "loo_rms": xv["leave_one_run_out"]["rms"],
        "loo_coverage": xv["leave_one_run_out"]["coverage"],
        "r0_rms": r0["rms"],
        "r0_coverage": r0["coverage"],
        "r0_rms_where_theory": r0["rms_where_theory"],
        "theory_r0_rms": r0["theory_rms"],
        "loo_rms_where_theory": xv["leave_one_run_out"]["rms_where_theory"],
        "theory_loo_rms": xv["leave_one_run_out"]["theory_rms"],
        "folds": [{k: v for k, v in x.items() if k != "rows"} for x in xv["folds"]],
        "r0_rows": r0["rows"],
        "implied_friction": fpr.implied_frictions(model, runs, full.values),
    }


def inertial_reading(model: StickModel, base: dict[str, float]) -> dict[str, float]:
    """The paper's reading of stop < start ("an inertial rolling moment when the flow velocity
    is decreasing and the wing is still rolling") measured: at r = 0 with one Coulomb moment
    (sliding = breakaway, the paper's friction), the stop with the tunnel quasi-static, and the
    ramp rate (tunnel.ramp_rate, m/s^2, the twin's roll inertia) that puts the stop at the
    paper's 5.4 m/s (bisection), beside the twin's tunnel's rate limit."""
    from rollwing_ros.calibration.parameters import RAMP_RATE
    from rollwing_ros.calibration.stick_model import Path as SweepPath
    from rollwing_ros.rig.twin_config import twin_from_dict

    cfg = model.cfg
    path = SweepPath.sweep(32.0, 3.0, cfg.eta_te, 0.0, cfg.spring_locked)
    coulomb = FORMS["coulomb"].start(base)

    def stop(a: float) -> float:
        _, ev = model.scan({**coulomb, RAMP_RATE: a}, path)
        return ev[-1].airspeed if ev and ev[-1].kind == "stop" else 0.0

    target = 5.4
    lo, hi = 0.0, 60.0
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stop(mid) > target else (lo, mid)
    tunnel = twin_from_dict(cfg.extra.get("twin")).tunnel
    return {
        "quasi_static_stop": stop(0.0),
        "start": model.scan(coulomb, path)[1][0].airspeed,
        "ramp_rate_for_paper_stop": 0.5 * (lo + hi),
        "twin_tunnel_max_rate": float(tunnel.max_rate),
        "inertia": model.inertia,
    }


def choose(rows: list[dict[str, Any]], twin_runs: bool = True) -> dict[str, Any]:
    """The best form by cross-validation (the mean of the leave-one-run-out and the r = 0-only
    RMS), the fewest parameters among those within 0.05 m/s of it; among the forms the twin's
    main job runs as it is (forms.ModelForm.twin_runs) unless ``twin_runs`` is False."""
    rows = [r for r in rows if FORMS[r["form"]].twin_runs or not twin_runs]
    score = {r["form"]: 0.5 * (r["loo_rms"] + r["r0_rms"]) for r in rows}
    best = min(score.values())
    near = [r for r in rows if score[r["form"]] <= best + 0.05]
    return min(near, key=lambda r: (r["parameters"], score[r["form"]]))


def run_study(
    out: Path, forms: list[str] | None = None, steps: int | None = None
) -> tuple[dict[str, Any], list[str], list[str]]:
    """Cross-validate the forms (every one by default; two processes), tabulate, predict with
    the default one; returns (results, markdown lines, figure names)."""
    names = forms or list(FORMS)
    if DEFAULT_FORM not in names:
        names = [DEFAULT_FORM, *names]
    n_steps = steps or STEPS
    jobs = [(n, "band", n_steps) for n in names] + [(DEFAULT_FORM, "rest", n_steps)]
    with ProcessPoolExecutor(max_workers=2) as pool:
        rows = list(pool.map(form_row, *zip(*jobs, strict=True)))
    table = [r for r in rows if r["reading"] == "band"]
    rest = next(r for r in rows if r["reading"] == "rest")
    band = next(r for r in table if r["form"] == DEFAULT_FORM)
    chosen = choose(table)
    best_of_all = choose(table, twin_runs=False)
    model, base = _setup()
    inertial = inertial_reading(model, base)
    runs = read_speeds(PAPER_SPEEDS)
    r0 = [r.name for r in runs if cv.is_r0(r)]
    cal = prediction.calibrate_with_posterior(
        model, [r for r in runs if r.name in r0], base, FORMS[DEFAULT_FORM], n_steps
    )
    own = [fpr.with_own_friction(model, runs, base, FORMS[DEFAULT_FORM], f) for f in cv.folds(runs)]
    predicted = prediction.prediction_rows(model, cal, runs, r0)
    summary = {
        "fit_runs": r0,
        "prediction": predicted,
        "curves": prediction.curves(model, cal, runs, r0),
    }
    out.mkdir(parents=True, exist_ok=True)
    fig = out / "calibration_paper_speeds"
    prediction_figure(summary, fig)
    results = {
        "forms": table,
        "default_form": DEFAULT_FORM,
        "steps": n_steps,
        "chosen_by_cross_validation": chosen["form"],
        "best_of_all_forms": best_of_all["form"],
        "stop_19_1": {"band": band, "rest": rest},
        "inertial_reading": inertial,
        "default_prediction": summary["prediction"],
        "own_friction": own,
        "air_density": model.cfg.air_density,
        "narrowest_half_width": {str(k): fpr.narrowest_half_width(predicted, k) for k in (1, 2)},
        "default_posterior": {
            "sigma_event_median": float(cal.posterior.sigma_event.mean()),
            "acceptance": cal.posterior.acceptance,
        },
    }
    return results, markdown(results), [fig.with_suffix(".png").name]


def _f(v: float | None, nd: int = 2) -> str:
    return "-" if v is None else f"{v:.{nd}f}"


def _cov(c: dict[str, Any]) -> str:
    hw = "-" if c["mean_half_width"] is None else f"{c['mean_half_width']:.2f}"
    return f"{c['inside']}/{c['events']} (+-{hw})"


def markdown(res: dict[str, Any]) -> list[str]:
    rows = res["forms"]
    theory = rows[0]
    md = [
        "## The paper's experiment as a measurement: model forms judged by prediction",
        "",
        "`python -m rollwing_ros.calibrate --speeds paper --form FORM --cross-validate` fits a "
        "model form (rollwing_ros/calibration/forms.py) to the experimental speeds the paper "
        "prints (rollwing_ros/calibration/paper_speeds.yaml, each read to +-0.3 m/s) on some runs "
        "and predicts the others: each run left out in turn (leave-one-run-out, LOO) and the "
        "r = 0 run alone predicting r = +1 and r = -1 (the paper's own calibration). "
        "Prediction intervals come from the posterior (emcee), with a model-discrepancy scale "
        "estimated beside the parameters, a parameter the fitted runs do not determine drawn "
        "from its prior; an event the model does not produce counts 10 m/s. "
        f"{res['steps']} MCMC steps per walker.",
        "",
        f"The paper's own theory (its friction bands, Figs. 10, 12, 14) on the same held-out "
        f"events where it prints one: LOO {_f(theory['theory_loo_rms'])} m/s, r = 0 only "
        f"{_f(theory['theory_r0_rms'])} m/s (the twin's RMS on those events alone is in the "
        "columns marked 'bands').",
        "",
        "| form | parameters | in-sample RMS (all runs) | LOO RMS | LOO RMS, bands | r = 0-only RMS "
        "| r = 0-only RMS, bands | LOO inside 95 % (mean half-width) | r = 0-only inside 95 % | "
        "how the twin runs it |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        mark = " **(chosen)**" if r["form"] == res["chosen_by_cross_validation"] else ""
        md.append(
            f"| `{r['form']}`{mark}: {r['description']} | {r['parameters']} | "
            f"{_f(r['in_sample_rms'])} | {_f(r['loo_rms'])} | {_f(r['loo_rms_where_theory'])} | "
            f"{_f(r['r0_rms'])} | {_f(r['r0_rms_where_theory'])} | {_cov(r['loo_coverage'])} | "
            f"{_cov(r['r0_coverage'])} | {r['option']} |"
        )
    md += ["", "Fitted on every run (least squares):", ""]
    for r in rows:
        vals = ", ".join(
            f"{n} {v:.4g}{' ' + PARAMETERS[n].unit if PARAMETERS[n].unit else ''}"
            for n, v in r["fitted_all"].items()
        )
        held = f"; held {', '.join(r['held_all'])}" if r["held_all"] else ""
        md.append(f"- `{r['form']}`: {vals}{held}.")
    md += ["", *interpretation(res), "", *friction_reading(res), ""]
    ir = res["inertial_reading"]
    md += [
        "Where the stop below the start comes from. With one Coulomb moment (sliding = "
        "breakaway, the paper's friction) and the tunnel changing speed slowly, the wing at r = 0 "
        f"stops at {ir['quasi_static_stop']:.2f} m/s, where it started ({ir['start']:.2f}): the "
        "twin's stop at about 5 m/s comes from its sliding friction below the breakaway, not "
        "from its inertia (its sweeps wait at each point). The paper's reading, the wing's "
        "inertia carrying it on while the flow slows, needs with the twin's roll inertia "
        f"({ir['inertia']:.3g} kg m^2) a tunnel slowing at {ir['ramp_rate_for_paper_stop']:.2g} "
        f"m/s^2 to put the stop at 5.4 m/s; the twin's tunnel is limited to "
        f"{ir['twin_tunnel_max_rate']:.2g} m/s^2. The forms `ramp` and `ramp_sliding` fit that "
        "rate; their scores are in the table.",
        "",
    ]
    if res["best_of_all_forms"] != res["chosen_by_cross_validation"]:
        md += [
            f"Of all forms, the same rule picks `{res['best_of_all_forms']}`: a ramp form, whose "
            "ramp is the test procedure's (the twin's sweeps wait at each point, and its tunnel "
            "is limited to 1 m/s^2), so the default is chosen among the forms the twin runs as "
            "it is.",
            "",
        ]
    if res["chosen_by_cross_validation"] != res["default_form"]:
        md += [
            f"Note: calibrate's default form is `{res['default_form']}`, but this run's "
            f"cross-validation chooses `{res['chosen_by_cross_validation']}`.",
            "",
        ]
    s = res["stop_19_1"]
    md += [
        "The r = -1 falling stop at 19.1 m/s, read both ways with the form "
        f"`{res['default_form']}`: as the top of a falling stuck band (its restart not printed), "
        f"LOO RMS {_f(s['band']['loo_rms'])}, r = 0-only {_f(s['band']['r0_rms'])}; as the wing "
        f"at rest for good (left out of fits; no model deciding at rest by the airspeed reaches "
        f"it, and the 19.1 m/s is not predicted), LOO RMS {_f(s['rest']['loo_rms'])}, r = 0-only "
        f"{_f(s['rest']['r0_rms'])} on one event fewer. calibrate reads it as a band top by "
        "default (`--stop-above-start band`): the stick rule can produce it, and a wing at rest "
        "for good below 19.1 m/s contradicts its own start at 12 m/s on the way up.",
        "",
        f"The default form `{res['default_form']}` calibrated on r = 0 alone predicting the "
        "held-out runs (posterior median and 95 % prediction interval of a measurement):",
        "",
        "| run | event | measured | predicted | 95 % interval | inside | paper's theory |",
        "|---|---|---|---|---|---|---|",
    ]
    for p in res["default_prediction"]:
        iv = "-" if p["low"] is None else f"{p['low']:.2f}-{p['high']:.2f}"
        inside = (
            "-" if p["low"] is None else ("yes" if p["low"] <= p["measured"] <= p["high"] else "no")
        )
        held = " (held out)" if p["held_out"] else " (fitted)"
        md.append(
            f"| {p['run']}{held} | {p['event']} | {p['measured']:.1f} | {_f(p['predicted'])} | "
            f"{iv} | {inside} | {_f(p['theory'], 1)} |"
        )
    md += ["", "![calibration](calibration_paper_speeds.png)", ""]
    return md


def interpretation(res: dict[str, Any]) -> list[str]:
    """What the numbers say, from the numbers."""
    rows = res["forms"]
    best = min(rows, key=lambda r: r["loo_rms"])
    best_r0 = min(rows, key=lambda r: r["r0_rms"])
    theory = rows[0]
    chosen = next(r for r in rows if r["form"] == res["chosen_by_cross_validation"])
    target = 0.8
    reached = [r["form"] for r in rows if r["loo_rms"] <= target and r["r0_rms"] <= target]
    out = [
        f"What it says. The best leave-one-run-out RMS is {best['loo_rms']:.2f} m/s "
        f"(`{best['form']}`), the best r = 0-only RMS {best_r0['r0_rms']:.2f} m/s "
        f"(`{best_r0['form']}`); cross-validation chooses `{chosen['form']}` "
        f"(LOO {chosen['loo_rms']:.2f}, r = 0 only {chosen['r0_rms']:.2f}, "
        f"{chosen['parameters']} parameters). "
        + (
            f"Forms at or below {target} m/s on both: {', '.join(reached)}."
            if reached
            else f"No form gets to {target} m/s on both."
        )
        + f" On the band events alone, where the paper's theory prints a speed, the chosen form "
        f"scores {_f(chosen['loo_rms_where_theory'])} (LOO) and "
        f"{_f(chosen['r0_rms_where_theory'])} (r = 0 only) against the theory's "
        f"{_f(theory['theory_loo_rms'])} and {_f(theory['theory_r0_rms'])}.",
    ]
    held = [p for p in res["default_prediction"] if p["held_out"] and p["predicted"] is not None]
    worst = sorted(held, key=lambda p: -abs(p["predicted"] - p["measured"]))[:3]
    starts = {p["run"]: p for p in held if p["event"] == "rising start"}
    if worst:
        out += [
            "",
            "Why not closer. The largest misses of the default form calibrated on r = 0 are "
            + "; ".join(
                f"{p['run'].split('_')[0]} {p['event']} {p['predicted']:.2f} against "
                f"{p['measured']:.1f} m/s"
                for p in worst
            )
            + "."
            + (
                " The measured start moves "
                f"{abs(starts['r-1_flexible']['measured'] - starts['r1_flexible']['measured']):.1f}"
                " m/s from r = +1 to r = -1, the model's "
                f"{abs(starts['r-1_flexible']['predicted'] - starts['r1_flexible']['predicted']):.1f}"
                " m/s: at rest the leading edge moves the rolling moment far more in the tunnel "
                "than in any form here (none of the friction laws, the ramp or the paper's "
                "coefficients changes that), and with r = 0 alone nothing tells the fit by how "
                "much, so the r = 0-only intervals cannot hold those speeds."
                if {"r1_flexible", "r-1_flexible"} <= set(starts)
                else ""
            ),
        ]
    return out


def friction_reading(res: dict[str, Any]) -> list[str]:
    """The friction each start implies, the prediction with each run's own, and the narrowest
    intervals (validation.friction_per_run), from the numbers."""
    rows = [r for r in res["forms"] if r.get("implied_friction")]
    if not rows:
        return []
    runs = list(rows[0]["implied_friction"])
    md = [
        "The friction each start implies (validation/friction_per_run.py): at each form's fit on "
        "every run, the rolling moment at rest at the run's measured start over the breakaway "
        "moment of the form's friction law at that airspeed, the paper's Eqs. 24-25 run by run; "
        "a law explaining the three starts gives 1 for each.",
        "",
        "| form | " + " | ".join(runs) + " |",
        "|---|" + "---|" * len(runs),
    ]
    for r in rows:
        md.append(
            f"| `{r['form']}` | " + " | ".join(_f(r["implied_friction"][n], 3) for n in runs) + " |"
        )
    ratios: dict[str, list[float]] = {n: [] for n in runs}
    for r in rows:
        f = r["implied_friction"]
        ref = next((f[n] for n in runs if n.startswith("r0")), None)
        for n in runs:
            if ref and f[n] is not None:
                ratios[n].append(f[n] / ref)
    spans = [
        f"{n} {min(v):.2f}-{max(v):.2f}" for n, v in ratios.items() if v and not n.startswith("r0")
    ]
    q12 = 0.5 * res.get("air_density", math.nan) * 12.0**2
    fitted = [r.get("fitted_all", {}) for r in rows]
    loads = [f[LOAD_FACTOR] * q12 for f in fitted if LOAD_FACTOR in f]
    own = {o["fold"]: o for o in res.get("own_friction", [])}
    r0 = own.get(cv.R0_FOLD)
    md += [
        "",
        "Relative to r = 0, the starts ask under every form for a friction moment of "
        + ", ".join(spans)
        + " times r = 0's. Every form applies one friction law to all runs"
        + (
            f" (the load forms' friction grows with q, but their fits on every run make kappa q "
            f"at most {max(loads):.2g} at 12 m/s)"
            if loads
            else ""
        )
        + ', so none meets all three starts: the paper\'s "small variation with r" is, in '
        "these models, that spread between runs.",
    ]
    if r0 is not None:
        loo = [o for k, o in own.items() if k != cv.R0_FOLD]
        md[-1] += (
            f" With each held-out run's friction taken from its own start (the default form "
            f"`{res['default_form']}`, friction scaled by "
            + ", ".join(f"{n} {_f(k, 2)}" for n, k in r0["friction_scale"].items())
            + f"), the r = 0-only RMS over the {r0['events']} other held-out events goes from "
            f"{r0['rms_common_friction']:.2f} to {r0['rms_own_friction']:.2f} m/s"
            + (
                "; leave-one-run-out folds "
                + ", ".join(
                    f"{o['fold']} {o['rms_common_friction']:.2f} to {o['rms_own_friction']:.2f}"
                    for o in loo
                )
                if loo
                else ""
            )
            + ": what is left is where the reversal bands lie, not the friction."
        )
    nw = res.get("narrowest_half_width", {})
    if nw.get("1") is not None:
        md += [
            "",
            f"The intervals. About the default form's r = 0-only predictions, intervals all of "
            f"one width need a half-width of {nw['1']:.2f} m/s to hold all held-out speeds but "
            f"one, and {_f(nw.get('2'))} m/s to hold all but two: a mean half-width under 1.5 m/s "
            "with all but one held-out speed inside asks for point predictions closer than "
            "these, so the intervals are left as wide as the posterior makes them.",
        ]
    return md
