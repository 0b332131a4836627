"""The rig (layer 2, no ROS): inertia, tunnel, friction with stick/slip, R30A chain, commands."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.rig import loop
from rollwing_ros.rig.inertia import InertiaModel
from rollwing_ros.rig.r30a import (
    STATUS_OK,
    STATUS_OUT_OF_LINEAR_RANGE,
    STATUS_SATURATED,
    R30AChannel,
    R30AModel,
    characteristic,
    inverse_characteristic,
)
from rollwing_ros.rig.rig import REGIME_DIVERGED, REGIME_ROLLING, REGIME_STUCK, CommandRejected, Rig
from rollwing_ros.rig.tunnel import TunnelModel
from rollwing_ros.rig.twin_config import twin_from_dict


@pytest.fixture(scope="module")
def cfg():
    return load_config("experimental_rig")


@pytest.fixture()
def rig(cfg):
    return Rig(cfg, twin_from_dict(cfg.extra["twin"]))


def test_inertia_derivation_by_hand() -> None:
    m = InertiaModel(0.1016, 0.1016, 0.0127)
    # Brass leading edge 1.73 x 10.16 x 0.317 cm, the rest aluminium.
    wing = 0.00317 * 0.1016 * (0.0173 * 8500 + (0.1016 - 0.0173) * 2700)
    assert m.wing_mass() == pytest.approx(wing, rel=1e-12)
    assert m.roll_inertia() == pytest.approx(1.2e-3, rel=0.05)


def test_tunnel_lag_and_rate_limit() -> None:
    t = TunnelModel(time_constant=1.0, max_rate=1.0, max_speed=40.0)
    u = 0.0
    for _ in range(1000):
        u = t.advance(u, 20.0, 0.01)
    assert u == pytest.approx(10.0, abs=1e-9)  # rate limited: 1 m/s^2 for 10 s
    assert t.advance(39.9, 100.0, 1.0) == 40.0
    with pytest.raises(ValueError, match="max rate"):
        TunnelModel(max_rate=0.0)


def test_roll_step_sticks_and_never_chatters() -> None:
    # Breakaway 1.0, sliding 0.5: a moment of 0.9 holds, 1.1 breaks away.
    assert loop.roll_step(0.0, True, 0.9, -0.1, 1.0, 0.01, 1.0, 0.5) == (0.0, True, 0.9)
    p, stuck, f = loop.roll_step(0.0, True, 1.1, -0.1, 1.0, 0.01, 1.0, 0.5)
    assert p > 0.0 and not stuck and f == 0.5
    # A rolling wing whose drive drops below sliding decelerates and stops exactly at zero.
    p, stuck = 1.0, False
    history = []
    for _ in range(5000):
        p, stuck, _ = loop.roll_step(p, stuck, 0.2, -0.1, 1.0, 0.01, 1.0, 0.5)
        history.append(p)
    assert p == 0.0 and stuck
    assert min(history) >= 0.0  # never through zero
    assert np.count_nonzero(np.diff(np.sign(history))) == 1


def test_characteristic_is_linear_to_quarter_percent_over_30_degrees() -> None:
    phi = np.radians(np.linspace(-30, 30, 601))
    g = characteristic(phi)
    slope, icpt = np.polyfit(phi, g, 1)
    nonlin = np.max(np.abs(g - (slope * phi + icpt))) / (slope * np.radians(30))
    assert nonlin < 0.003
    assert characteristic(np.pi) == pytest.approx(0.0, abs=1e-12)  # second null at 180 deg
    assert float(inverse_characteristic(characteristic(0.4))) == pytest.approx(0.4, abs=1e-12)


def test_r30a_tracks_continuous_rolling_through_full_turns() -> None:
    ch = R30AChannel(R30AModel(), seed=3)
    t = np.arange(1, 5001) * 1e-3
    p = 7.0  # rad/s: more than five turns in 5 s
    b = ch.sample_batch(t, p * t)
    assert np.mean(b.roll_rate[-1000:]) == pytest.approx(p, rel=1e-3)
    assert b.angle[-1] == pytest.approx(p * t[-1], abs=0.01)
    assert {STATUS_OK, STATUS_OUT_OF_LINEAR_RANGE} <= set(b.status.tolist())


def test_r30a_saturates_with_status_and_no_nan() -> None:
    ch = R30AChannel(R30AModel(gain=200.0), seed=1)
    b = ch.sample_batch(np.array([1e-3, 2e-3]), np.array([0.0, 1.0]))
    assert b.status[1] == STATUS_SATURATED and np.all(np.isfinite(b.angle))


def test_commands_beyond_limits_are_rejected(rig) -> None:
    for bad in (math.nan, -0.1, 41.0, math.inf):
        with pytest.raises(CommandRejected):
            rig.set_airspeed(bad)
    for te, le in ((math.nan, 0.0), (0.0, math.radians(21)), (-math.inf, 0.0)):
        with pytest.raises(CommandRejected):
            rig.set_surfaces(te, le)
    with pytest.raises(CommandRejected):
        rig.set_friction(0.001, 0.002)
    rig.set_surfaces(0.1, -0.05)
    assert rig.state().eta_te == 0.1


def test_start_stop_hysteresis_on_a_slow_ramp(rig) -> None:
    """Breakaway at U_d = 10.3 m/s on the way up, the wing stops near 5.4 m/s on the way down."""
    rig.set_tunnel(TunnelModel(time_constant=0.0, max_rate=0.1, max_speed=40.0))
    rig.set_airspeed(14.0)
    start = stop = None
    while rig.time < 150.0:
        rig.advance(0.05)
        s = rig.state()
        if start is None and s.regime == REGIME_ROLLING:
            start = s.airspeed
    rig.set_airspeed(0.0)
    while rig.time < 300.0:
        rig.advance(0.05)
        s = rig.state()
        if stop is None and s.regime == REGIME_STUCK:
            stop = s.airspeed
    assert start == pytest.approx(10.3, abs=0.05)
    assert stop == pytest.approx(5.4, rel=0.05)


def test_rom_and_full_rig_agree_in_steady_state(cfg) -> None:
    rates = []
    for model in ("full", "rom"):
        rig = Rig(cfg, twin_from_dict({**cfg.extra["twin"], "aero_model": model}))
        rig.set_tunnel(TunnelModel(time_constant=0.1, max_rate=20.0))
        rig.set_airspeed(18.0)
        rig.advance(12.0)
        rates.append(rig.state().roll_rate)
    assert rates[1] == pytest.approx(rates[0], rel=1e-4)


def test_divergence_holds_state_without_nan(cfg) -> None:
    rig = Rig(cfg.with_(torsional_stiffness=0.02), twin_from_dict(cfg.extra["twin"]))
    rig.set_tunnel(TunnelModel(time_constant=0.1, max_rate=20.0))
    rig.set_airspeed(30.0)
    rig.advance(5.0)
    s = rig.state()
    assert s.regime == REGIME_DIVERGED
    assert all(math.isfinite(v) for v in (s.twist, s.roll_rate, s.roll_angle))
    rig.set_airspeed(1.0)
    rig.advance(30.0)
    assert rig.state().regime != REGIME_DIVERGED


def test_r30a_rate_decays_when_the_wing_stops_near_an_extreme() -> None:
    """A wing that slows down and stops at 85 deg (inside the characteristic's flat zone)."""
    ch = R30AChannel(R30AModel(), seed=5)
    t = np.arange(1, 8001) * 1e-3
    p0, stop = 2.0, 1.4835  # rad/s, rad (85 deg)
    decel = p0**2 / (2 * stop)
    t_stop = p0 / decel
    phi = np.where(t < t_stop, p0 * t - 0.5 * decel * t**2, stop)
    b = ch.sample_batch(t, phi)
    assert abs(np.mean(b.roll_rate[-1000:])) < 0.05
    # Within the flat zone one channel cannot tell 85 from 95 deg: the angle is in the zone.
    assert abs(np.sin(b.angle[-1])) > 0.95
