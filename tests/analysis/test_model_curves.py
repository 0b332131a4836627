"""The model a run is held against: the steady curves with the twin's friction."""

from __future__ import annotations

import numpy as np
import pytest

from rollwing_ros.aeroelastic.roll_curves import RigCurves
from rollwing_ros.analysis.model_curves import model_curves, rig_model


def test_friction_lowers_the_roll_rate_and_holds_the_wing_at_low_speed() -> None:
    u = np.array([6.0, 15.0, 20.0])
    res = {"recorded_result": {"eta_te": 0.0873, "gearing_ratio": 0.0, "spring_locked": False}}
    m = model_curves(res, u)
    free, sliding = m["no friction"], m["sliding friction"]
    assert np.all(np.abs(sliding) <= np.abs(free))
    cfg, model = rig_model()
    # without friction the curve is the steady model itself (Eq. 16, p = 0 moment balance)
    expected = RigCurves(cfg.with_(eta_te=0.0873), model).roll_rate(u, 0.0, 0.0, False)
    assert free == pytest.approx(expected)
    assert m["breakaway friction"][0] == 0.0  # 6 m/s is below the start speed
