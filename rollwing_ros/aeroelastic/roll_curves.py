"""Dimensional steady answers of one rig: roll rate against U, start speed, reversal and the
friction band (the steady solution of Eq. 16 with the stick rule; Figs. 10-17)."""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from rollwing_ros.aeroelastic import friction
from rollwing_ros.aeroelastic.config import RigConfig
from rollwing_ros.aeroelastic.steady import SteadyAeroelastic


class RigCurves:
    """Dimensional steady answers of one rig at one lattice."""

    def __init__(self, cfg: RigConfig, model: SteadyAeroelastic | None = None):
        self.cfg = cfg
        self.model = model or SteadyAeroelastic(cfg.build_lattice(), cfg.elastic_axis)

    def friction_bar(self, airspeed: np.ndarray, moment: float) -> np.ndarray:
        return moment / (self.cfg.air_density * airspeed**2 * self.cfg.chord**3)

    def roll_rate(self, airspeed: np.ndarray, r: float, moment: float, locked: bool) -> np.ndarray:
        """Steady roll rate p (rad/s, paper sign) against U."""
        cfg = self.cfg
        lam = cfg.air_density * airspeed**2 * cfg.chord**3 / cfg.torsional_stiffness
        s = self.model.solve(
            lam,
            cfg.eta_te,
            r * cfg.eta_te,
            self.friction_bar(airspeed, moment),
            spring_locked=locked,
        )
        return s.p_bar * airspeed / cfg.chord

    def rest_moment(self, airspeed: float, r: float, locked: bool = False) -> float:
        """Aerodynamic rolling moment at p = 0 of the right wing, N m (Eq. 24 times rho U^2 c^3),
        at gearing ``r`` (eta_le = r eta_te): :func:`rollwing_ros.aeroelastic.friction.rest_moment`."""
        cfg = self.cfg
        return friction.rest_moment(self.model, cfg, airspeed, cfg.eta_te, r * cfg.eta_te, locked)

    def reversal_speed(self, r: float) -> float:
        lam = self.model.reversal_lambda(self.cfg.eta_te, r * self.cfg.eta_te)
        return self.cfg.airspeed_at(lam) if np.isfinite(lam) else float("inf")

    def start_speed(
        self, r: float, moment: float, locked: bool = False, u_max: float = 60.0
    ) -> float:
        """Lowest U at which the aerodynamic moment at rest overcomes the friction (stick rule)."""
        grid = np.linspace(0.5, u_max, 600)
        f = np.array([abs(self.rest_moment(u, r, locked)) - moment for u in grid])
        idx = np.nonzero(f > 0.0)[0]
        if idx.size == 0:
            return float("nan")
        i = idx[0]
        if i == 0:
            return float(grid[0])
        return float(
            brentq(lambda u: abs(self.rest_moment(u, r, locked)) - moment, grid[i - 1], grid[i])
        )

    def friction_band(self, r: float, moment: float) -> list[float]:
        """[low, high] m/s around reversal where friction holds the wing still."""
        u_r = self.reversal_speed(r)
        if not np.isfinite(u_r):
            return [float("nan"), float("nan")]

        def f(u: float) -> float:
            return abs(self.rest_moment(u, r)) - moment

        lo = u_r
        while f(lo) <= 0.0 and lo > 0.5:
            lo -= 0.25
        hi = u_r
        while f(hi) <= 0.0 and hi < 4 * u_r:
            hi += 0.25
        return [
            float(brentq(f, lo, lo + 0.25)) if lo < u_r else u_r,
            float(brentq(f, hi - 0.25, hi)) if hi > u_r else u_r,
        ]
