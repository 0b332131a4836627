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


def _twin_with(cfg, **friction):
    base = cfg.extra["twin"]
    return twin_from_dict({**base, "friction": {**base["friction"], **friction}})


@pytest.mark.parametrize(
    "law",
    [{"stribeck_speed": 8.0}, {"load_factor": 0.002}, {"stribeck_speed": 5.0, "viscous": 2e-4}],
)
def test_the_candidate_friction_laws_roll_as_the_twin_does(cfg, model, start, law) -> None:
    """The stick model's steady roll rate under the load-dependent and the Stribeck laws
    (calibration.forms) is the twin's: its rig run to steady at a constant 15 m/s
    (rollwing_ros.rig.loop's law). Within 0.5 %: the stick model solves the Stribeck balance on
    a grid of STRIBECK_GRID points (interpolated), the twin to round-off."""
    from rollwing_ros.calibration.parameters import LOAD_FACTOR, STRIBECK, VISCOUS
    from rollwing_ros.rig.rig import Rig
    from rollwing_ros.rig.tunnel import TunnelModel

    u = 15.0
    # the moments given (at q = 0), as a calibrated params file gives them: calibrated from the
    # start and stop speeds the twin would divide them by the load there
    given = {"breakaway_moment": start[BREAKAWAY], "sliding_moment": start[SLIDING]}
    rig = Rig(cfg, _twin_with(cfg, **given, **law))
    rig.set_tunnel(TunnelModel(time_constant=0.1, max_rate=20.0))
    rig.set_airspeed(u)
    rig.advance(30.0)
    names = {"stribeck_speed": STRIBECK, "load_factor": LOAD_FACTOR, "viscous": VISCOUS}
    theta = {**start, **{names[k]: v for k, v in law.items()}}
    one = np.array([1.0])
    te, le, lk = np.array([cfg.eta_te]), np.array([0.0]), np.array([False])
    p = model.rolling_rate(theta, np.array([u]), te, le, lk, one)[0]
    dry = model.rolling_rate(start, np.array([u]), te, le, lk, one)[0]
    assert rig.state().roll_rate == pytest.approx(p, rel=5e-3)
    assert abs(p / dry - 1.0) > 0.02  # the law matters at this speed


def test_a_stribeck_law_stops_the_wing_between_the_sliding_and_the_breakaway_moment(
    cfg, model, start
) -> None:
    """p_S -> 0 is the dry law (stop where the sliding moment holds it); a long Stribeck curve
    keeps the breakaway moment while rolling (stop = start); between, the stop moves up."""
    from rollwing_ros.calibration.parameters import STRIBECK

    path = Path.sweep(32.0, 3.0, cfg.eta_te, 0.0, False)
    stops = []
    for ps in (0.0, 1e-4, 1.0, 100.0):
        _, ev = model.scan({**start, STRIBECK: ps}, path)
        stops.append(ev[-1].airspeed)
        assert ev[-1].kind == STOP
    assert stops[1] == pytest.approx(stops[0], abs=0.02)
    assert stops[0] < stops[2] < stops[3]
    _, ev = model.scan({**start, STRIBECK: 100.0}, path)
    assert stops[3] == pytest.approx(ev[0].airspeed, abs=0.05)  # the start


def test_a_ramping_tunnel_lets_the_rolling_wing_run_on_below_its_quasi_static_stop(
    cfg, model, start
) -> None:
    """The test-procedure form (tunnel.ramp_rate): with the roll inertia, the faster the tunnel
    slows, the lower the wing stops (the paper's inertial reading of stop < start); at a slow
    ramp the stop is the quasi-static one."""
    from rollwing_ros.calibration.parameters import RAMP_RATE

    path = Path.sweep(32.0, 3.0, cfg.eta_te, 0.0, False)
    coulomb = {**start, SLIDING: start[BREAKAWAY]}
    _, quasi = model.scan(coulomb, path)
    stops = []
    for a in (0.01, 1.0, 5.0):
        _, ev = model.scan({**coulomb, RAMP_RATE: a}, path)
        assert ev[0].kind == START and ev[0].airspeed == pytest.approx(quasi[0].airspeed)
        stops.append(ev[-1].airspeed)
    assert stops[0] == pytest.approx(quasi[-1].airspeed, abs=0.05)
    assert stops[0] > stops[1] > stops[2]
    assert model.inertia == pytest.approx(1.197e-3, rel=0.01)  # the twin's (rig.inertia)


def test_the_paper_3d_factor_is_the_lattices_lift_slope_factor(cfg, model, start) -> None:
    """lattice.lift_slope_factor scales the incidence columns of T (rollwing_ros.aero.uvlm); the
    stick model's factor on H's columns is the same: its H equals a lattice's built with it."""
    from dataclasses import replace

    from rollwing_ros.calibration.parameters import LIFT_SLOPE

    f = 1.3
    lat = replace(cfg.lattice, lift_slope_factor=f)
    h = SteadyAeroelastic(cfg.with_(lattice=lat).build_lattice(), cfg.elastic_axis).H
    np.testing.assert_allclose(model.H({**start, LIFT_SLOPE: f}), h, rtol=1e-10, atol=1e-14)
