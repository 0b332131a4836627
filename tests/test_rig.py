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
    # It never reached the extreme at 90 deg: the track is at 85, not at the mirror 95 deg.
    assert b.angle[-1] == pytest.approx(stop, abs=0.03)


def _stop_and_go(p0: float, stop: float, p_after: float, fs: float) -> tuple[np.ndarray, ...]:
    """Roll at p0, decelerate uniformly to rest at ``stop`` (rad), rest 1 s, accelerate to
    p_after in 0.5 s and roll on for 2 s: the true angle at ``fs`` Hz, and the starting angle."""
    t_pre, t_dec, t_hold, t_acc, t_run = 1.0, 1.5, 1.0, 0.5, 2.0
    t = np.arange(1, int((t_pre + t_dec + t_hold + t_acc + t_run) * fs) + 1) / fs
    start = stop - p0 * t_pre - 0.5 * p0 * t_dec
    s1 = np.clip(t - t_pre, 0.0, t_dec)
    s2 = np.clip(t - t_pre - t_dec - t_hold, 0.0, t_acc)
    s3 = np.clip(t - t_pre - t_dec - t_hold - t_acc, 0.0, None)
    phi = (
        start
        + p0 * np.minimum(t, t_pre)
        + p0 * s1
        - 0.5 * p0 / t_dec * s1**2
        + 0.5 * p_after / t_acc * s2**2
        + p_after * s3
    )
    return t, phi, np.array(start)


@pytest.mark.parametrize("fs", [1000.0, 100.0])
@pytest.mark.parametrize("stop_deg", [78.0, 84.0, "edge-", "edge+", 96.0, 102.0])
@pytest.mark.parametrize("p0", [2.0, -0.5])
@pytest.mark.parametrize("p_after", [-3.0, 3.0])
def test_r30a_keeps_the_sign_when_the_wing_stops_in_the_flat_zone_and_starts_again(
    fs: float, stop_deg: float | str, p0: float, p_after: float
) -> None:
    """Stopping short of the extreme at 90 deg or beyond it, down to 0.5 deg outside the band
    where it is ambiguous ("edge-", "edge+"), then turning back or going on: one channel reads
    the same there either way, and only the passages through the peak tell which. The roll rate
    after the restart has the true sign and value."""
    ch = R30AChannel(R30AModel(sample_rate=fs), seed=11)
    edge = math.degrees(ch.ambiguous_half_width()) + 0.5
    deg = {"edge-": 90.0 - edge, "edge+": 90.0 + edge}.get(str(stop_deg), stop_deg)
    stop = math.copysign(math.radians(float(deg)), p0) + 2.0 * math.pi
    t, phi, start = _stop_and_go(p0, stop, p_after, fs)
    ch.reset(float(start))
    b = ch.sample_batch(t, phi)
    assert np.mean(b.roll_rate[-int(fs) :]) == pytest.approx(p_after, rel=0.02)
    assert b.angle[-1] == pytest.approx(phi[-1], abs=0.05)


def test_r30a_tracks_a_slow_roll_through_the_flat_zone_without_losing_a_turn() -> None:
    ch = R30AChannel(R30AModel(), seed=2)
    t = np.arange(1, 40001) * 1e-3
    p = 0.2  # rad/s: about 2.5 s in each flat zone
    b = ch.sample_batch(t, p * t)
    assert b.angle[-1] == pytest.approx(p * t[-1], abs=0.05)
    assert np.percentile(np.abs(b.roll_rate[2000:] - p), 99) < 0.05


def test_r30a_ambiguous_band_is_a_few_degrees_and_widens_at_low_sample_rates() -> None:
    fast = math.degrees(R30AChannel(R30AModel(sample_rate=1000.0)).ambiguous_half_width())
    slow = math.degrees(R30AChannel(R30AModel(sample_rate=100.0)).ambiguous_half_width())
    assert 1.0 < fast < slow < 5.0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_r30a_sign_follows_the_wing_through_the_friction_band_at_reversal(cfg, seed: int) -> None:
    """r = -1, the tunnel ramped slowly from 18 to 27 m/s and back: the wing rolls one way, stops in
    the friction band around reversal (wherever on the dial friction holds it), and rolls the other
    way. The R30A's roll rate keeps the sign of the true one at every sample where the wing rolls."""
    rig = Rig(cfg, twin_from_dict(cfg.extra["twin"]), seed=seed)
    rig.set_surfaces(math.radians(5.0), -math.radians(5.0))
    rig.set_tunnel(TunnelModel(time_constant=0.0, max_rate=0.25, max_speed=40.0))
    rig.set_airspeed(18.0)
    rig.advance(80.0)
    signs = set()
    checked = 0
    for target in (27.0, 18.0):
        rig.set_airspeed(target)
        for _ in range(900):
            b = rig.advance(0.05)
            true_rate = Rig.rep103_roll(rig.state().roll_rate)
            if abs(true_rate) > 0.5:
                assert np.sign(b.roll_rate[-1]) == np.sign(true_rate), (rig.time, true_rate)
                signs.add(float(np.sign(true_rate)))
                checked += 1
    assert signs == {-1.0, 1.0} and checked > 500


@pytest.mark.parametrize("fs", [1000.0, 100.0])
@pytest.mark.parametrize("p_final", [30.0, 100.0, -60.0])
def test_r30a_follows_a_wing_spinning_up_to_high_rates(fs: float, p_final: float) -> None:
    """From rest to p_final in 2 s: at 100 Hz and 30 rad/s a sample steps 17 deg, more than the
    flat zone's half-width, so the zone is crossed in one or two samples."""
    ch = R30AChannel(R30AModel(sample_rate=fs), seed=4)
    t = np.arange(1, int(6 * fs) + 1) / fs
    phi = np.where(t < 2.0, 0.25 * p_final * t**2, p_final + p_final * (t - 2.0))
    b = ch.sample_batch(t, phi)
    assert np.mean(b.roll_rate[-int(fs) :]) == pytest.approx(p_final, rel=1e-3)
    assert b.angle[-1] == pytest.approx(phi[-1], abs=0.05)
    true_rate = np.where(t < 2.0, 0.5 * p_final * t, p_final)
    moving = np.abs(true_rate) > 1.0
    assert np.all(np.sign(b.roll_rate[moving]) == np.sign(true_rate[moving]))
