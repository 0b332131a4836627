"""Calibrate on some runs, predict the others with 95 % prediction intervals, and cross-validate
(``python -m rollwing_ros.calibrate --fit-runs``, ``--cross-validate``): the least-squares fit
(calibration.fit) of a model form (calibration.forms), its posterior (calibration.posterior) and
the held-out runs' events predicted from it, beside the paper's theory where it prints one."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from rollwing_ros.calibration import crossval as cv
from rollwing_ros.calibration import posterior as po
from rollwing_ros.calibration.fit import FitResult
from rollwing_ros.calibration.forms import ModelForm
from rollwing_ros.calibration.measurements import Run
from rollwing_ros.calibration.stick_model import StickModel


@dataclass
class Calibrated:
    """A fit with its posterior."""

    form: ModelForm
    fit: FitResult
    posterior: po.Posterior
    seconds: float


def calibrate_with_posterior(
    model: StickModel,
    runs: list[Run],
    base: dict[str, float],
    form: ModelForm,
    steps: int = 400,
    seed: int = 0,
) -> Calibrated:
    t0 = time.perf_counter()
    res = cv.fit_form(model, runs, base, form)
    post = po.sample(model, runs, res, form, steps=steps, burn=steps // 2, seed=seed)
    return Calibrated(form, res, post, time.perf_counter() - t0)


def prediction_rows(
    model: StickModel, cal: Calibrated, runs: list[Run], fit_runs: list[str]
) -> list[dict[str, Any]]:
    """One row per measured event of every run: measured, predicted (posterior median), the
    95 % prediction interval of a measurement, the paper's theory where printed, held_out."""
    rows = []
    at = cal.posterior.median_theta()
    point = cv.event_rows(model, runs, at, held_out=False)
    intervals = [x for per in po.predict_events(model, cal.posterior, runs) for x in per]
    theories = {r.name: r.theory for r in runs}
    for row, iv in zip(point, intervals, strict=True):
        row = dict(row)
        row["held_out"] = row["run"] not in fit_runs
        row["predicted"] = iv["predicted"]
        row["low"], row["high"] = iv["low"], iv["high"]
        row["theory"] = theories[row["run"]].get(row["event"])
        rows.append(row)
    return rows


def curves(
    model: StickModel, cal: Calibrated, runs: list[Run], fit_runs: list[str]
) -> list[dict[str, Any]]:
    """The roll-rate curve of every run along its path with its 95 % band, for the figure."""
    out = []
    at = cal.posterior.median_theta()
    for run, band in zip(runs, po.predict_curves(model, cal.posterior, runs), strict=True):
        u = run.path.airspeed
        branch = np.concatenate([[0], (np.diff(u) < 0).astype(int)]).tolist()
        _, events = model.scan(at, run.path)
        eta = float(run.path.eta_te[0])
        ratio = float(run.path.eta_le[0] / eta) if eta else 0.0
        out.append(
            {
                "run": run.name,
                "fitted": run.name in fit_runs,
                "eta_te": eta,
                "gearing_ratio": ratio,
                "spring_locked": bool(run.path.locked[0]),
                "airspeed": u.tolist(),
                "branch": branch,
                **band,
                "twin_events": twin_events(events, branch),
            }
        )
    return out


def twin_events(events: list[Any], branch: list[int]) -> dict[str, Any]:
    """The model's own start, stop and stuck bands along a sweep (for the figure's notes)."""
    rising = [e for e in events if branch[min(int(e.position + 1), len(branch) - 1)] == 0]
    falling = [e for e in events if e not in rising]
    start = next((e.airspeed for e in rising if e.kind == "start"), None)
    stop = falling[-1].airspeed if falling and falling[-1].kind == "stop" else None

    def band(es: list[Any]) -> list[float] | None:
        inner = [e.airspeed for e in es]
        if es is rising:
            inner = inner[1:]
        if es is falling and stop is not None:
            inner = inner[:-1]
        return [min(inner), max(inner)] if len(inner) >= 2 else None

    return {
        "start": start,
        "stop": stop,
        "band_rising": band(rising),
        "band_falling": band(falling),
    }


def coverage(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Of the held-out rows: how many measured speeds lie in their 95 % interval, mean half-width."""
    held = [r for r in rows if r["held_out"]]
    inside = [r for r in held if r["low"] is not None and r["low"] <= r["measured"] <= r["high"]]
    widths = [0.5 * (r["high"] - r["low"]) for r in held if r["low"] is not None]
    return {
        "events": len(held),
        "inside": len(inside),
        "mean_half_width": float(np.mean(widths)) if widths else None,
    }


def rms(rows: list[dict[str, Any]], key: str = "predicted") -> float | None:
    """RMS of ``key`` minus measured over the rows that have ``key`` (a missing prediction
    counts crossval.MISSING_SPEED); None without rows."""
    if key == "theory":
        d = [r["theory"] - r["measured"] for r in rows if r["theory"] is not None]
    else:
        d = [cv.MISSING_SPEED if r[key] is None else r[key] - r["measured"] for r in rows]
    return float(math.sqrt(np.mean(np.square(d)))) if d else None


def cross_validation(
    model: StickModel,
    runs: list[Run],
    base: dict[str, float],
    form: ModelForm,
    steps: int = 400,
    seed: int = 0,
) -> dict[str, Any]:
    """Every fold of crossval.folds: its held-out rows, RMS (all held-out events; and on the
    events where the paper's theory prints a speed, beside the theory's), coverage."""
    out: dict[str, Any] = {"form": form.name, "folds": []}
    loo_rows: list[dict[str, Any]] = []
    for fold in cv.folds(runs):
        fit_runs = [r for r in runs if r.name in fold.fit_runs]
        held = [r for r in runs if r.name in fold.held_out]
        cal = calibrate_with_posterior(model, fit_runs, base, form, steps, seed)
        rows = prediction_rows(model, cal, held, fold.fit_runs)
        with_theory = [r for r in rows if r["theory"] is not None]
        out["folds"].append(
            {
                "name": fold.name,
                "fit_runs": fold.fit_runs,
                "held_out": fold.held_out,
                "rms": rms(rows),
                "rms_where_theory": rms(with_theory),
                "theory_rms": rms(with_theory, "theory"),
                "coverage": coverage(rows),
                "sigma_event_median": float(np.median(cal.posterior.sigma_event)),
                "rows": rows,
                "seconds": cal.seconds,
            }
        )
        if fold.name != cv.R0_FOLD:
            loo_rows += rows
    theory_rows = [r for r in loo_rows if r["theory"] is not None]
    out["leave_one_run_out"] = {
        "rms": rms(loo_rows),
        "rms_where_theory": rms(theory_rows),
        "theory_rms": rms(theory_rows, "theory"),
        "coverage": coverage(loo_rows),
    }
    return out
