"""Adaptive gearing schedules from the model: against fixed gearings, the switch of r, limits,
least deflection."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rollwing_ros.aeroelastic import gearing as g

MAX = math.radians(5.0)


def test_max_roll_is_at_or_above_every_fixed_gearing_and_keeps_its_sign(gearing_rig) -> None:
    cfg, _, s = gearing_rig
    ad = g.max_roll_rate(s, MAX, MAX, cfg.chord)
    assert np.all(np.abs(ad.eta_te) <= MAX) and np.all(np.abs(ad.eta_le) <= MAX)
    for r in (-2.0, -1.0, 0.0, 1.0, 2.0, 3.0):
        fixed = g.fixed_gearing(s, r, MAX, MAX, cfg.chord)
        assert np.all(ad.roll_rate >= fixed.roll_rate - 1e-12), r
        assert np.all(np.abs(fixed.eta_le) <= MAX + 1e-15)
    assert np.all(ad.roll_rate > 0.0)


def test_r_switches_sign_where_the_te_sensitivity_does(gearing_rig) -> None:
    cfg, model, s = gearing_rig
    ad = g.max_roll_rate(s, MAX, MAX, cfg.chord)
    flips = np.nonzero(np.diff(np.sign(ad.gearing)))[0]
    assert flips.size == 1
    u_switch = g.switching_speeds(s)[0]
    step = s.airspeed[1] - s.airspeed[0]
    assert abs(s.airspeed[flips[0]] - u_switch) <= step
    # ... which is the reversal speed of r = 0 (the paper's note after Fig. 9).
    u_r0 = cfg.airspeed_at(model.reversal_lambda(1.0, 0.0))
    assert u_switch == pytest.approx(u_r0, abs=step)


def test_commanded_roll_rate_with_less_deflection_than_any_fixed_gearing(gearing_rig) -> None:
    cfg, _, s = gearing_rig
    target = 3.0
    ld = g.least_deflection(s, target, MAX, MAX, cfg.chord)
    total = np.abs(ld.eta_te) + np.abs(ld.eta_le)
    for r in (-2.0, -1.0, 0.0, 1.0, 2.0, 3.0):
        with np.errstate(divide="ignore", invalid="ignore"):
            te = target * cfg.chord / s.airspeed / (s.s_te + r * s.s_le)
        ok = np.isfinite(te) & (np.abs(te) <= MAX) & (np.abs(r * te) <= MAX) & ld.reachable
        assert np.all(total[ok] <= np.abs(te[ok]) * (1 + abs(r)) + 1e-12), r
    assert np.allclose(ld.roll_rate[ld.reachable], target)
    assert np.all(np.abs(ld.eta_te) <= MAX) and np.all(np.abs(ld.eta_le) <= MAX)


def test_bad_limits_raise(gearing_rig) -> None:
    cfg, _, s = gearing_rig
    with pytest.raises(ValueError, match="limits"):
        g.max_roll_rate(s, 0.0, MAX, cfg.chord)
