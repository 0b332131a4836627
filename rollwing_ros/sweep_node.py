"""The sweep controller: ``python -m rollwing_ros.sweep_node --ros-args -p profile:=r0_flexible``.

Ramps the tunnel up and then down through the profile's speeds (rollwing_ros.sweep.profile), sets
the surfaces and the spring, judges from the R30A channel when each point is steady, and publishes

    /sweep/status  rollwing_msgs/SweepStatus  (reliable, at every R30A window check)
    /sweep/result  rollwing_msgs/SweepResult  (reliable, transient local: latched)

Its clock is the R30A stamps, so it runs unchanged in real time and in the twin's sim time. It
judges from R30A samples spaced at least 1/judge_rate apart in stamp time (default 200 Hz), taken
raw from the channel by a rollwing_ros.nodes.inbox.StampSampler: at the twin's sim-time rates
(over 10^4 samples per second of wall time) a callback per sample would take a core from the twin.
"""

from __future__ import annotations

import math
import sys
from collections import deque

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rollwing_msgs.msg import (
    R30AChannel,
    SurfaceCommand,
    SweepPoint,
    SweepResult,
    SweepStatus,
    TunnelCommand,
    TunnelState,
)
from std_srvs.srv import SetBool

from rollwing_ros.nodes import qos
from rollwing_ros.nodes.inbox import StampSampler
from rollwing_ros.nodes.runner import run_node
from rollwing_ros.sweep.analysis import SteadyPoint, is_steady, summarise
from rollwing_ros.sweep.profile import ProfileError, RampProfile, load_profile


def _t(msg: R30AChannel | TunnelState) -> float:
    return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec


class SweepNode(Node):
    """Runs one ramp profile against the twin (or the tunnel)."""

    def __init__(self) -> None:
        super().__init__("rollwing_sweep")
        self.declare_parameter("profile", "r0_flexible")
        self.declare_parameter("span", 0.1016)  # l, m: for p l / U in the points
        self.declare_parameter(
            "judge_rate",
            200.0,
            ParameterDescriptor(
                description="R30A samples judged per second of stamp time, Hz (1 to 100000)",
                dynamic_typing=True,
            ),
        )
        self.profile: RampProfile = load_profile(self.get_parameter("profile").value)
        self.span = float(self.get_parameter("span").value)
        judge_rate = self.get_parameter("judge_rate").value
        if not (
            isinstance(judge_rate, int | float)
            and not isinstance(judge_rate, bool)
            and 1.0 <= judge_rate <= 1e5
        ):
            raise ValueError(
                f"judge_rate {judge_rate!r}: must be a number of Hz within [1, 100000]"
            )
        self.points = self.profile.points()
        self.pub_tunnel = self.create_publisher(TunnelCommand, "tunnel/command", qos.RELIABLE)
        self.pub_surfaces = self.create_publisher(SurfaceCommand, "surfaces/command", qos.RELIABLE)
        self.pub_status = self.create_publisher(SweepStatus, "sweep/status", qos.RELIABLE)
        self.pub_result = self.create_publisher(SweepResult, "sweep/result", qos.LATCHED)
        self.r30a = StampSampler(self, R30AChannel, "r30a", judge_rate)
        self.create_timer(0.01, self.take_r30a, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.create_subscription(TunnelState, "tunnel/state", self.on_tunnel, qos.SENSOR)
        self.lock_client = self.create_client(SetBool, "sim/lock_spring")
        self.phase = "waiting for the rig"
        self.index = -1
        self.airspeed = math.nan
        self.t_arrived = math.nan
        self.t_point = math.nan
        self.window: deque[tuple[float, float]] = deque()
        self.results: list[SteadyPoint] = []
        self.last_rate = math.nan
        self.done = False
        self.setpoint_seen = math.nan
        self.t_sent = math.nan
        self.t_check = -math.inf
        self.get_logger().info(f"profile '{self.profile.name}': {len(self.points)} points")

    # -------------------------------------------------------------- inputs
    def on_tunnel(self, msg: TunnelState) -> None:
        self.airspeed = msg.airspeed
        self.setpoint_seen = msg.airspeed_setpoint

    def take_r30a(self) -> None:
        for msg in self.r30a.take():
            self.on_r30a(msg)

    def on_r30a(self, msg: R30AChannel) -> None:
        t = _t(msg)
        if self.index < 0:
            # Commands are volatile: start only once the rig listens to them.
            if self.pub_tunnel.get_subscription_count() and (
                self.pub_surfaces.get_subscription_count() or not self.profile.command_surfaces
            ):
                self.start()
                self.next_point(t)
            return
        if self.done:
            return
        branch, target = self.points[self.index]
        rule = self.profile.settle
        if math.isnan(self.t_arrived):
            if self.setpoint_seen != target and t > self.t_sent + 0.5:
                # The tunnel has not taken the setpoint (lost, or the rig restarted): send it again.
                self.pub_tunnel.publish(TunnelCommand(airspeed_setpoint=target))
                if self.profile.command_surfaces:
                    self.pub_surfaces.publish(
                        SurfaceCommand(eta_te=self.profile.eta_te, eta_le=self.profile.eta_le)
                    )
                self.t_sent = t
            if abs(self.airspeed - target) <= rule.speed_tolerance:
                self.t_arrived = t
                self.phase = "dwell"
            return
        if t < self.t_arrived + rule.dwell:
            return
        self.phase = "measuring"
        self.window.append((t, msg.roll_rate))
        while self.window and self.window[0][0] < t - rule.window:
            self.window.popleft()
        if t - self.window[0][0] < 0.95 * rule.window or t < self.t_check + 0.1:
            return
        self.t_check = t  # judge ten times a second of stamp time, not at every sample
        rates = [r for _, r in self.window]
        steady = is_steady([t for t, _ in self.window], rates, rule.tolerance, rule.horizon)
        self.last_rate = sum(rates) / len(rates)
        if steady or t > self.t_arrived + rule.max_wait:
            mean = self.last_rate
            std = math.sqrt(sum((r - mean) ** 2 for r in rates) / len(rates))
            self.results.append(
                SteadyPoint(
                    self.airspeed,
                    mean,
                    std,
                    branch,
                    abs(mean) < self.profile.stuck_threshold,
                    t,
                    steady,
                )
            )
            self.publish_status(t, steady)
            self.next_point(t)

    # -------------------------------------------------------------- sequence
    def start(self) -> None:
        p = self.profile
        if p.command_surfaces:
            self.pub_surfaces.publish(SurfaceCommand(eta_te=p.eta_te, eta_le=p.eta_le))
        if self.lock_client.service_is_ready():
            self.lock_client.call_async(SetBool.Request(data=p.spring_locked))
        else:
            self.get_logger().warning(
                "no /sim/lock_spring service: set the spring by hand "
                f"({'locked' if p.spring_locked else 'free'})"
            )

    def next_point(self, t: float) -> None:
        self.index += 1
        self.window.clear()
        self.t_arrived = math.nan
        if self.index >= len(self.points):
            self.finish(t)
            return
        branch, target = self.points[self.index]
        self.pub_tunnel.publish(TunnelCommand(airspeed_setpoint=target))
        self.t_sent = t
        self.phase = "rising" if branch == 0 else "falling"
        self.publish_status(t, False)

    def finish(self, t: float) -> None:
        self.done = True
        self.phase = "done"
        self.pub_tunnel.publish(TunnelCommand(airspeed_setpoint=0.0))
        s = summarise(self.results)
        r = SweepResult()
        r.header.stamp.sec, r.header.stamp.nanosec = int(t), int((t % 1.0) * 1e9)
        r.profile, r.eta_te, r.gearing_ratio = (
            self.profile.name,
            self.profile.eta_te,
            self.profile.gearing_ratio,
        )
        r.spring_locked = self.profile.spring_locked
        r.start_speed, r.stop_speed = s.start_speed, s.stop_speed
        r.friction_band_rising, r.friction_band_falling = list(s.band_rising), list(s.band_falling)
        r.reversal_speed_rising, r.reversal_speed_falling = s.reversal_rising, s.reversal_falling
        for p in self.results:
            sp = SweepPoint(
                airspeed=p.airspeed,
                roll_rate=p.roll_rate,
                roll_rate_std=p.roll_rate_std,
                roll_helix=p.roll_rate * self.span / p.airspeed if p.airspeed > 0 else 0.0,
                branch=p.branch,
                stuck=p.stuck,
            )
            sp.stamp.sec, sp.stamp.nanosec = int(p.stamp), int((p.stamp % 1.0) * 1e9)
            r.points.append(sp)
        self.pub_result.publish(r)
        self.publish_status(t, True)
        self.get_logger().info(
            f"sweep done: start {s.start_speed:.2f} m/s, stop {s.stop_speed:.2f} m/s, reversal "
            f"{s.reversal_rising:.2f} (rising) / {s.reversal_falling:.2f} (falling) m/s, friction band "
            f"rising {s.band_rising}, falling {s.band_falling}"
        )

    def publish_status(self, t: float, steady: bool) -> None:
        st = SweepStatus()
        st.header.stamp.sec, st.header.stamp.nanosec = int(t), int((t % 1.0) * 1e9)
        st.profile, st.phase = self.profile.name, self.phase
        st.point_index, st.point_count = max(self.index, 0), len(self.points)
        if 0 <= self.index < len(self.points):
            st.branch, st.airspeed_setpoint = self.points[self.index][0], self.points[self.index][1]
        st.airspeed = self.airspeed if math.isfinite(self.airspeed) else 0.0
        st.roll_rate = self.last_rate if math.isfinite(self.last_rate) else 0.0
        st.steady = steady
        self.pub_status.publish(st)


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    return run_node(SweepNode, "rollwing_sweep", argv, (ProfileError, ValueError))


if __name__ == "__main__":
    sys.exit(main())
