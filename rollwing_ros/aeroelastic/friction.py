"""Dry friction at rest (Eqs. 24, 25): the aerodynamic rolling moment of a wing held at p = 0, and
the friction calibrated from a start speed.

At the measured start speed U_d the wing is just about to roll: with p = 0 the aerodynamic rolling
moment equals the friction, M_d_bar = C2.Gamma^{t+1} + C1.Gamma^t, and M_d = M_d_bar rho U_d^2 c^3.
"""

from __future__ import annotations

import math

from rollwing_ros.aeroelastic.config import RigConfig
from rollwing_ros.aeroelastic.steady import SteadyAeroelastic


def rest_moment(
    model: SteadyAeroelastic,
    cfg: RigConfig,
    airspeed: float,
    eta_te: float,
    eta_le: float,
    spring_locked: bool,
) -> float:
    """The right wing's aerodynamic rolling moment at p = 0, N m, signed (paper frame: > 0 drives
    the right wing up): the steady M_d_bar of Eq. 24 at lambda(U) times rho U^2 c^3. Both wings
    together roll the rig with twice this."""
    s = model.solve(cfg.lam(airspeed), eta_te, eta_le, spring_locked=spring_locked)
    return float(s.moment_at_rest[0] * cfg.dynamic_pressure_scale(airspeed))


def calibrate_friction(
    model: SteadyAeroelastic, cfg: RigConfig, start_speed: float, gearing_ratio: float
) -> float:
    """M_d (N m) that makes ``start_speed`` the speed where rolling starts (Eqs. 24-25): the
    paper's calibration, |rest_moment| of the right wing at the start speed with
    eta_le = gearing_ratio eta_te (the twin's, rollwing_ros.rig.rig.calibrated_friction, takes
    both wings).

    Raises:
        ValueError: a start speed that is not positive and finite.
    """
    if not (math.isfinite(start_speed) and start_speed > 0.0):
        raise ValueError(f"start speed must be positive and finite (got {start_speed})")
    return abs(
        rest_moment(
            model, cfg, start_speed, cfg.eta_te, gearing_ratio * cfg.eta_te, cfg.spring_locked
        )
    )
