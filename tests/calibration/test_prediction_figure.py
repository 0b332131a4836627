"""The prediction figure (rollwing_ros/calibration/prediction_figure.py) on a synthetic summary
shaped as ``calibrate --fit-runs`` writes it: three runs, one fitted; missing values as None."""

from __future__ import annotations

import html
import math
import re
from pathlib import Path

import matplotlib
import numpy as np
import pytest

from rollwing_ros.calibration.prediction_figure import prediction_figure


def curve(run: str, fitted: bool, r: float, start: float, band: list[float]) -> dict:
    """A run's median roll rate along a sweep up to 32 m/s and down to 3 m/s: zero below the
    start and in the band, otherwise a parabola through the band's middle, +-0.5 rad/s wide."""
    up, down = np.arange(0.5, 32.01, 0.5), np.arange(31.5, 2.99, -0.5)
    u = np.concatenate([up, down])
    p = 0.8 * u * (1 - u / np.mean(band)) * (u > start) * ((u < band[0]) | (u > band[1]))
    rate: list[float | None] = p.tolist()
    rate[2] = None  # (a point without a model value: JSON null)
    return {
        "run": run,
        "fitted": fitted,
        "eta_te": math.radians(5.0),
        "gearing_ratio": r,
        "spring_locked": False,
        "airspeed": u.tolist(),
        "branch": [0] * up.size + [1] * down.size,
        "rate": rate,
        "rate_low": (p - 0.5).tolist(),
        "rate_high": (p + 0.5).tolist(),
        "twin_events": {"start": start, "stop": 5.0, "band_rising": band, "band_falling": None},
    }


def event(run: str, what: str, measured: float, predicted: float | None) -> dict:
    kind, branch = ("start", "rising") if "start" in what else ("stop", "falling")
    return {
        "run": run,
        "event": what,
        "kind": kind,
        "branch": branch,
        "measured": measured,
        "sigma": 0.3,
        "predicted": predicted,
        "low": None if predicted is None else predicted - 0.7,
        "high": None if predicted is None else predicted + 0.8,
        "held_out": run != "r0_flexible",
    }


def summary() -> dict:
    return {
        "fit_runs": ["r0_flexible"],
        "curves": [
            curve("r0_flexible", True, 0.0, 10.3, [24.9, 26.0]),
            curve("r1_flexible", False, 1.0, 9.6, [25.4, 27.0]),
            curve("r-1_flexible", False, -1.0, 11.0, [22.0, 24.0]),
        ],
        "prediction": [
            event("r0_flexible", "rising start", 10.3, 10.5),
            event("r0_flexible", "falling stop", 5.4, 5.0),
            event("r1_flexible", "rising start", 7.5, 9.6),
            event("r1_flexible", "falling stop", 5.2, 5.5),
            event("r-1_flexible", "rising start", 12.0, 11.0),
            event("r-1_flexible", "falling stop", 19.1, None),  # the model has no such stop
        ],
    }


def test_one_panel_per_run_fitted_and_held_out_apart_and_none_handled(tmp_path: Path) -> None:
    s = summary()
    s["curves"][2]["twin_events"] = {"start": None, "stop": None, "band_rising": [None, None]}
    s["prediction"][3].update(low=None, high=None)  # a prediction without its interval
    with matplotlib.rc_context({"svg.fonttype": "none"}):  # (text as text, to read it back)
        paths = prediction_figure(s, tmp_path / "figs" / "prediction")
    assert paths == [tmp_path / "figs" / "prediction.png", tmp_path / "figs" / "prediction.svg"]
    assert paths[0].stat().st_size > 20_000
    svg = paths[1].read_text()
    assert svg.lstrip().startswith("<?xml")
    texts = [html.unescape(t) for t in re.findall(r"<text[^>]*>([^<]*)</text>", svg)]
    assert "r0_flexible: fitted" in texts
    assert "r1_flexible: held out (prediction)" in texts
    assert "r-1_flexible: held out (prediction)" in texts
    assert "eta_te = 5.0 deg, r = 0, flexible spring" in texts
    assert "eta_te = 5.0 deg, r = -1, flexible spring" in texts
    assert (
        "calibrated model (median parameters): start 9.6, stop 5.0, band rising 25.4-27.0 m/s"
        in texts
    )
    assert "measured start (printed, ±1.96 σ)" in texts
    assert "not predicted (stop)" in texts  # r = -1's falling stop at 19.1 m/s
    assert "roll rate p (rad/s," in texts  # (what the axis is: p, not p l / U)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda c: c.update(airspeed=[], branch=[], rate=[], rate_low=[], rate_high=[]), "empty"),
        (
            lambda c: c.update(rate=c["rate"][:-1]),
            r"arrays of different lengths \(airspeed 122, rate 121\)",
        ),
        (lambda c: c.pop("rate_high"), "has no 'rate_high'"),
        (lambda c: c.update(branch=[2] * len(c["branch"])), "branch must be 0 .rising. or 1"),
        (lambda c: c.update(rate_low=["x"] * len(c["rate"])), "rate_low holds a value that is not"),
    ],
    ids=["empty", "mismatched", "missing", "branch", "not a number"],
)
def test_bad_curve_arrays_are_a_clear_value_error(tmp_path: Path, change, message) -> None:
    s = summary()
    change(s["curves"][1])
    with pytest.raises(ValueError, match=rf"prediction figure: curve of 'r1_flexible'.*{message}"):
        prediction_figure(s, tmp_path / "prediction")
    assert not list(tmp_path.iterdir())  # refused before drawing


def test_a_summary_without_curves_or_with_a_stray_event_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="the summary has no curves"):
        prediction_figure({"fit_runs": [], "curves": [], "prediction": []}, tmp_path / "p")
    s = summary()
    s["prediction"].append(event("r2_flexible", "rising start", 8.0, 8.1))
    with pytest.raises(ValueError, match="an event of run 'r2_flexible', which has no curve"):
        prediction_figure(s, tmp_path / "p")
    s = summary()
    s["prediction"][0]["measured"] = None
    with pytest.raises(ValueError, match="r0_flexible, rising start: measured must be a finite"):
        prediction_figure(s, tmp_path / "p")
