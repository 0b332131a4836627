"""The interlock on ROS 2 (rollwing_ros.rig.safety does the work; this only exposes it).

Services    /tunnel/estop   std_srvs/Trigger               emergency stop (latched)
            /tunnel/reset   std_srvs/Trigger               reset it (refused while the air moves)
            /tunnel/claim   rollwing_msgs/ClaimControl     claim or release the tunnel/surfaces
Publishes   /safety/status  rollwing_msgs/SafetyStatus     latched; on every change, 1 Hz

Every event of the interlock is logged; rejected commands are logged with their reason: each
reason once a second, at most LINES_PER_SECOND lines a second for each kind of command, the rest
summed up once a second (a burst of ten thousand bad commands must not flood the log); all are
counted.

It also keeps one twin to a domain: the status carries the publishing twin's pid and start time,
and a twin that finds an older one's status on its domain refuses to go on.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable

from rclpy.node import Node
from rollwing_msgs.msg import SafetyStatus
from rollwing_msgs.srv import ClaimControl
from std_srvs.srv import Trigger

from rollwing_ros.interfaces.stamps import to_time
from rollwing_ros.rig.safety import STATE_ESTOP, SURFACES, TUNNEL, Interlock
from rollwing_ros.ros.plumbing import qos

#: Lines of rejected commands logged in full per second, for each kind of command.
LINES_PER_SECOND = 10
#: Reasons remembered (for logging each once a second) before those older than a second go.
LOGGED_REASONS = 1000


class DuplicateTwin(RuntimeError):
    """Another twin already serves the tunnel on this domain."""


class SafetyServices:
    """Services, status and logging of ``interlock`` for ``node``."""

    def __init__(self, node: Node, interlock: Interlock, now: Callable[[], float]):
        self.node = node
        self.interlock = interlock
        self.now = now  # the twin's clock (s), for stamps
        self.started_ns = time.time_ns()
        self.pid = os.getpid()
        self.last_rejection = ""
        self.last_rejected: tuple[str, int] = ("", 0)
        self._suppressed: dict[str, int] = {}
        self._logged_at: dict[tuple[str, str], float] = {}
        self._window_start: dict[str, float] = {}
        self._lines: dict[str, int] = {}
        self._last_summary = time.monotonic()
        self._published: tuple[object, ...] | None = None
        self._next_status = 0.0
        self.pub_status = node.create_publisher(SafetyStatus, "safety/status", qos.LATCHED)
        self._others: list[SafetyStatus] = []
        self._sub_status = node.create_subscription(
            SafetyStatus, "safety/status", self._others.append, qos.LATCHED
        )
        node.create_service(Trigger, "tunnel/estop", self.on_estop)
        node.create_service(Trigger, "tunnel/reset", self.on_reset)
        node.create_service(ClaimControl, "tunnel/claim", self.on_claim)
        if interlock.config.command_timeout == 0.0:
            node.get_logger().warning(
                "safety.command_timeout is 0: the command watchdog is DISABLED; a controller "
                "that dies leaves the tunnel running"
            )

    # ------------------------------------------------------------ services
    def on_estop(self, _req: Trigger.Request, resp: Trigger.Response) -> Trigger.Response:
        self.interlock.emergency_stop("emergency stop service (tunnel/estop)")
        self.after_step()
        resp.success, resp.message = True, "emergency stop: fan runs down, surfaces neutral"
        return resp

    def on_reset(self, _req: Trigger.Request, resp: Trigger.Response) -> Trigger.Response:
        resp.success, resp.message = self.interlock.reset()
        if not resp.success:
            self.node.get_logger().warning(f"emergency stop not reset: {resp.message}")
        self.after_step()
        return resp

    def on_claim(
        self, req: ClaimControl.Request, resp: ClaimControl.Response
    ) -> ClaimControl.Response:
        interfaces = tuple(
            i for i, wanted in ((TUNNEL, req.tunnel), (SURFACES, req.surfaces)) if wanted
        )
        if not interfaces:
            resp.success, resp.message = False, "name the tunnel, the surfaces or both"
        elif req.release:
            resp.success, resp.message = self.interlock.release(req.controller, interfaces)
        else:
            resp.success, resp.message = self.interlock.claim(
                req.controller, interfaces, req.lease, int(req.first_sequence)
            )
        if not resp.success:
            self.node.get_logger().warning(f"claim by '{req.controller}' refused: {resp.message}")
        resp.tunnel_owner = self.interlock.owner(TUNNEL)
        resp.surfaces_owner = self.interlock.owner(SURFACES)
        resp.epoch = self.interlock.epoch
        self.after_step()
        return resp

    # ------------------------------------------------------------ rejections
    def rejected(self, kind: str, reason: str, controller: str = "", sequence: int = 0) -> None:
        """Log a rejection (throttled per kind) and keep its reason, and who sent the command,
        for the status."""
        self.last_rejection = f"{kind}: {reason}"
        self.last_rejected = (controller, sequence)
        now = time.monotonic()
        if now - self._window_start.get(kind, -1e9) >= 1.0:
            self._window_start[kind] = now
            self._lines[kind] = 0
        fresh = now - self._logged_at.get((kind, reason), -1e9) >= 1.0
        if fresh and len(self._logged_at) >= LOGGED_REASONS:
            # reasons carry values: keep those of the last second only (bounded memory)
            self._logged_at = {k: v for k, v in self._logged_at.items() if now - v < 1.0}
        if fresh and self._lines[kind] < LINES_PER_SECOND:
            self._logged_at[(kind, reason)] = now
            self._lines[kind] += 1
            self.node.get_logger().warning(f"rejected {kind} command: {reason}")
        else:
            self._suppressed[kind] = self._suppressed.get(kind, 0) + 1

    # ------------------------------------------------------------ after every chunk
    def after_step(self) -> None:
        """Log the interlock's events, sum up suppressed rejections, publish a changed status."""
        log = self.node.get_logger()
        for level, text in self.interlock.take_events():
            # one call site per severity: rclpy refuses to change a call site's severity
            if level == "error":
                log.error(text)
            elif level == "warning":
                log.warning(text)
            else:
                log.info(text)
        now = time.monotonic()
        if self._suppressed and now - self._last_summary >= 1.0:
            for kind, n in self._suppressed.items():
                log.warning(f"... and {n} more {kind} commands rejected in the last second")
            self._suppressed.clear()
            self._last_summary = now
        key = self._key()
        if key != self._published or now >= self._next_status:
            self._published = key
            self._next_status = now + 1.0
            self.pub_status.publish(self.status())

    def _key(self) -> tuple[object, ...]:
        """What, when it changes, is published at once (the counts go out once a second)."""
        return (self.interlock.version, self.last_rejection, self.last_rejected)

    def status(self) -> SafetyStatus:
        lock, a, cfg = self.interlock, self.interlock.accounts, self.interlock.config
        m = SafetyStatus()
        m.header.stamp = to_time(self.now())
        m.header.frame_id = "tunnel"
        m.state, m.reason = lock.state, lock.reason
        m.claim_epoch = lock.epoch
        m.tunnel_owner, m.surfaces_owner = lock.owner(TUNNEL), lock.owner(SURFACES)
        m.command_timeout = cfg.command_timeout
        m.hard_max_speed, m.max_speed = lock.hard_max_speed, lock.rig.twin.tunnel.max_speed
        m.hard_max_deflection = lock.hard_max_deflection
        m.max_deflection = lock.rig.twin.max_deflection
        m.trip_roll_rate, m.trip_twist = cfg.trip_roll_rate, cfg.trip_twist
        m.watchdog_events, m.emergency_stops, m.trips = (
            a.watchdog_events,
            a.emergency_stops,
            a.trips,
        )
        m.commands_applied, m.commands_rejected, m.commands_dropped = (
            a.applied,
            a.rejected,
            a.dropped,
        )
        m.last_rejection = self.last_rejection
        m.last_rejected_controller, m.last_rejected_sequence = self.last_rejected
        m.pid, m.started_ns = self.pid, self.started_ns
        return m

    @property
    def estopped(self) -> bool:
        return self.interlock.state == STATE_ESTOP

    # ------------------------------------------------------------ one twin to a domain
    def take_status(self) -> None:
        """Serve the status subscription by hand (the twin's loop spins its executor rarely)."""
        while True:
            got = self._sub_status.handle.take_message(SafetyStatus, False)
            if got is None:
                return
            self._others.append(got[0])

    def older_twin(self) -> SafetyStatus | None:
        """The status of a twin on this domain that started before this one, if any."""
        self.take_status()
        mine = (self.started_ns, self.pid)
        for m in self._others:
            theirs = (m.started_ns, m.pid)
            if theirs != mine and theirs < mine:
                return m
        self._others.clear()
        return None
