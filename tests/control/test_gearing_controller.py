"""The gearing controller: no chattering in a slow noisy ramp, a safe hold on a bad or stale airspeed."""

from __future__ import annotations

import math

import numpy as np

from rollwing_ros.control.gearing_controller import GearingController, GearingSettings

MAX = math.radians(5.0)


def test_controller_does_not_chatter_in_a_slow_noisy_ramp(gearing_rig) -> None:
    cfg, _, s = gearing_rig
    ctl = GearingController(s, cfg.chord, GearingSettings(hysteresis=0.5))
    rng = np.random.default_rng(0)
    t = np.arange(0.0, 300.0, 0.01)
    u = 15.0 + 20.0 * t / 300.0 + rng.normal(0.0, 0.2, t.size)  # through the 24.9 m/s switch
    te = np.array([ctl.update(ti, ui)[0] for ti, ui in zip(t, u, strict=True)])
    assert np.count_nonzero(np.diff(np.sign(te)) != 0) == 1
    assert np.all(np.abs(te) <= MAX + 1e-12)


def test_nan_or_stale_airspeed_holds_with_a_reason(gearing_rig) -> None:
    cfg, _, s = gearing_rig
    ctl = GearingController(s, cfg.chord, GearingSettings())
    assert ctl.update(0.0, 10.0) is not None
    assert ctl.update(0.1, math.nan) is None and "not a valid" in ctl.hold_reason
    assert ctl.stale(5.0) and "no airspeed" in ctl.hold_reason
    assert ctl.update(5.0, 10.0) is not None
