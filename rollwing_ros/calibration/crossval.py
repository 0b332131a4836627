"""Prediction of runs a fit has not seen, and cross-validation of model forms by it.

A fold fits a model form (calibration.forms) on some runs and predicts every measured event of
the others: the model's event of the same kind nearest on the same path (fit.matched_events), as
the fit compares them. The folds of ``folds``: each run left out in turn (leave-one-run-out) and,
where the runs include runs without a leading-edge rotation, those alone (the paper's own
calibration: r = 0), predicting the rest. A fold's score is the RMS of predicted minus measured
speed over its held-out events; an event the model does not produce counts MISSING_SPEED m/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rollwing_ros.calibration.fit import FitResult, calibrate, matched_events
from rollwing_ros.calibration.forms import ModelForm
from rollwing_ros.calibration.measurements import Run
from rollwing_ros.calibration.parameters import PARAMETERS
from rollwing_ros.calibration.stick_model import StickModel
from rollwing_ros.sweep.summary import RISING

#: The error (m/s) counted for a measured event the model does not produce at all.
MISSING_SPEED = 10.0
R0_FOLD = "r = 0 only"


@dataclass
class Fold:
    """Fit on ``fit_runs``, predict ``held_out``."""

    name: str
    fit_runs: list[str]
    held_out: list[str]


@dataclass
class FoldResult:
    fold: Fold
    fit: FitResult
    #: One row per held-out event: run, event, kind, branch, measured, sigma, predicted.
    rows: list[dict[str, Any]] = field(default_factory=list)

    @property
    def errors(self) -> list[float]:
        return [
            MISSING_SPEED if r["predicted"] is None else r["predicted"] - r["measured"]
            for r in self.rows
        ]

    @property
    def rms(self) -> float:
        e = np.asarray(self.errors)
        return float(np.sqrt(np.mean(e**2))) if e.size else math.nan


def event_speeds(model: StickModel, run: Run, theta: dict[str, float]) -> list[float | None]:
    """The model's speed of each measured event of ``run`` (None: the model has no such event)."""
    return [None if m is None else float(m.airspeed) for m in matched_events(model, run, theta)]


def event_rows(
    model: StickModel, runs: list[Run], theta: dict[str, float], held_out: bool
) -> list[dict[str, Any]]:
    """One row per measured event of ``runs`` with the prediction at ``theta``."""
    rows = []
    for run in runs:
        for e, p in zip(run.events, event_speeds(model, run, theta), strict=True):
            rows.append(
                {
                    "run": run.name,
                    "event": e.label.removeprefix(run.name + " "),
                    "kind": e.kind,
                    "branch": "rising" if e.branch == RISING else "falling",
                    "measured": e.speed,
                    "sigma": e.sigma,
                    "predicted": p,
                    "held_out": held_out,
                    "theory": run.theory.get(e.label.removeprefix(run.name + " ")),
                }
            )
    return rows


def is_r0(run: Run) -> bool:
    """A run without a leading-edge rotation (r = 0)."""
    return bool(np.all(np.abs(run.path.eta_le) < 1e-12))


def folds(runs: list[Run]) -> list[Fold]:
    """Leave-one-run-out, then the r = 0 runs alone (when some runs are and some are not)."""
    names = [r.name for r in runs]
    out = [Fold(f"leave out {n}", [m for m in names if m != n], [n]) for n in names]
    r0 = [r.name for r in runs if is_r0(r)]
    if r0 and len(r0) < len(runs):
        out.append(Fold(R0_FOLD, r0, [n for n in names if n not in r0]))
    return out


#: Where the fit of a form's extra parameters (absent from the paper's model: 0 there) also
#: starts, as multiples of the parameter's typical size: the event speeds move with them in
#: steps (an event appears or goes), so one start can stop in a local minimum.
EXTRA_STARTS = (1.0, 4.0)


def fit_form(
    model: StickModel, runs: list[Run], base: dict[str, float], form: ModelForm
) -> FitResult:
    """The least-squares fit of ``form`` on ``runs`` from ``base`` (calibration.fit); a form with
    parameters the paper's model lacks is fitted from each of EXTRA_STARTS as well, and the
    fit with the smallest sum of squares kept."""
    start = form.start(base)
    extra = [n for n in form.fit if n not in form.ties and start[n] == 0.0]
    best = calibrate(model, runs, start, form.fit, form.ties, form.bounds)
    for k in EXTRA_STARTS if extra else ():
        s = dict(start)
        s.update({n: k * PARAMETERS[n].typical for n in extra})
        res = calibrate(model, runs, s, form.fit, form.ties, form.bounds)
        if res.fitted and _cost(res) < _cost(best):
            res.start = dict(start)
            best = res
    return best


def _cost(res: FitResult) -> float:
    return res.chi2_reduced * max(res.dof, 1) if res.fitted else math.inf


def run_fold(
    model: StickModel, runs: list[Run], base: dict[str, float], form: ModelForm, fold: Fold
) -> FoldResult:
    fit_runs = [r for r in runs if r.name in fold.fit_runs]
    held = [r for r in runs if r.name in fold.held_out]
    res = fit_form(model, fit_runs, base, form)
    return FoldResult(fold, res, event_rows(model, held, res.values, True))


def cross_validate(
    model: StickModel, runs: list[Run], base: dict[str, float], form: ModelForm
) -> list[FoldResult]:
    """Every fold of ``folds(runs)``."""
    return [run_fold(model, runs, base, form, f) for f in folds(runs)]


def loo_rms(results: list[FoldResult]) -> float:
    """RMS over the held-out events of every leave-one-run-out fold together."""
    e = np.asarray([x for r in results if r.fold.name != R0_FOLD for x in r.errors])
    return float(np.sqrt(np.mean(e**2))) if e.size else math.nan
