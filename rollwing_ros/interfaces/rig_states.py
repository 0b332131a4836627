"""What /tunnel/state and /wing/state carry of a rig state (rollwing_ros.rig.rig.RigState), in
their fields' order: the twin publishes these values (rollwing_ros.ros.nodes.sim_node), a shadow replay
records them as columns (rollwing_ros.shadow_replay.run), and bags are read for these fields
(rollwing_ros.bag.columns). Roll quantities in REP 103 (positive right wing down). It imports no
rig model (rollwing_ros.rig.signs), so that the bag tools start without the kernels."""

from __future__ import annotations

from typing import Any

from rollwing_ros.rig.signs import rep103_roll

#: rollwing_msgs/TunnelState after its header.
TUNNEL_FIELDS = ("airspeed", "airspeed_setpoint", "dynamic_pressure", "air_density")
#: rollwing_msgs/WingState after its header.
WING_FIELDS = (
    "roll_angle",
    "roll_rate",
    "roll_acceleration",
    "twist",
    "airspeed",
    "eta_te",
    "eta_le",
    "aero_roll_moment",
    "friction_moment",
    "twist_moment",
    "spring_locked",
    "regime",
)


def tunnel_values(s: Any, air_density: float) -> tuple[float, float, float, float]:
    """TUNNEL_FIELDS of rig state ``s``: airspeed, setpoint, q = rho U^2 / 2, rho."""
    return s.airspeed, s.airspeed_setpoint, 0.5 * air_density * s.airspeed**2, air_density


def wing_values(s: Any) -> tuple[Any, ...]:
    """WING_FIELDS of rig state ``s`` (the paper's roll sign turned to REP 103)."""
    rep = rep103_roll
    return (
        rep(s.roll_angle),
        rep(s.roll_rate),
        rep(s.roll_acceleration),
        s.twist,
        s.airspeed,
        s.eta_te,
        s.eta_le,
        rep(s.aero_roll_moment),
        rep(s.friction_moment),
        s.twist_moment,
        s.spring_locked,
        s.regime,
    )


__all__ = ["TUNNEL_FIELDS", "WING_FIELDS", "tunnel_values", "wing_values"]
