"""The reproduction's reading of why no form predicts the held-out runs closer
(rollwing_ros/validation/friction_per_run.py): each figure computed from the fit it explains, and
the note moves when the numbers do."""

from __future__ import annotations

from dataclasses import replace

import pytest

from rollwing_ros.calibration import crossval as cv
from rollwing_ros.calibration.forms import DEFAULT_FORM, FORMS
from rollwing_ros.calibration.parameters import BREAKAWAY, SLIDING
from rollwing_ros.calibration.speeds import PAPER_SPEEDS, read_speeds
from rollwing_ros.validation import friction_per_run as fpr
from rollwing_ros.validation.calibration_study import _setup, friction_reading


@pytest.fixture(scope="module")
def fitted():
    model, base = _setup()
    runs = read_speeds(PAPER_SPEEDS)
    fit = cv.fit_form(model, runs, base, FORMS[DEFAULT_FORM])
    return model, base, runs, fit.values


def _with_model_start(model, run, theta):
    """``run`` with its measured rising start moved to the model's own start at ``theta``."""
    start = fpr.rising_start(run)
    i = run.events.index(start)
    u = cv.event_speeds(model, run, theta)[i]
    assert u is not None
    events = list(run.events)
    events[i] = replace(start, lo=u, hi=u)
    return replace(run, events=events)


def test_a_start_the_model_makes_itself_implies_its_own_friction(fitted) -> None:
    """At the model's own start speed the moment at rest is the breakaway moment (to the
    scan's 0.05 m/s step), and twice the friction in the parameters halves the ratio."""
    model, _, runs, theta = fitted
    for run in runs:
        own = _with_model_start(model, run, theta)
        k = fpr.implied_friction(model, own, theta)
        assert k is not None and abs(k - 1.0) < 0.02, (run.name, k)
        double = {**theta, BREAKAWAY: 2 * theta[BREAKAWAY], SLIDING: 2 * theta[SLIDING]}
        assert fpr.implied_friction(model, own, double) == pytest.approx(k / 2, rel=1e-9)


def test_the_papers_starts_ask_for_different_frictions(fitted) -> None:
    """The measured starts (7.5 / 10.3 / 12 m/s) do not agree with one friction moment: r = +1
    asks for far less than r = 0 (module docstring; REPRODUCTION.md gives the figures)."""
    model, _, runs, theta = fitted
    k = fpr.implied_frictions(model, runs, theta)
    assert k["r1_flexible"] is not None and k["r0_flexible"] is not None
    assert k["r1_flexible"] / k["r0_flexible"] < 0.8


def test_a_held_out_run_with_its_own_friction_drops_only_its_start(fitted) -> None:
    model, base, runs, _ = fitted
    fold = next(f for f in cv.folds(runs) if f.name == cv.R0_FOLD)
    out = fpr.with_own_friction(model, runs, base, FORMS[DEFAULT_FORM], fold)
    held = [r for r in runs if r.name in fold.held_out]
    assert out["events"] == sum(len(r.events) for r in held) - len(held)
    assert set(out["friction_scale"]) == set(fold.held_out)
    assert 0.0 < out["rms_own_friction"] < 5.0 and 0.0 < out["rms_common_friction"] < 5.0


def test_the_narrowest_half_width_is_the_next_largest_miss() -> None:
    rows = [
        {"predicted": p, "measured": m, "held_out": h}
        for p, m, h in ((10.0, 12.0, True), (5.0, 5.5, True), (20.0, 19.0, True), (1, 9, False))
    ]
    assert fpr.narrowest_half_width(rows, 1) == pytest.approx(1.0)
    assert fpr.narrowest_half_width(rows, 2) == pytest.approx(0.5)
    assert fpr.narrowest_half_width(rows, 3) is None
    rows[0]["predicted"] = None  # an event the model does not make is a miss of any size
    assert fpr.narrowest_half_width(rows, 0) == float("inf")


def test_the_note_says_the_numbers_it_is_given() -> None:
    res = {
        "default_form": "paper_3d",
        "forms": [
            {
                "form": "paper_3d",
                "implied_friction": {"r0_flexible": 1.0, "r1_flexible": 0.62, "r-1_flexible": 1.1},
                "fitted_all": {},
            },
            {
                "form": "paper_3d_load",
                "implied_friction": {"r0_flexible": 1.0, "r1_flexible": 0.64, "r-1_flexible": 1.1},
                "fitted_all": {"friction.load_factor": 1e-3},
            },
        ],
        "own_friction": [
            {
                "fold": cv.R0_FOLD,
                "events": 8,
                "rms_own_friction": 1.16,
                "rms_common_friction": 1.18,
                "friction_scale": {"r1_flexible": 0.64, "r-1_flexible": 1.14},
            }
        ],
        "narrowest_half_width": {"1": 1.98, "2": 1.69},
        "air_density": 1.2,
    }
    text = "\n".join(friction_reading(res))
    assert "r1_flexible 0.62-0.64" in text and "1.18 to 1.16" in text and "1.98 m/s" in text
    assert "kappa q at most 0.086 at 12 m/s" in text  # 1e-3 1/Pa * 0.5 * 1.2 * 12^2
    res["forms"][0]["implied_friction"]["r1_flexible"] = 0.9
    res["narrowest_half_width"]["1"] = 0.4
    text = "\n".join(friction_reading(res))
    assert "r1_flexible 0.64-0.90" in text and "0.40 m/s" in text
