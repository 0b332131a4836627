"""Tunnel airspeed dynamics: a first-order lag with a rate limit (a real tunnel cannot jump).

rollwing_ros.rig.tunnel_law.tunnel_advance is the law, compiled; the rig's time loop
(rollwing_ros.rig.loop) runs it every step with a :class:`TunnelModel`'s parameters, and
:meth:`TunnelModel.advance` runs the same function. This module holds the parameters only, so that
what reads a rig's configuration (the sweep's plan checks) does not load the compiler.
"""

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
        """Airspeed after dt seconds (exact for the lag within the rate limit, per step): the
        rig's law, tunnel_law.tunnel_advance, with float64 arguments as the rig passes them."""
        from rollwing_ros.rig.tunnel_law import tunnel_advance

        return float(
            tunnel_advance(
                float(speed),
                float(setpoint),
                float(dt),
                float(self.time_constant),
                float(self.max_rate),
                float(self.max_speed),
            )
        )
