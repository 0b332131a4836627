"""The rig (rig/rig.py, no ROS): commands, start/stop hysteresis, divergence, the two model forms,
the calibrated friction and the R30A on the rolling wing."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rollwing_ros.aeroelastic.config import ConfigError
from rollwing_ros.aeroelastic.friction import calibrate_friction
from rollwing_ros.aeroelastic.rom import ReducedOrderStepper
from rollwing_ros.aeroelastic.stepping import FullOrderStepper
from rollwing_ros.rig import loop
from rollwing_ros.rig.rig import (
    REGIME_DIVERGED,
    REGIME_ROLLING,
    REGIME_STUCK,
    CommandRejected,
    DryFriction,
    Rig,
    calibrated_friction,
)
from rollwing_ros.rig.tunnel import TunnelModel
from rollwing_ros.rig.twin_config import twin_from_dict


@pytest.fixture()
def rig(cfg):
    return Rig(cfg, twin_from_dict(cfg.extra["twin"]))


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


def test_the_friction_calibration_round_trips_through_the_rig_on_a_slow_ramp(rig) -> None:
    """A round trip of the friction calibration, not a prediction: the breakaway moment was
    calibrated at U_d = 10.3 m/s and the sliding at 5.4 m/s (Eqs. 24-25), and the time-marched
    rig (inertia, tunnel lag) breaks free and stops there on a slow ramp. The physics of the stop
    below the start (which friction law, the tunnel's ramp) is judged by prediction:
    tests/calibration/test_stick_model.py and the cross-validation of the forms."""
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


def test_calibrated_friction_is_both_wings_at_rest_at_the_start_and_stop_speeds(cfg, rig) -> None:
    """Eqs. 24-25 with the total rolling moment of both wings: twice the paper's calibration
    (one wing) at the start speed for breakaway, at the stop speed for sliding; given moments win,
    and a sliding moment above breakaway is refused, not clipped (issue 26)."""
    twin = rig.twin
    f = calibrated_friction(rig.steady, cfg, twin)
    assert f.breakaway == 2.0 * calibrate_friction(rig.steady, cfg, 10.3, 0.0)
    assert f.sliding == 2.0 * calibrate_friction(rig.steady, cfg, 5.4, 0.0)
    assert f == rig.friction and 0.0 < f.sliding < f.breakaway
    given = twin_from_dict(
        {**cfg.extra["twin"], "friction": {"breakaway_moment": 0.01, "sliding_moment": 0.005}}
    )
    assert calibrated_friction(rig.steady, cfg, given) == DryFriction(0.01, 0.005)
    with pytest.raises(ConfigError, match=r"above friction\.breakaway_moment 0\.01 N m"):
        twin_from_dict({"friction": {"breakaway_moment": 0.01, "sliding_moment": 0.02}})
    above = twin_from_dict({**cfg.extra["twin"], "friction": {"sliding_moment": 0.5}})
    with pytest.raises(ConfigError, match=r"sliding_moment 0.5 N m \(given\) is above friction"):
        calibrated_friction(rig.steady, cfg, above)


def test_state_reads_the_loop_state_slots(rig) -> None:
    rig.set_surfaces(0.1, -0.05)
    rig.set_airspeed(12.0)
    rig.set_spring_locked(True)
    rig._st[loop.P], rig._st[loop.M_TWIST] = 0.25, -0.5
    s = rig.state()
    assert (s.eta_te, s.eta_le, s.airspeed_setpoint) == (0.1, -0.05, 12.0)
    assert (s.roll_rate, s.twist_moment, s.spring_locked) == (0.25, -0.5, True)
    assert s.regime == REGIME_STUCK
    assert all(isinstance(v, float) for v in (s.time, s.roll_rate, s.friction_moment))


def test_the_model_form_not_in_use_gets_placeholders_of_its_types(cfg) -> None:
    """One compiled signature for both forms: the placeholders have the dtypes and dimensions of
    the stepper's own kernel arrays, and the rig passes the placeholders of the form not in use."""

    def kinds(arrays: tuple) -> list:
        return [(a.dtype, a.ndim, a.shape) for a in arrays]

    fo_placeholder = FullOrderStepper.placeholder_kernel_arrays()
    lti_placeholder = ReducedOrderStepper.placeholder_kernel_arrays()
    for model in ("full", "rom"):
        rig = Rig(cfg, twin_from_dict({**cfg.extra["twin"], "aero_model": model}))
        if model == "full":
            (real, own), (unused, other) = (rig._fo, fo_placeholder), (rig._lti, lti_placeholder)
        else:
            (real, own), (unused, other) = (rig._lti, lti_placeholder), (rig._fo, fo_placeholder)
        assert kinds(unused) == kinds(other)
        assert [(a.dtype, a.ndim) for a in real] == [(a.dtype, a.ndim) for a in own]
        assert real[0].size > own[0].size  # the model's own state, not a placeholder
        batch = rig.advance(0.1)
        assert len(batch) == 100  # one R30A sample a millisecond


def test_sample_instants_stay_on_the_grid_of_the_rate_however_long_it_runs(rig) -> None:
    """The R30A sample instants are k / rate to the nanosecond after 1000 s (10^6 samples) in
    chunks of 250 ms: a count, not a running sum of floats (that drifted 17 ns by then, and a
    stream switched from blocks to samples showed the jump)."""
    period_ns = round(rig.sensor.period * 1e9)
    k0, worst = 1, 0
    while rig.time < 1000.0:
        b = rig.advance(0.25)
        k = np.arange(k0, k0 + len(b))
        k0 += len(b)
        worst = max(worst, int(np.max(np.abs(np.rint(b.stamp * 1e9) - k * period_ns))))
    assert k0 - 1 >= 10**6 and worst == 0
