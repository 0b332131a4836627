"""The stick model (rollwing_ros.calibration.stick_model) is the steady model of
rollwing_ros.aeroelastic.steady with the twin's friction, at any parameters."""

from __future__ import annotations

import numpy as np
import pytest

from rollwing_ros.aeroelastic.roll_curves import RigCurves
from rollwing_ros.aeroelastic.steady import SteadyAeroelastic
from rollwing_ros.calibration.parameters import BREAKAWAY, ELASTIC_AXIS, LE, SLIDING, STIFFNESS, TE
from rollwing_ros.calibration.stick_model import START, STOP, Path, roll_rate_along
from rollwing_ros.rig.rig import calibrated_friction
from rollwing_ros.rig.twin_config import twin_from_dict


def test_start_values_are_the_twins(cfg, start) -> None:
    fr = calibrated_friction(
        SteadyAeroelastic(cfg.build_lattice(), cfg.elastic_axis),
        cfg,
        twin_from_dict(cfg.extra["twin"]),
    )
    assert start[BREAKAWAY] == pytest.approx(fr.breakaway, rel=1e-12)
    assert start[SLIDING] == pytest.approx(fr.sliding, rel=1e-12)
    assert (start[TE], start[LE], start[ELASTIC_AXIS]) == (1.0, 1.0, 0.25)


@pytest.mark.parametrize("changes", [{}, {STIFFNESS: 0.8, TE: 0.7, LE: 1.3, ELASTIC_AXIS: 0.3}])
def test_moments_and_roll_rates_are_the_steady_models(cfg, model, start, changes) -> None:
    theta = {**start, **{k: (v * start[k] if k == STIFFNESS else v) for k, v in changes.items()}}
    c = cfg.with_(
        torsional_stiffness=theta[STIFFNESS],
        elastic_axis=theta[ELASTIC_AXIS],
        te=cfg.te.__class__(cfg.te.chord_fraction, effectiveness=theta[TE]),
        le=cfg.le.__class__(cfg.le.chord_fraction, effectiveness=theta[LE]),
    )
    steady = SteadyAeroelastic(c.build_lattice(), c.elastic_axis)
    u = np.array([7.0, 14.0, 21.0, 27.0])
    te, le = np.full(4, cfg.eta_te), np.full(4, -0.5 * cfg.eta_te)
    for locked in (False, True):
        lk = np.full(4, locked)
        m = model.rest_moment(theta, u, te, le, lk)
        s = steady.solve(c.lam(u), cfg.eta_te, -0.5 * cfg.eta_te, spring_locked=locked)
        assert np.allclose(m, 2 * s.moment_at_rest * c.air_density * u**2 * c.chord**3, rtol=1e-10)
        d = np.sign(m)
        p = model.rolling_rate(theta, u, te, le, lk, d)
        fbar = theta[SLIDING] / (2 * c.air_density * u**2 * c.chord**3)
        s = steady.solve(c.lam(u), cfg.eta_te, -0.5 * cfg.eta_te, fbar, spring_locked=locked)
        rolling = ~s.stuck
        assert rolling.any()
        assert np.allclose(p[rolling], (s.p_bar * u / c.chord)[rolling], rtol=1e-10)


def test_the_sweep_starts_where_the_breakaway_was_calibrated_and_stops_where_the_sliding_was(
    cfg, model, start
) -> None:
    """At r = 0 the twin's friction is calibrated to start at 10.3 and stop at 5.4 m/s; the
    reversal band lies around the frictionless reversal speed (RigCurves)."""
    _, events = model.scan(start, Path.sweep(32.0, 3.0, cfg.eta_te, 0.0, False, step=0.05))
    kinds = [e.kind for e in events]
    assert kinds == [START, STOP, START, STOP, START, STOP]
    assert events[0].airspeed == pytest.approx(10.3, abs=1e-3)
    assert events[-1].airspeed == pytest.approx(5.4, abs=1e-3)
    u_r = RigCurves(cfg).reversal_speed(0.0)
    assert events[1].airspeed < u_r < events[2].airspeed
    assert events[4].airspeed < u_r < events[3].airspeed


def test_event_speeds_move_continuously_with_the_parameters(cfg, model, start) -> None:
    path = Path.sweep(32.0, 3.0, cfg.eta_te, 0.0, False, step=0.5)  # coarse: interpolation counts
    ks = start[STIFFNESS] * np.linspace(0.95, 1.05, 41)
    stops = [model.scan({**start, STIFFNESS: k}, path)[1][1].airspeed for k in ks]
    assert np.all(np.diff(stops) > 0.0)  # stiffer: later reversal
    assert np.max(np.abs(np.diff(stops))) < 0.1  # no jumps at grid points


def test_roll_rate_along_a_path_is_zero_where_stuck(cfg, model, start) -> None:
    path, idx = Path.through([8.0, 12.0, 20.0, 12.0, 8.0], [cfg.eta_te] * 5, [0.0] * 5, [False] * 5)
    p = roll_rate_along(model, start, path)
    at = p[idx]
    assert at[0] == 0.0 and at[1] > 0.0 and at[2] > 0.0
    assert at[3] == pytest.approx(at[1]) and at[4] > 0.0  # still rolling at 8 m/s on the way down
