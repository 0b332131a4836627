"""Tunnel airspeed dynamics: a first-order lag with a rate limit (a real tunnel cannot jump)."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class TunnelModel:
    """dU/dt = clip((U_set - U)/time_constant, -max_rate, max_rate), 0 <= U <= max_speed.

    Attributes:
        time_constant: s (0: no lag, only the rate limit).
        max_rate: m/s^2.
        max_speed: the tunnel's top speed, m/s.
    """

    time_constant: float = 1.5
    max_rate: float = 1.0
    max_speed: float = 40.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.time_constant) and self.time_constant >= 0.0):
            raise ValueError(f"tunnel time constant must be >= 0 (got {self.time_constant})")
        if not (math.isfinite(self.max_rate) and self.max_rate > 0.0):
            raise ValueError(f"tunnel max rate must be > 0 (got {self.max_rate})")
        if not (math.isfinite(self.max_speed) and self.max_speed > 0.0):
            raise ValueError(f"tunnel max speed must be > 0 (got {self.max_speed})")

    def advance(self, speed: float, setpoint: float, dt: float) -> float:
        """Airspeed after dt seconds (exact for the lag within the rate limit, per step)."""
        if self.time_constant > 0.0:
            target = setpoint + (speed - setpoint) * math.exp(-dt / self.time_constant)
        else:
            target = setpoint
        step = max(-self.max_rate * dt, min(self.max_rate * dt, target - speed))
        return min(max(speed + step, 0.0), self.max_speed)
