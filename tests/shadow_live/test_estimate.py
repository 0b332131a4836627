"""The live re-identification (rollwing_ros.shadow_live.estimate): a reference bag fed as it
would arrive, in chunks of about 1 s of sim time in stamp order, ends where calibrate's least
squares on the finished bag ends, within its 95 % intervals; the estimates along the way have
finite intervals inside the fit's bounds once the points outnumber the parameters; nothing is
re-fitted without a new steady point; before one there is no estimate, and no NaN."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from rollwing_ros.bag.columns import Recording, read_recording
from rollwing_ros.calibration.crossval import fit_form
from rollwing_ros.calibration.fit import FitResult
from rollwing_ros.calibration.measurements import read_run
from rollwing_ros.calibration.parameters import PARAMETERS
from rollwing_ros.interfaces import rig_description
from rollwing_ros.interfaces.rig_description import RigDescription
from rollwing_ros.ros.jobs.calibrate_job import (
    CalibrationInputError,
    chosen_form,
    config_name,
    starting_configuration,
)
from rollwing_ros.shadow_live.estimate import Columns, Estimate, OnlineEstimate

BAG = Path(__file__).resolve().parents[2] / "bags" / "reference" / "ref_r0_flexible"
CHUNK = 1.0  # s of sim time

#: A params file's start away from the values the bag was recorded with (as tests/test_calibrate).
AWAY = {
    "torsional_stiffness": 1.2,
    "friction.breakaway_moment": 0.8,
    "friction.sliding_moment": 1.25,
}


@pytest.fixture(scope="module")
def recording() -> Recording:
    return read_recording(BAG)


@pytest.fixture(scope="module")
def description(recording) -> RigDescription:
    return RigDescription.from_yaml(recording.topic(rig_description.TOPIC)[0][1].data)


@pytest.fixture(scope="module")
def away(tmp_path_factory, description) -> Path:
    """A params file starting the fit away from the configuration's (= the recorded) values."""
    cfg = starting_configuration(config_name(None, [description])).start
    start = {n: cfg[n] * f for n, f in AWAY.items()} | {"effectiveness.trailing_edge": 0.85}
    path = tmp_path_factory.mktemp("params") / "away.yaml"
    path.write_text(yaml.safe_dump({"rollwing_sim": {"ros__parameters": start}}))
    return path


def offline(params_file: Path | None, description: RigDescription) -> tuple[FitResult, Any]:
    """calibrate's least squares on the finished bag, from the same start, by the library."""
    begin = starting_configuration(config_name(None, [description]), params_file)
    run = read_run(BAG)
    return fit_form(begin.model, [run], begin.start, chosen_form("auto", None, bags=True)), run


def chunks(rec: Recording, step: float = CHUNK):
    """The three streams cut at the same sim times, every ``step`` s, in stamp order."""
    tun, r30a, wing = rec.stream("/tunnel/state"), rec.stream("/r30a"), rec.stream("/wing/state")
    t = [s.stamp_ns * 1e-9 for s in (tun, r30a, wing)]
    end = max(float(x[-1]) for x in t)
    edges = np.arange(step, end + 2 * step, step)
    cut = [np.searchsorted(x, edges, side="left") for x in t]
    lo = [0, 0, 0]
    for k in range(edges.size):
        hi = [int(c[k]) for c in cut]
        yield (
            (
                t[0][lo[0] : hi[0]],
                tun["airspeed_setpoint"][lo[0] : hi[0]],
                tun["airspeed"][lo[0] : hi[0]],
            ),
            (t[1][lo[1] : hi[1]], r30a["roll_rate"][lo[1] : hi[1]], r30a["angle"][lo[1] : hi[1]]),
            (
                t[2][lo[2] : hi[2]],
                wing["eta_te"][lo[2] : hi[2]],
                wing["eta_le"][lo[2] : hi[2]],
                wing["spring_locked"][lo[2] : hi[2]],
            ),
        )
        lo = hi


def feed(est: OnlineEstimate, rec: Recording) -> list[Estimate | None]:
    """Every chunk in turn, updating after each; the estimate after each update."""
    out = []
    for tun, r30a, wing in chunks(rec):
        est.add_tunnel(*tun)
        est.add_r30a(*r30a)
        est.add_wing(*wing)
        out.append(est.update())
    out.append(est.update(final=True))
    return out


def fit_bounds(est: OnlineEstimate, name: str) -> tuple[float, float]:
    """The bounds the configuration's start gives a parameter (calibration.fit._Scaled)."""
    p = PARAMETERS[name]
    lo, hi = est.form.bounds.get(name, (p.lo, p.hi))
    k = est.theta0[name] if p.relative else 1.0
    return lo * k, hi * k


@pytest.mark.parametrize("start", ["configuration", "params file away"])
def test_live_ends_where_calibrate_ends(start, recording, description, away, capsys) -> None:
    params = away if start != "configuration" else None
    est = OnlineEstimate.for_description(description, params_file=params)
    ref, run = offline(params, description)
    history = feed(est, recording)
    end = history[-1]
    assert end is not None and end.warm
    # offline calibrate reports the posterior's median and interval; this is its least squares
    assert set(end.values) == set(ref.fitted) and set(end.held) == set(ref.held)
    for n in ref.fitted:
        assert abs(end.values[n] - ref.values[n]) <= ref.ci95[n], (n, end.values[n], ref.values[n])
        assert end.ci95[n] == pytest.approx(ref.ci95[n], rel=0.05), n
    assert (end.points, end.events) == (len(run.points), len(run.events))
    # one fit per settled steady point that gave something to fit, none otherwise
    estimates = [e for e in history if e is not None]
    assert len({id(e) for e in estimates}) == est.fits
    for e in estimates:
        assert all(math.isfinite(v) for v in (*e.values.values(), *e.ci95.values())), e
        assert e.bounded, e
        if e.dof >= len(e.values):  # more residuals than parameters twice over: bounded
            for n in e.values:
                lo, hi = fit_bounds(est, n)
                a, b = e.interval(n)
                assert lo <= a < e.values[n] < b <= hi, (n, e.points, (a, b), (lo, hi))
    assert end.ci95["torsional_stiffness"] < 0.01 * end.values["torsional_stiffness"]
    ms = np.array(est.fit_times) * 1e3
    with capsys.disabled():
        print(
            f"\n[{start}] {est.fits} fits, fit time median {np.median(ms):.1f} ms, "
            f"max {ms.max():.1f} ms (first, cold: {ms[0]:.1f} ms)"
        )
    assert np.median(ms) < 500.0  # milliseconds, not seconds (about 20 ms on the dev machine)


def test_no_estimate_before_a_steady_point(recording, description) -> None:
    est = OnlineEstimate.for_description(description)
    assert est.update() is None and est.estimate is None and est.reason  # nothing received
    history = []
    for tun, r30a, wing in chunks(recording):
        est.add_tunnel(*tun)
        est.add_r30a(*r30a)
        est.add_wing(*wing)
        history.append(est.update())
        if est.run is not None:
            break
    # the first steady points are stuck: a run, nothing to fit yet, no estimate
    assert all(e is None for e in history) and est.fits == 0
    assert isinstance(est.reason, str) and est.reason and "nan" not in est.reason.lower()


def test_an_update_with_nothing_new_does_not_refit(recording, description) -> None:
    est = OnlineEstimate.for_description(description)
    it = chunks(recording)
    while est.estimate is None:
        tun, r30a, wing = next(it)
        est.add_tunnel(*tun)
        est.add_r30a(*r30a)
        est.add_wing(*wing)
        est.update()
    first, fits = est.estimate, est.fits
    assert est.update() is first and est.fits == fits  # nothing new
    # more of the same plateau (its setpoint unchanged) and more R30A samples: nothing settles
    t_last = float(est.tunnel.view("stamp")[-1])
    sp = float(est.tunnel.view("setpoint")[-1])
    est.add_tunnel(np.array([t_last + 0.05]), np.array([sp]), np.array([sp]))
    t_r = float(est.r30a.view("stamp")[-1])
    est.add_r30a(np.array([t_r + 0.01]), np.zeros(1), np.zeros(1))
    assert est.update() is first and est.fits == fits


def test_a_description_of_another_rig_is_refused(description) -> None:
    other = RigDescription("numerical_study", 0, 0.0, 20.0, {})
    with pytest.raises(CalibrationInputError, match="numerical_study"):
        OnlineEstimate(starting_configuration("experimental_rig"), other)
    changed = RigDescription("experimental_rig", 0, 0.0, 20.0, {"air_density": 1.0})
    with pytest.raises(CalibrationInputError, match="air_density"):
        OnlineEstimate.for_description(changed)


def test_columns_grow_by_doubling() -> None:
    c = Columns({"a": float, "b": bool}, capacity=4)
    parts = [np.arange(k, dtype=float) for k in range(1, 60)]
    grown = 0
    for p in parts:
        before = c._data["a"]
        c.append(a=p, b=p > 2)
        grown += c._data["a"] is not before
    whole = np.concatenate(parts)
    assert np.array_equal(c.view("a"), whole) and np.array_equal(c.view("b"), whole > 2)
    assert grown <= math.ceil(math.log2(whole.size / 4)) + 1
    with pytest.raises(ValueError, match="lengths"):
        c.append(a=np.zeros(2), b=np.zeros(3, bool))
