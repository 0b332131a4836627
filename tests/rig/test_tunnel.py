"""The tunnel's airspeed law (rig/tunnel.py): the function the rig's time loop runs."""

from __future__ import annotations

import dataclasses
import math

import pytest

from rollwing_ros.rig import loop
from rollwing_ros.rig.rig import Rig
from rollwing_ros.rig.tunnel import TunnelModel
from rollwing_ros.rig.tunnel_law import tunnel_advance
from rollwing_ros.rig.twin_config import twin_from_dict


def test_tunnel_lag_and_rate_limit() -> None:
    t = TunnelModel(time_constant=1.0, max_rate=1.0, max_speed=40.0)
    u = 0.0
    for _ in range(1000):
        u = t.advance(u, 20.0, 0.01)
    assert u == pytest.approx(10.0, abs=1e-9)  # rate limited: 1 m/s^2 for 10 s
    assert t.advance(39.9, 100.0, 1.0) == 40.0
    with pytest.raises(ValueError, match="max rate"):
        TunnelModel(max_rate=0.0)


def test_the_lag_is_exact_over_any_step() -> None:
    """Below the rate limit, U(t) = U_set + (U_0 - U_set) exp(-t/tau) whatever the steps."""
    t = TunnelModel(time_constant=1.5, max_rate=100.0, max_speed=40.0)
    u_coarse, u_fine = 5.0, 5.0
    for _ in range(10):
        u_coarse = t.advance(u_coarse, 20.0, 0.3)
    for _ in range(3000):
        u_fine = t.advance(u_fine, 20.0, 0.001)
    exact = 20.0 + (5.0 - 20.0) * math.exp(-3.0 / 1.5)
    assert u_coarse == pytest.approx(exact, rel=1e-12)
    assert u_fine == pytest.approx(exact, rel=1e-11)
    assert TunnelModel(time_constant=0.0, max_rate=100.0).advance(5.0, 20.0, 1.0) == 20.0
    assert t.advance(30.0, 50.0, 10.0) == 40.0  # a setpoint above the top speed: the top


def test_the_rig_runs_the_tunnel_law_of_its_tunnel_model(cfg) -> None:
    """With the aerodynamics off (min_aero_speed above the top speed) the rig steps by the sensor
    period; its airspeed is TunnelModel.advance iterated over the same steps, to the bit."""
    twin = dataclasses.replace(twin_from_dict(cfg.extra["twin"]), min_aero_speed=50.0)
    rig = Rig(cfg, twin)
    tunnel = TunnelModel(time_constant=1.5, max_rate=1.0, max_speed=40.0)
    rig.set_tunnel(tunnel)
    rig.set_airspeed(20.0)
    rig.advance(3.0)
    u, t, dt = 0.0, 0.0, rig.sensor.period
    while t < 3.0 - 1e-12:
        u = tunnel.advance(u, 20.0, dt)
        t += dt
    assert rig.state().airspeed == u
    assert rig.time == t
    assert 2.0 < u < 3.0  # rate limited at first, then the lag: less than 1 m/s^2 for 3 s
    assert loop.tunnel_advance is tunnel_advance
