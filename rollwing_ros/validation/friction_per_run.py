"""Why no model form predicts the paper's held-out runs closer (REPRODUCTION.md, the model forms):
three measurements of the forms' fits, each computed from the fits it explains.

1. **The friction each start implies.** The paper calibrates its friction from each run's start
   speed (Eqs. 24-25: at U_d with p = 0 the rolling moment at rest equals M_d) and finds "a small
   variation with r". At a form's fit on every run, the rolling moment at rest at each run's
   measured rising start, over the breakaway moment of the form's friction law at that airspeed:
   1 for every run if the law explained all three starts.
2. **Friction taken from each held-out run's own start.** A fold's prediction again, with each
   held-out run's breakaway and sliding moments scaled by what its own start implies (the paper's
   procedure, run by run; a twin beside the tunnel knows the start once the wing has rolled): the
   RMS over the held-out events other than those starts, beside the fold's own on the same
   events. What is left is not the friction.
3. **The narrowest intervals the point predictions allow.** About a fold's predicted speeds, the
   smallest half-width that one interval per event, all of one width, needs to hold all but
   ``k`` of the held-out speeds: the k+1-th largest miss.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from rollwing_ros.calibration import crossval as cv
from rollwing_ros.calibration.forms import ModelForm
from rollwing_ros.calibration.measurements import MeasuredEvent, Run
from rollwing_ros.calibration.parameters import BREAKAWAY, SLIDING
from rollwing_ros.calibration.stick_model import StickModel


def rising_start(run: Run) -> MeasuredEvent | None:
    """The run's measured start from rest on the rising sweep (calibration.speeds labels it)."""
    return next((e for e in run.events if e.label.endswith(" rising start")), None)


def implied_friction(model: StickModel, run: Run, theta: dict[str, float]) -> float | None:
    """The rolling moment at rest at ``run``'s measured rising start (N m, both wings), over
    the breakaway moment ``theta``'s friction law gives at that airspeed (1: the law explains
    the start; None: no start measured, or the wing diverged there)."""
    start = rising_start(run)
    if start is None:
        return None
    path = run.path
    i = int(np.argmin(np.abs(path.airspeed - start.speed)))
    m = model.rest_moment(
        theta,
        np.array([start.speed]),
        path.eta_te[i : i + 1],
        path.eta_le[i : i + 1],
        path.locked[i : i + 1],
    )[0]
    breakaway = model.friction(theta, np.array([start.speed]))[0][0]
    return None if not math.isfinite(m) else abs(float(m)) / float(breakaway)


def implied_frictions(
    model: StickModel, runs: list[Run], theta: dict[str, float]
) -> dict[str, float | None]:
    """``implied_friction`` of every run."""
    return {r.name: implied_friction(model, r, theta) for r in runs}


def with_own_friction(
    model: StickModel, runs: list[Run], base: dict[str, float], form: ModelForm, fold: cv.Fold
) -> dict[str, Any]:
    """``fold`` of ``form``, each held-out run's friction from its own start (module docstring):
    the RMS over the held-out events but those starts, with and without, and the scale of each."""
    fit = cv.fit_form(model, [r for r in runs if r.name in fold.fit_runs], base, form)
    theta = fit.values
    own, common, scale = [], [], {}
    for run in (r for r in runs if r.name in fold.held_out):
        k = implied_friction(model, run, theta)
        scale[run.name] = k
        mine = dict(theta)
        if k is not None:
            mine[BREAKAWAY] *= k
            mine[SLIDING] *= k
        start = rising_start(run)
        for e, p_own, p in zip(
            run.events,
            cv.event_speeds(model, run, mine),
            cv.event_speeds(model, run, theta),
            strict=True,
        ):
            if e is start and k is not None:
                continue
            own.append(cv.MISSING_SPEED if p_own is None else p_own - e.speed)
            common.append(cv.MISSING_SPEED if p is None else p - e.speed)
    return {
        "fold": fold.name,
        "events": len(own),
        "rms_own_friction": _rms(own),
        "rms_common_friction": _rms(common),
        "friction_scale": scale,
    }


def narrowest_half_width(rows: list[dict[str, Any]], misses: int) -> float | None:
    """The smallest half-width (m/s) that intervals of one width about the held-out rows'
    predictions need to hold all but ``misses`` of their measured speeds (None: no rows)."""
    err = sorted(
        (
            math.inf if r["predicted"] is None else abs(r["predicted"] - r["measured"])
            for r in rows
            if r["held_out"]
        ),
        reverse=True,
    )
    return None if len(err) <= misses else float(err[misses])


def _rms(e: list[float]) -> float:
    return float(np.sqrt(np.mean(np.square(e)))) if e else math.nan
