"""Dry friction at rest (aeroelastic/friction.py, Eqs. 24-25): the moment at rest and the
calibration from a start speed."""

from __future__ import annotations

import pytest

from rollwing_ros.aeroelastic.friction import calibrate_friction, rest_moment
from rollwing_ros.aeroelastic.roll_curves import RigCurves


def test_friction_calibration_round_trip(rig) -> None:
    cfg, model = rig
    m_d = calibrate_friction(model, cfg, 10.3, 0.0)
    assert RigCurves(cfg, model).start_speed(0.0, m_d) == pytest.approx(10.3, rel=1e-6)
    with pytest.raises(ValueError, match="start speed"):
        calibrate_friction(model, cfg, float("nan"), 0.0)


def test_rest_moment_is_eq24_times_rho_u2_c3(rig) -> None:
    """The signed moment at rest of the right wing is the steady solution's moment_at_rest times
    rho U^2 c^3; the calibration is its magnitude with eta_le = r eta_te; RigCurves uses it."""
    cfg, model = rig
    u, r = 12.0, -1.0
    m = rest_moment(model, cfg, u, cfg.eta_te, r * cfg.eta_te, False)
    s = model.solve(cfg.lam(u), cfg.eta_te, r * cfg.eta_te)
    assert m == pytest.approx(
        s.moment_at_rest[0] * cfg.air_density * u**2 * cfg.chord**3, rel=1e-14
    )
    assert calibrate_friction(model, cfg, u, r) == abs(m)
    assert RigCurves(cfg, model).rest_moment(u, r) == m


def test_rigid_wing_moment_at_rest_grows_as_u_squared(rig) -> None:
    """With the spring locked the coefficient does not depend on lambda: M = C rho U^2 c^3."""
    cfg, model = rig
    m10 = rest_moment(model, cfg, 10.0, cfg.eta_te, 0.0, True)
    m20 = rest_moment(model, cfg, 20.0, cfg.eta_te, 0.0, True)
    assert m10 > 0.0 and m20 == pytest.approx(4.0 * m10, rel=1e-12)
    # The flexible wing at r = 0 loses to its twist (below the rigid value, reversal ahead).
    assert 0.0 < rest_moment(model, cfg, 20.0, cfg.eta_te, 0.0, False) < m20
