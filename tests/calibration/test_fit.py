"""The fit (rollwing_ros.calibration.fit) recovers known parameters from data the model made,
within its intervals, and says what the data cannot determine instead of returning a value."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from rollwing_ros.calibration.fit import Objective, calibrate
from rollwing_ros.calibration.measurements import MeasuredEvent, MeasuredPoint, Run, sign_groups
from rollwing_ros.calibration.parameters import BREAKAWAY, DEFAULT_FIT, LE, SLIDING, STIFFNESS, TE
from rollwing_ros.calibration.stick_model import Path, roll_rate_along
from rollwing_ros.sweep.summary import FALLING, RISING, SteadyPoint

TRUTH = {STIFFNESS: 0.85, BREAKAWAY: 1.3, SLIDING: 0.8, TE: 0.8, LE: 1.0}


def truth(start, factors=TRUTH):
    return {
        k: (start[k] * factors[k] if k in (STIFFNESS, BREAKAWAY, SLIDING) else factors.get(k, v))
        for k, v in start.items()
    }


def synthetic_run(model, theta, r: float, eta: float, rng, noise: float = 0.005) -> Run:
    """Steady points every 0.5 m/s up to 32 and down to 3 m/s, as the model has them (with
    noise), and the events between them."""
    speeds = [*np.arange(4.0, 32.01, 0.5), *np.arange(31.5, 2.99, -0.5)]
    n = len(speeds)
    path, idx = Path.through(speeds, [eta] * n, [r * eta] * n, [False] * n)
    p = roll_rate_along(model, theta, path)[idx] + rng.normal(0.0, noise, n)
    top = int(np.argmax(speeds))
    pts = [
        MeasuredPoint(
            u,
            float(q),
            max(0.01 * abs(q), 0.02),
            0 if abs(q) < 0.05 else int(np.sign(q)),
            eta,
            r * eta,
            False,
            RISING if i <= top else FALLING,
            j,
        )
        for i, (u, q, j) in enumerate(zip(speeds, p, idx, strict=True))
    ]
    run = Run(f"synthetic r={r}", path, pts)
    from rollwing_ros.calibration.measurements import _events

    run.events = _events(pts)
    return run


def test_known_parameters_are_recovered_within_the_intervals(cfg, model, start) -> None:
    rng = np.random.default_rng(3)
    true = truth(start)
    runs = [synthetic_run(model, true, r, cfg.eta_te, rng) for r in (0.0, 1.0, -1.0)]
    res = calibrate(model, runs, start, DEFAULT_FIT)
    assert set(res.fitted) == set(DEFAULT_FIT) and not res.held
    for n in DEFAULT_FIT:
        assert abs(res.values[n] - true[n]) <= res.ci95[n], (n, res.values[n], true[n], res.ci95[n])
        assert res.ci95[n] < 0.15 * abs(true[n]), n  # and the intervals say something
    assert np.all(np.abs(np.array(res.correlation)) <= 1.0 + 1e-9)


def test_speeds_alone_determine_only_the_friction_relative_to_the_surfaces(
    cfg, model, start
) -> None:
    """Start, stop and band speeds scale with the moments at rest: a trailing-edge factor and
    the friction moments act only through their ratio, and at r = 0 nothing depends on the
    leading edge. Calibrate holds those at their start values and says why."""
    rng = np.random.default_rng(4)
    t = truth(start, {STIFFNESS: 0.9, BREAKAWAY: 1.1, SLIDING: 0.8, TE: 0.9, LE: 1.0})
    run = synthetic_run(model, t, 0.0, cfg.eta_te, rng)
    run.points = []
    res = calibrate(model, [run], start, DEFAULT_FIT)
    assert "do not depend" in res.held[LE]
    assert "combination" in res.held[TE] and BREAKAWAY in res.held[TE]
    assert res.values[TE] == 1.0 and res.values[LE] == 1.0
    # what is determined: the friction in units of the trailing edge's moment, and the stiffness
    for n, v in ((BREAKAWAY, t[BREAKAWAY] / t[TE]), (SLIDING, t[SLIDING] / t[TE])):
        assert abs(res.values[n] - v) <= res.ci95[n] < 0.2 * v, n
    assert abs(res.values[STIFFNESS] - t[STIFFNESS]) <= res.ci95[STIFFNESS]


def test_a_measured_event_the_model_cannot_produce_counts_but_does_not_break_the_fit(
    cfg, model, start
) -> None:
    rng = np.random.default_rng(5)
    run = synthetic_run(model, start, 0.0, cfg.eta_te, rng)
    run.events.append(MeasuredEvent("start", 2.0, 2.5, 5.0, RISING, "impossible", 0.3))
    res = calibrate(model, [run], start, (STIFFNESS, SLIDING))
    assert res.fitted == [STIFFNESS, SLIDING]
    assert all(np.isfinite(v) for v in res.values.values())
    assert res.chi2_reduced > 1.0


def mirrored_after(run: Run, speed: float) -> Run:
    """The run as the R30A shows it after a stop close to its peak (rollwing_ros.calibration
    .direction): from the first stuck point on the falling branch at or below ``speed`` on, the
    roll rates have the opposite sign, and those points form sign group 1."""
    k = next(
        i
        for i, p in enumerate(run.points)
        if p.branch == FALLING and p.direction == 0 and p.airspeed <= speed
    )
    run.points = [
        p
        if i <= k
        else dataclasses.replace(p, roll_rate=-p.roll_rate, direction=-p.direction, sign_group=1)
        for i, p in enumerate(run.points)
    ]
    run.sign_groups = {1: "a stop close to the peak"}
    return run


def test_a_sign_group_is_fitted_with_its_sign(cfg, model, start) -> None:
    """The points after a stop at the R30A's peak, their signs mirrored: the fit gives the group
    the mirrored sign and recovers the parameters as if the signs had been measured; taken as
    measured, the same data pull the fit away (the failure the groups prevent)."""
    true = truth(start, {STIFFNESS: 0.95, BREAKAWAY: 0.9, SLIDING: 0.9, TE: 1.05, LE: 1.0})
    runs = [
        mirrored_after(synthetic_run(model, true, 0.0, cfg.eta_te, np.random.default_rng(6)), 25.0)
    ]
    res = calibrate(model, runs, start, DEFAULT_FIT)
    for n in res.fitted:
        assert abs(res.values[n] - true[n]) <= res.ci95[n], (n, res.values[n], true[n])
    assert Objective(model, runs).signs(res.values) == [{1: -1}]
    assert 0.0 < res.chi2_reduced < 3.0
    as_measured = [
        dataclasses.replace(
            runs[0], points=[dataclasses.replace(p, sign_group=0) for p in runs[0].points]
        )
    ]
    assert calibrate(model, as_measured, start, DEFAULT_FIT).chi2_reduced > 100.0


def test_a_stop_close_to_the_peak_starts_a_sign_group() -> None:
    """Stuck points whose R30A angle lies within the half-width of a peak (pi/2 + k pi) start a
    group, once per rest; a stop farther away, or a last rest with nothing rolling after it, does
    not."""
    half = math.radians(2.0)
    rest_angle = {
        10.0: 0.0,
        20.0: 7.5 * math.pi + math.radians(1.0),
        21.0: 7.5 * math.pi + math.radians(1.0),
        26.0: 2.5 * math.pi + math.radians(3.0),
        5.0: 0.5 * math.pi,
    }
    rows = [
        (10.0, 0.0),
        (15.0, 3.0),
        (20.0, 0.0),
        (21.0, 0.0),
        (23.0, 1.0),
        (26.0, 0.0),
        (27.0, -1.0),
        (5.0, 0.0),
    ]
    t = np.arange(0, 8 * 10, 0.01)
    angle = np.zeros_like(t)
    pts = []
    for k, (u, p) in enumerate(rows):
        stamp = 10.0 * (k + 1)
        angle[(t > stamp - 10.0) & (t <= stamp)] = rest_angle.get(u, 0.0)
        pts.append(SteadyPoint(u, p, 0.0, RISING, p == 0.0, stamp))
    direction = [int(np.sign(p)) for _, p in rows]
    groups, causes = sign_groups(pts, direction, t, angle, half, 1.0)
    assert groups == [0, 0, 0, 1, 1, 1, 1, 1]
    assert (
        list(causes) == [1] and "1.00 deg from the peak" in causes[1] and "20.00 m/s" in causes[1]
    )
