"""The tunnel's airspeed law, compiled (its parameters: rollwing_ros.rig.tunnel.TunnelModel)."""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def tunnel_advance(u, u_set, dt, tau, rate, u_max):  # type: ignore[no-untyped-def]
    """Airspeed after ``dt``: the first-order lag of time constant ``tau`` towards ``u_set``, exact
    over dt (none for tau = 0), its step limited to +-rate dt, clipped to [0, u_max]."""
    target = u_set + (u - u_set) * math.exp(-dt / tau) if tau > 0.0 else u_set
    step = min(rate * dt, max(-rate * dt, target - u))
    return min(max(u + step, 0.0), u_max)
