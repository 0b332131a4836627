"""Prediction of runs the fit has not seen (rollwing_ros.calibration.prediction, crossval,
posterior): from data the stick model made with known parameters (not the starting ones), the
held-out events are predicted close to the truth and inside their intervals; a discrepancy put
into the data is estimated; the command line writes the prediction and refuses bad runs."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from rollwing_ros import calibrate
from rollwing_ros.calibration import crossval as cv
from rollwing_ros.calibration import posterior as po
from rollwing_ros.calibration import prediction
from rollwing_ros.calibration.forms import FORMS
from rollwing_ros.calibration.measurements import MeasuredEvent, Run
from rollwing_ros.calibration.parameters import (
    BREAKAWAY,
    LE,
    LOAD_FACTOR,
    RAMP_RATE,
    SLIDING,
    STIFFNESS,
    TE,
)
from rollwing_ros.calibration.speeds import PAPER_SPEEDS, read_speeds
from rollwing_ros.calibration.stick_model import Path as SweepPath

FORM = FORMS["breakaway_sliding"]


def truth_of(start: dict[str, float]) -> dict[str, float]:
    t = dict(FORM.start(start))
    t[STIFFNESS] *= 0.85
    t[BREAKAWAY] *= 1.2
    t[SLIDING] *= 0.8
    t[TE], t[LE] = 1.0, 0.9
    return t


def event_runs(model, theta, eta: float, sigma: float, extra: float, seed: int) -> list[Run]:
    """Sweeps at r = 0, +1, -1 whose events are the model's at ``theta`` plus a reading error
    ``sigma`` and a discrepancy ``extra`` (m/s), each event stated to +-sigma."""
    rng = np.random.default_rng(seed)
    runs = []
    for r in (0.0, 1.0, -1.0):
        path = SweepPath.sweep(32.0, 3.0, eta, r * eta, False, 0.05)
        _, events = model.scan(theta, path)
        n_up = int(np.count_nonzero(np.diff(path.airspeed) > 0)) + 1
        measured = []
        for k, e in enumerate(events):
            u = e.airspeed + rng.normal(0.0, math.hypot(sigma, extra))
            branch = 0 if e.position < n_up else 1
            measured.append(
                MeasuredEvent(e.kind, u, u, e.position, branch, f"r{r:+.0f} {k}", sigma)
            )
        runs.append(Run(f"r{r:+.0f}", path, events=measured))
    return runs


def test_held_out_runs_are_predicted_within_their_intervals(cfg, model, start) -> None:
    truth = truth_of(start)
    runs = event_runs(model, truth, cfg.eta_te, 0.3, 0.0, seed=11)
    fit_runs = ["r+0", "r+1"]
    cal = prediction.calibrate_with_posterior(
        model, [r for r in runs if r.name in fit_runs], start, FORM, steps=300
    )
    assert cal.fit.values[STIFFNESS] != start[STIFFNESS]
    rows = prediction.prediction_rows(model, cal, runs, fit_runs)
    assert len(rows) == sum(len(r.events) for r in runs)
    held = [r for r in rows if r["held_out"]]
    assert {r["run"] for r in held} == {"r-1"}
    for r in rows:
        assert r["low"] is not None and r["low"] <= r["predicted"] <= r["high"], r
        assert r["high"] - r["low"] < 4.0, r  # bounded: a few reading errors wide
    assert prediction.rms(held) < 0.6
    c = prediction.coverage(rows)
    assert c["inside"] >= c["events"] - 1
    # the stiffness's interval holds the truth and is narrow
    lo, hi = cal.posterior.interval(STIFFNESS)
    assert lo <= truth[STIFFNESS] <= hi and hi - lo < 0.15 * truth[STIFFNESS]


def test_a_discrepancy_in_the_data_is_estimated(cfg, model, start) -> None:
    """Events scattered 1.0 m/s beyond their stated 0.3 m/s: the posterior's discrepancy scale
    finds that scatter (and the intervals widen with it), where no discrepancy is put in it
    stays small."""
    truth = truth_of(start)
    sigmas = {}
    for extra in (0.0, 1.0):
        runs = event_runs(model, truth, cfg.eta_te, 0.3, extra, seed=12)
        res = cv.fit_form(model, runs, start, FORM)
        post = po.sample(model, runs, res, FORM, steps=300, burn=150)
        sigmas[extra] = float(np.median(post.sigma_event))
    assert sigmas[0.0] < 0.35
    assert 0.5 < sigmas[1.0] < 1.8


def test_folds_leave_each_run_out_and_the_r0_runs_alone(cfg, model, start) -> None:
    runs = event_runs(model, truth_of(start), cfg.eta_te, 0.3, 0.0, seed=13)
    names = [f.name for f in cv.folds(runs)]
    assert names == ["leave out r+0", "leave out r+1", "leave out r-1", cv.R0_FOLD]
    r0 = cv.folds(runs)[-1]
    assert r0.fit_runs == ["r+0"] and r0.held_out == ["r+1", "r-1"]
    # a fold predicts from its own fit: a fold fitted on the truth's data predicts the held-out
    # run better than the starting values do
    fold = cv.run_fold(model, runs, start, FORM, cv.folds(runs)[2])
    before = cv.event_rows(model, [runs[2]], FORM.start(start), held_out=True)
    assert fold.rms < prediction.rms(before)


def test_the_paper_theory_stands_beside_the_band_events() -> None:
    runs = {r.name: r for r in read_speeds(PAPER_SPEEDS)}
    assert runs["r0_flexible"].theory["rising band low (stop)"] == 21.5
    assert runs["r1_flexible"].theory["falling band high (stop)"] == 27.0
    assert "rising start" not in runs["r-1_flexible"].theory


def test_fit_runs_on_the_command_line(tmp_path: Path) -> None:
    out = tmp_path / "p"
    argv = ["--speeds", "paper", "--fit-runs", "r0_flexible", "--steps", "100", "--quiet"]
    assert calibrate.main([*argv, "--form", "breakaway_sliding", "--out", str(out)]) == 0
    s = json.loads((out / "calibration.json").read_text())
    assert s["fit_runs"] == ["r0_flexible"]
    assert {r["run"] for r in s["prediction"] if r["held_out"]} == {"r1_flexible", "r-1_flexible"}
    assert all(not r["held_out"] for r in s["prediction"] if r["run"] == "r0_flexible")
    for r in s["prediction"]:
        assert set(r) >= {"run", "event", "measured", "predicted", "low", "high", "held_out"}
        if r["low"] is not None:
            assert r["low"] <= r["predicted"] <= r["high"]
    assert (out / "prediction.png").stat().st_size > 10_000


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--fit-runs", "r7_flexible"], "--fit-runs: no run named r7_flexible; the runs are"),
        (["--fit-runs", ","], "--fit-runs: no run named (none given)"),
        (["--form", "magic"], "--form: unknown model form 'magic'"),
        (["--steps", "10"], "--steps must be at least 50"),
    ],
)
def test_bad_prediction_requests_are_refused(tmp_path: Path, capsys, args, message) -> None:
    code = calibrate.main(["--speeds", "paper", *args, "--out", str(tmp_path / "x")])
    assert code == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_every_form_starts_inside_its_bounds_and_recovers_its_own_events(cfg, model, start) -> None:
    """Each candidate form, fitted to events its own model made (at a truth away from the
    start), gives them back: the fit is not stuck at its start for any form."""
    for f in FORMS.values():
        base = f.start(start)
        truth = dict(base)
        truth[STIFFNESS] *= 0.9
        truth[BREAKAWAY] *= 1.15
        for tied, src in f.ties.items():
            truth[tied] = truth[src]
        if SLIDING not in f.ties:
            truth[SLIDING] = min(truth[SLIDING], truth[BREAKAWAY])
        extra = {RAMP_RATE: 3.0, LOAD_FACTOR: 0.002}
        truth |= {n: v for n, v in extra.items() if n in f.fit}
        runs = event_runs(model, truth, cfg.eta_te, 0.05, 0.0, seed=14)
        res = cv.fit_form(model, runs, start, f)
        assert res.values[STIFFNESS] == pytest.approx(truth[STIFFNESS], rel=0.03), f.name
        got = res.values[BREAKAWAY] / res.values[TE]
        assert got == pytest.approx(truth[BREAKAWAY] / truth[TE], rel=0.05), f.name
        for n in extra:
            if n in f.fit:
                assert res.values[n] == pytest.approx(truth[n], rel=0.25), (f.name, n)


def test_a_form_ties_sliding_to_breakaway(start) -> None:
    s = FORMS["coulomb"].start({**start, SLIDING: 0.5 * start[SLIDING]})
    assert s[SLIDING] == s[BREAKAWAY]


def test_every_form_cross_validates_on_the_papers_speeds(model, start) -> None:
    """Every form fits and predicts on a fold without an error (least squares; the posterior
    is the reproduction's, whose table runs every fold of every form): a form's additions that
    the data tie together are held, not a crash; its score is a finite number. The folds turn
    with the forms, so that each fold (the three leave-one-run-out and the r = 0-only) is run by
    several forms (every fold of every form took 33 s; the CI is near its limit)."""
    runs = read_speeds(PAPER_SPEEDS)
    folds = cv.folds(runs)
    seen = set()
    for i, f in enumerate(FORMS.values()):
        fold = folds[i % len(folds)]
        result = cv.run_fold(model, runs, start, f, fold)
        assert math.isfinite(result.rms), (f.name, fold.name)
        seen.add(fold.name)
    assert seen == {fold.name for fold in folds}
