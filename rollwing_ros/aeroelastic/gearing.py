"""Adaptive leading/trailing-edge gearing from the steady aeroelastic model (abstract, Fig. 9 and
the note after it: the sign of r should be reversed near lambda_R at r = 0).

Without friction the steady roll rate is linear in the surface rotations,

    p = (U/c) [S_te(U) eta_te + S_le(U) eta_le],

with the sensitivities S (p c/U per radian) of the flexible wing from Eqs. 13, 15 (steady). Three
schedules follow in closed form:
  * maximum roll rate within |eta_te| <= E_te, |eta_le| <= E_le: each surface at its limit with the
    sign of its sensitivity (a linear objective on a box is maximised at a corner). Any fixed gearing
    r with the same limits is a point of the box, so it can never do better;
  * a commanded roll rate with the least total deflection |eta_te| + |eta_le|: a linear programme
    whose optimum uses the surface with the larger |S| first, up to its limit, then the other;
  * constant roll authority: the least-deflection schedule for one target over a speed range,
    reporting the speeds where even the maximum roll rate falls short.
Roll rates here are in the paper's sign (p > 0 raises the right wing).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rollwing_ros.aeroelastic.config import RigConfig
from rollwing_ros.aeroelastic.steady import SteadyAeroelastic

FloatArray = NDArray[np.floating[Any]]


@dataclass(frozen=True)
class Sensitivities:
    """S_te and S_le (p c/U per radian of rotation) over airspeeds U (m/s), flexible, no friction."""

    airspeed: FloatArray
    s_te: FloatArray
    s_le: FloatArray

    def roll_rate(
        self, eta_te: FloatArray | float, eta_le: FloatArray | float, chord: float
    ) -> FloatArray:
        """p (rad/s) for rotations (arrays over U, or constants)."""
        return self.airspeed / chord * (self.s_te * eta_te + self.s_le * eta_le)


def sensitivities(model: SteadyAeroelastic, cfg: RigConfig, airspeed: FloatArray) -> Sensitivities:
    """Steady sensitivities of the flexible wing (linear superposition of unit rotations)."""
    u = np.asarray(airspeed, float)
    lam = cfg.air_density * u**2 * cfg.chord**3 / cfg.torsional_stiffness
    s_te = model.solve(lam, 1.0, 0.0).p_bar
    s_le = model.solve(lam, 0.0, 1.0).p_bar
    return Sensitivities(u, s_te, s_le)


@dataclass(frozen=True)
class Schedule:
    """Surface rotations (rad) over airspeed, with the roll rate the model predicts (rad/s)."""

    airspeed: FloatArray
    eta_te: FloatArray
    eta_le: FloatArray
    roll_rate: FloatArray
    reachable: NDArray[np.bool_]

    @property
    def gearing(self) -> FloatArray:
        """r = eta_le / eta_te (inf where eta_te = 0)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.eta_te != 0.0, self.eta_le / self.eta_te, np.inf)


def _limits(max_te: float, max_le: float) -> None:
    if not (np.isfinite(max_te) and np.isfinite(max_le) and max_te > 0.0 and max_le > 0.0):
        raise ValueError(f"deflection limits must be positive and finite (got {max_te}, {max_le})")


def max_roll_rate(s: Sensitivities, max_te: float, max_le: float, chord: float) -> Schedule:
    """Each surface at its limit with the sign of its sensitivity: the largest positive p."""
    _limits(max_te, max_le)
    te = np.where(s.s_te >= 0.0, max_te, -max_te)
    le = np.where(s.s_le >= 0.0, max_le, -max_le)
    p = s.roll_rate(te, le, chord)
    return Schedule(s.airspeed, te, le, p, np.ones_like(p, dtype=bool))


def least_deflection(
    s: Sensitivities, target: float, max_te: float, max_le: float, chord: float
) -> Schedule:
    """The commanded roll rate ``target`` (rad/s) with the least |eta_te| + |eta_le|.

    Needed: S_te eta_te + S_le eta_le = target c/U. The surface with the larger |S| gives the most
    roll per radian, so it goes first (up to its limit) and the other makes up the rest. Where
    even both at their limits fall short, the schedule is the maximum roll rate and not reachable.
    """
    _limits(max_te, max_le)
    need = target * chord / s.airspeed
    te = np.zeros_like(need)
    le = np.zeros_like(need)
    a_te, a_le = np.abs(s.s_te), np.abs(s.s_le)
    te_first = a_te >= a_le
    for first_te in (True, False):
        sel = te_first == first_te
        a1, a2 = (a_te, a_le) if first_te else (a_le, a_te)
        m1, m2 = (max_te, max_le) if first_te else (max_le, max_te)
        with np.errstate(divide="ignore", invalid="ignore"):
            x1 = np.minimum(np.abs(need) / a1, m1)
            x2 = np.minimum(np.where(a2 > 0, (np.abs(need) - a1 * x1) / a2, 0.0), m2)
        x2 = np.maximum(x2, 0.0)
        if first_te:
            te[sel], le[sel] = x1[sel], x2[sel]
        else:
            le[sel], te[sel] = x1[sel], x2[sel]
    te *= np.sign(need) * np.where(s.s_te >= 0.0, 1.0, -1.0)
    le *= np.sign(need) * np.where(s.s_le >= 0.0, 1.0, -1.0)
    p = s.roll_rate(te, le, chord)
    reachable = np.abs(p - target) <= 1e-9 * max(abs(target), 1.0)
    return Schedule(s.airspeed, te, le, p, reachable)


def fixed_gearing(
    s: Sensitivities, r: float, max_te: float, max_le: float, chord: float
) -> Schedule:
    """A fixed r = eta_le/eta_te with eta_te > 0 as large as both limits allow (the paper's setup)."""
    _limits(max_te, max_le)
    te_mag = min(max_te, max_le / abs(r)) if r != 0.0 else max_te
    te = np.full_like(s.airspeed, te_mag)
    le = r * te
    p = s.roll_rate(te, le, chord)
    return Schedule(s.airspeed, te, le, p, np.ones_like(p, dtype=bool))


def switching_speeds(s: Sensitivities) -> FloatArray:
    """Speeds where S_te changes sign (linear interpolation on the grid): where r must flip."""
    i = np.nonzero(np.diff(np.sign(s.s_te)) != 0)[0]
    u, f = s.airspeed, s.s_te
    return u[i] - f[i] * (u[i + 1] - u[i]) / (f[i + 1] - f[i])
