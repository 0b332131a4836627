"""The adaptive gearing controller: surface commands from the measured airspeed.

A schedule from the steady model (rollwing_ros.aeroelastic.gearing) is evaluated at the measured
airspeed, with two things a real controller needs:
  * hysteresis on switching: the trailing-edge sign (r flips where S_te changes sign) changes only
    once the airspeed is past a switching speed by more than ``hysteresis`` m/s, so noise on the
    airspeed near it cannot make the command chatter;
  * a rate limit on each surface (rad/s).
A NaN airspeed, or none for ``stale_timeout`` seconds, holds the last command and says why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rollwing_ros.aeroelastic.gearing import Sensitivities, switching_speeds


@dataclass(frozen=True)
class GearingSettings:
    """Mode ('max_roll' or 'least_deflection'), limits (rad), target (rad/s), dynamics."""

    mode: str = "max_roll"
    eta_te_max: float = math.radians(5.0)
    eta_le_max: float = math.radians(5.0)
    target_roll_rate: float = 3.0
    rate_limit: float = math.radians(20.0)
    hysteresis: float = 0.5
    stale_timeout: float = 1.0

    def __post_init__(self) -> None:
        if self.mode not in ("max_roll", "least_deflection"):
            raise ValueError(f"mode must be max_roll or least_deflection (got {self.mode!r})")
        for name in ("eta_te_max", "eta_le_max", "rate_limit", "stale_timeout"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"{name} must be positive and finite (got {v})")
        if not (math.isfinite(self.hysteresis) and self.hysteresis >= 0.0):
            raise ValueError(f"hysteresis must be >= 0 (got {self.hysteresis})")
        if not math.isfinite(self.target_roll_rate):
            raise ValueError("target_roll_rate must be finite")


class GearingController:
    """Turns airspeed samples into surface rotations."""

    def __init__(self, sens: Sensitivities, chord: float, settings: GearingSettings):
        self.s = sens
        self.chord = chord
        self.cfg = settings
        self.switches = switching_speeds(sens)
        self.eta_te = 0.0
        self.eta_le = 0.0
        self.branch: int | None = None
        self.t_last: float | None = None
        self.hold_reason = ""

    def _branch_of(self, u: float) -> int:
        return int(np.searchsorted(self.switches, u))

    def _te_sign(self, branch: int) -> float:
        """Sign of S_te on a branch (between two switching speeds)."""
        edges = np.concatenate([[self.s.airspeed[0]], self.switches, [self.s.airspeed[-1]]])
        mid = 0.5 * (edges[branch] + edges[branch + 1])
        return 1.0 if np.interp(mid, self.s.airspeed, self.s.s_te) >= 0.0 else -1.0

    def desired(self, u: float, branch: int) -> tuple[float, float]:
        """Rotations the schedule asks for at airspeed u on a branch."""
        c = self.cfg
        s_te = float(np.interp(u, self.s.airspeed, self.s.s_te))
        s_le = float(np.interp(u, self.s.airspeed, self.s.s_le))
        sg_te, sg_le = self._te_sign(branch), (1.0 if s_le >= 0.0 else -1.0)
        if c.mode == "max_roll":
            return sg_te * c.eta_te_max, sg_le * c.eta_le_max
        need = c.target_roll_rate * self.chord / max(u, 1e-6)
        a_te, a_le = abs(s_te), abs(s_le)
        if a_te >= a_le:
            x_te = min(abs(need) / a_te, c.eta_te_max) if a_te > 0 else 0.0
            x_le = (
                min(max((abs(need) - a_te * x_te) / a_le, 0.0), c.eta_le_max) if a_le > 0 else 0.0
            )
        else:
            x_le = min(abs(need) / a_le, c.eta_le_max)
            x_te = (
                min(max((abs(need) - a_le * x_le) / a_te, 0.0), c.eta_te_max) if a_te > 0 else 0.0
            )
        sn = 1.0 if need >= 0.0 else -1.0
        return sn * sg_te * x_te, sn * sg_le * x_le

    def update(self, t: float, airspeed: float) -> tuple[float, float] | None:
        """New command for an airspeed sample at time t (s); None while holding (see hold_reason)."""
        if not math.isfinite(airspeed) or airspeed < 0.0:
            self.hold_reason = (
                f"airspeed {airspeed} is not a valid measurement: holding the last command"
            )
            return None
        if self.t_last is not None and t - self.t_last > self.cfg.stale_timeout:
            self.hold_reason = (
                f"airspeed resumed after {t - self.t_last:.2f} s without measurements"
            )
        dt = 0.0 if self.t_last is None else max(t - self.t_last, 0.0)
        self.t_last = t
        raw = self._branch_of(airspeed)
        if self.branch is None:
            self.branch = raw
        elif raw != self.branch:
            edge = self.switches[min(raw, self.branch)]
            if abs(airspeed - edge) > self.cfg.hysteresis:
                self.branch = raw
        te, le = self.desired(airspeed, self.branch)
        step = self.cfg.rate_limit * dt if dt > 0.0 else math.inf
        self.eta_te += max(-step, min(step, te - self.eta_te))
        self.eta_le += max(-step, min(step, le - self.eta_le))
        return self.eta_te, self.eta_le

    def stale(self, t: float) -> bool:
        """True (with hold_reason set) when no airspeed came for stale_timeout seconds."""
        if self.t_last is None or t - self.t_last <= self.cfg.stale_timeout:
            return False
        self.hold_reason = f"no airspeed for {t - self.t_last:.2f} s: holding the last command"
        return True
