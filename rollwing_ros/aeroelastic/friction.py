"""Dry-friction calibration (Eqs. 24, 25).

At the measured start speed U_d the wing is just about to roll: with p = 0 the aerodynamic rolling
moment equals the friction, M_d_bar = C2.Gamma^{t+1} + C1.Gamma^t, and M_d = M_d_bar rho U_d^2 c^3.
"""

from __future__ import annotations

import math

from rollwing_ros.aeroelastic.config import RigConfig
from rollwing_ros.aeroelastic.steady import SteadyAeroelastic


def calibrate_friction(
    model: SteadyAeroelastic, cfg: RigConfig, start_speed: float, gearing_ratio: float
) -> float:
    """M_d (N m) that makes ``start_speed`` the speed where rolling starts (Eqs. 24-25).

    Raises:
        ValueError: a start speed that is not positive and finite.
    """
    if not (math.isfinite(start_speed) and start_speed > 0.0):
        raise ValueError(f"start speed must be positive and finite (got {start_speed})")
    s = model.solve(
        cfg.lam(start_speed),
        cfg.eta_te,
        gearing_ratio * cfg.eta_te,
        spring_locked=cfg.spring_locked,
    )
    return abs(float(s.moment_at_rest[0])) * cfg.dynamic_pressure_scale(start_speed)
