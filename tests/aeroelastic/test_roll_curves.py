"""Dimensional steady answers of one rig (aeroelastic/roll_curves.py): start speed and the stick
rule, reversal and the friction band."""

from __future__ import annotations

import numpy as np
import pytest

from rollwing_ros.aeroelastic.roll_curves import RigCurves


def test_stick_rule_at_the_start_speed(rig) -> None:
    cfg, model = rig
    curves = RigCurves(cfg, model)
    u_d = curves.start_speed(0.0, cfg.friction_moment)
    for u, stuck in ((u_d * 0.999, True), (u_d * 1.001, False)):
        fr = cfg.friction_moment / cfg.dynamic_pressure_scale(u)
        s = model.solve(cfg.lam(u), cfg.eta_te, 0.0, fr)
        assert bool(s.stuck[0]) is stuck
        if stuck:
            assert s.p_bar[0] == 0.0
        else:
            assert s.p_bar[0] > 0.0


@pytest.mark.parametrize("r", [-1.0, 0.0, 1.0])
def test_moment_at_rest_vanishes_at_reversal_and_equals_friction_at_the_band_edges(
    rig, r: float
) -> None:
    """Without friction the wing reverses where its moment at rest changes sign; with friction
    M_d it stays still between the two speeds where |moment at rest| = M_d, about reversal."""
    cfg, model = rig
    curves = RigCurves(cfg, model)
    u_r = curves.reversal_speed(r)
    scale = abs(curves.rest_moment(10.0, r))
    assert abs(curves.rest_moment(u_r, r)) < 1e-12 * scale
    assert curves.rest_moment(0.9 * u_r, r) > 0.0 > curves.rest_moment(1.1 * u_r, r)
    lo, hi = curves.friction_band(r, cfg.friction_moment)
    assert lo < u_r < hi
    for u in (lo, hi):
        assert abs(curves.rest_moment(u, r)) == pytest.approx(cfg.friction_moment, rel=1e-9)


def test_roll_rate_is_zero_below_the_start_speed_and_positive_above(rig) -> None:
    cfg, model = rig
    curves = RigCurves(cfg, model)
    u_d = curves.start_speed(0.0, cfg.friction_moment)
    p = curves.roll_rate(np.array([0.9 * u_d, 1.1 * u_d]), 0.0, cfg.friction_moment, False)
    assert p[0] == 0.0 and p[1] > 0.0
