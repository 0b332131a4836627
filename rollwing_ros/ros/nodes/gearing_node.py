"""Adaptive gearing of the control surfaces: ``python -m rollwing_ros.gearing_node
[--ros-args -p mode:=max_roll -p eta_te_max:=0.0873 ...]``.

Claims the surfaces at the twin (/tunnel/claim), subscribes /tunnel/state (the measured airspeed),
publishes /surfaces/command (each renewing the command's lease) from the schedule
of rollwing_ros.aeroelastic.gearing through rollwing_ros.control.gearing_controller (hysteresis on
switching, rate limits, safe hold on a NaN or stale airspeed), and /gearing/schedule latched.
With ``wait_for_recorder:=NAME`` it sends no command until the node NAME (the recorder) is
matched on its topics (rollwing_ros.ros.plumbing.recorded), so the bag holds its first command.

It watches /safety/status: on an emergency stop (or a trip), or a claim epoch other than the one
its claim was granted in (a stop voided the claim), it stops sending and exits 1 with the reason:
the reset of a stop restarts nothing (ISO 13850), so the gearing is started again after it, as a
new claim. A status silent for ``twin_timeout`` s of wall time (it comes at least once a second)
means the twin is gone or hung: exit 1 too.
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any

import numpy as np
from rclpy.node import Node
from rollwing_msgs.msg import GearingSchedule, SafetyStatus, SurfaceCommand, TunnelState
from rollwing_msgs.srv import ClaimControl

from rollwing_ros.aeroelastic import gearing
from rollwing_ros.aeroelastic.config import ConfigError, load_config
from rollwing_ros.aeroelastic.steady import SteadyAeroelastic
from rollwing_ros.control.gearing_controller import GearingController, GearingSettings
from rollwing_ros.interfaces.stamps import header_seconds
from rollwing_ros.ros.plumbing import qos
from rollwing_ros.ros.plumbing.claim_watch import claim_voided, twin_silent
from rollwing_ros.ros.plumbing.node_cli import NodeCli
from rollwing_ros.ros.plumbing.node_params import NodeParam, declare
from rollwing_ros.ros.plumbing.recorded import recorder_matched
from rollwing_ros.ros.plumbing.runner import run_node

NODE_NAME = "rollwing_gearing"
#: Wall seconds of silence on /safety/status after which the twin is taken for gone (it sends the
#: status on every change and at least once a second).
TWIN_TIMEOUT = 5.0


class GearingStopped(RuntimeError):
    """The gearing cannot go on: an emergency stop, a voided claim, a silent twin."""


#: The gearing node's parameters (all read at start-up).
PARAMS: tuple[NodeParam, ...] = (
    NodeParam("mode", "max_roll", "max_roll or least_deflection"),
    NodeParam(
        "eta_te_max", math.radians(5.0), "trailing-edge deflection limit", 1e-4, 0.785, unit="rad"
    ),
    NodeParam(
        "eta_le_max", math.radians(5.0), "leading-edge deflection limit", 1e-4, 0.785, unit="rad"
    ),
    NodeParam(
        "target_roll_rate",
        3.0,
        "roll rate for least_deflection (paper sign)",
        -100.0,
        100.0,
        unit="rad/s",
    ),
    NodeParam("rate_limit", math.radians(20.0), "surface rate limit", 1e-4, 100.0, unit="rad/s"),
    NodeParam(
        "hysteresis",
        0.5,
        "airspeed hysteresis around a switching speed",
        0.0,
        10.0,
        unit="m/s",
    ),
    NodeParam(
        "stale_timeout",
        1.0,
        "hold the command when no airspeed came for this long (wall time)",
        0.01,
        60.0,
        unit="s",
    ),
    NodeParam("config", "experimental_rig", "rig configuration the schedule is computed for"),
    NodeParam("u_min", 3.0, "lowest airspeed of the schedule grid", 0.5, 200.0, unit="m/s"),
    NodeParam("u_max", 40.0, "highest airspeed of the schedule grid", 0.5, 200.0, unit="m/s"),
    NodeParam(
        "wait_for_recorder",
        "",
        "send no command until this node (the recorder) is matched on our topics (empty: no wait)",
    ),
    NodeParam(
        "twin_timeout",
        TWIN_TIMEOUT,
        "exit 1 when the twin's /safety/status (at least once a second) is silent this long",
        0.5,
        600.0,
        unit="s",
    ),
)

CLI = NodeCli(
    NODE_NAME,
    "rollwing_ros.gearing_node",
    "Adaptive gearing of the control surfaces (node rollwing_gearing): it computes the gearing "
    "schedule for the rig configuration, claims the surfaces at the twin, and from the "
    "measured airspeed on /tunnel/state publishes /surfaces/command (with hysteresis at the "
    "switching speeds, rate limits, and a hold on a NaN or stale airspeed) and the latched "
    "/gearing/schedule.",
    lambda: [("parameters", PARAMS)],
)


class GearingNode(Node):
    """Schedules eta_te and eta_le with the measured airspeed."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        v = declare(self, PARAMS)
        cfg = load_config(v["config"])
        model = SteadyAeroelastic(cfg.build_lattice(), cfg.elastic_axis)
        u = np.linspace(float(v["u_min"]), float(v["u_max"]), 371)
        sens = gearing.sensitivities(model, cfg, u)
        settings = GearingSettings(
            mode=str(v["mode"]),
            eta_te_max=float(v["eta_te_max"]),
            eta_le_max=float(v["eta_le_max"]),
            target_roll_rate=float(v["target_roll_rate"]),
            rate_limit=float(v["rate_limit"]),
            hysteresis=float(v["hysteresis"]),
            stale_timeout=float(v["stale_timeout"]),
        )
        self.ctl = GearingController(sens, cfg.chord, settings)
        self.pub = self.create_publisher(SurfaceCommand, "surfaces/command", qos.RELIABLE)
        self.pub_schedule = self.create_publisher(GearingSchedule, "gearing/schedule", qos.LATCHED)
        # (the status first: the executor serves a node's subscriptions in the order made, so
        # that a stop is seen before the states that came with it make more commands)
        self.create_subscription(SafetyStatus, "safety/status", self.on_safety, qos.LATCHED)
        self.create_subscription(TunnelState, "tunnel/state", self.on_tunnel, qos.SENSOR)
        self.create_timer(0.25, self.check_stale)
        self.claim_client = self.create_client(ClaimControl, "tunnel/claim")
        self.claimed = False
        self.epoch: int | None = None  # the claim epoch our claim was granted in
        self.twin_timeout = float(v["twin_timeout"])
        self.status_wall: float | None = None
        self.sequence = 0
        self.wall_last = time.monotonic()
        self.holding = False
        self.recorder = str(v["wait_for_recorder"])
        self.publish_schedule(sens, settings, cfg.chord)
        self.get_logger().info(
            f"gearing '{settings.mode}' within +-{math.degrees(settings.eta_te_max):.1f} / "
            f"+-{math.degrees(settings.eta_le_max):.1f} deg; r flips at "
            + ", ".join(f"{s:.2f}" for s in self.ctl.switches)
            + " m/s"
        )

    def publish_schedule(
        self, sens: gearing.Sensitivities, st: GearingSettings, chord: float
    ) -> None:
        if st.mode == "max_roll":
            sch = gearing.max_roll_rate(sens, st.eta_te_max, st.eta_le_max, chord)
        else:
            sch = gearing.least_deflection(
                sens, st.target_roll_rate, st.eta_te_max, st.eta_le_max, chord
            )
        m = GearingSchedule(
            mode=st.mode,
            eta_te_max=st.eta_te_max,
            eta_le_max=st.eta_le_max,
            target_roll_rate=st.target_roll_rate,
            hysteresis=st.hysteresis,
        )
        m.header.stamp = self.get_clock().now().to_msg()
        m.switching_speeds = [float(x) for x in self.ctl.switches]
        m.airspeed, m.eta_te, m.eta_le = (
            sch.airspeed.tolist(),
            sch.eta_te.tolist(),
            sch.eta_le.tolist(),
        )
        m.roll_rate = sch.roll_rate.tolist()
        self.pub_schedule.publish(m)

    def on_tunnel(self, msg: TunnelState) -> None:
        self.wall_last = time.monotonic()
        if self.recorder:
            if not recorder_matched(self, (self.pub, self.pub_schedule), self.recorder):
                return  # wait_for_recorder: no command before the bag can hold it
            self.recorder = ""  # matched: no more graph queries
        t = header_seconds(msg)
        cmd = self.ctl.update(t, msg.airspeed)
        if cmd is None:
            if not self.holding:
                self.get_logger().warning(self.ctl.hold_reason)
            self.holding = True
            return
        if self.holding:
            self.get_logger().info("airspeed valid again: gearing resumed")
        self.holding = False
        self.sequence += 1
        c = SurfaceCommand(
            eta_te=cmd[0], eta_le=cmd[1], controller=self.get_name(), sequence=self.sequence
        )
        c.header.stamp = msg.header.stamp
        self.pub.publish(c)

    def claim_surfaces(self) -> None:
        """Claim the surfaces once the twin's claim service is there (each command renews it)."""
        if self.claimed or not self.claim_client.service_is_ready():
            return
        self.claimed = True
        req = ClaimControl.Request(
            controller=self.get_name(),
            surfaces=True,
            lease=5.0,
            first_sequence=self.sequence + 1,
        )
        self.claim_client.call_async(req).add_done_callback(self._claimed)

    def _claimed(self, future: Any) -> None:
        resp = future.result()
        if resp is not None and not resp.success:
            self.get_logger().error(f"claim of the surfaces refused: {resp.message}")
        elif resp is not None:
            self.epoch = int(resp.epoch)

    def on_safety(self, msg: SafetyStatus) -> None:
        """An emergency stop, or a status of another claim epoch than our claim's, stops the
        gearing (raised out of the executor: exit 1 with the reason)."""
        self.status_wall = time.monotonic()
        voided = claim_voided(msg, self.epoch)
        if voided:
            self.stop(voided)

    def stop(self, reason: str) -> None:
        """Send nothing more: say why and leave (exit 1)."""
        self.get_logger().error(
            f"gearing stopped, no command sent any more: {reason} "
            f"(sent {self.sequence} commands, the last #{self.sequence})"
        )
        raise GearingStopped(reason)

    def check_stale(self) -> None:
        if self.status_wall is not None:
            silent = twin_silent(time.monotonic() - self.status_wall, self.twin_timeout)
            if silent:
                self.stop(silent)
        self.claim_surfaces()
        gap = time.monotonic() - self.wall_last
        if gap > self.ctl.cfg.stale_timeout and not self.holding:
            self.holding = True
            self.get_logger().warning(f"no airspeed for {gap:.2f} s: holding the last command")


def main(argv: list[str] | None = None) -> int:
    """Entry point (``argv`` as sys.argv: ``-h``/``--dump-params FILE`` before ``--ros-args``)."""
    return run_node(
        GearingNode, NODE_NAME, argv, (ConfigError, ValueError), (GearingStopped,), cli=CLI
    )


if __name__ == "__main__":
    sys.exit(main())
