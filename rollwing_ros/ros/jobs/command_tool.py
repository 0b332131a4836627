"""Manual commands to the twin (or a tunnel with the same interface), as an operator gives them:
claim, command, keep the lease alive while holding, release. The library behind
``python -m rollwing_ros.command``.

A command holds at the tunnel only for its lease (the twin's ``safety.command_timeout``), so a
held command is sent again every ``KEEPALIVE`` s; when the tool stops (the hold time is over,
or Ctrl-C), it releases the claim and the watchdog runs the tunnel down and returns the surfaces
to neutral, as a dead-man control does.

While it holds it watches /safety/status: an emergency stop (or a trip) ends its claim, and it
stops sending at once and fails with the stop's reason (exit 1), so that nothing it sent is
waiting to restart the tunnel after the reset; a new command, given after the reset, is a new
claim (ISO 13850). It keeps only the newest status and states it receives (a long hold beside a
fast twin must not grow).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

from rollwing_msgs.msg import SafetyStatus, SurfaceCommand, TunnelCommand, TunnelState, WingState
from rollwing_msgs.srv import ClaimControl
from std_srvs.srv import Trigger

from rollwing_ros.rig.safety import STATE_NAMES
from rollwing_ros.ros.plumbing import qos
from rollwing_ros.ros.plumbing.domains import choose_domain
from rollwing_ros.ros.plumbing.graph import Graph

#: A held command is sent again this often (wall s); the twin's lease is 2 s by default.
KEEPALIVE = 0.5
#: The rig's state must show a command within this many wall s, or it was not taken.
TAKEN_WITHIN = 2.0


class CommandFailed(RuntimeError):
    """The twin refused, or did not answer; the message says why."""


@dataclass(frozen=True)
class Hold:
    """How long to hold a command: ``seconds`` (0: send once and release; inf: until Ctrl-C)."""

    seconds: float


def status_text(m: SafetyStatus) -> str:
    """One line of the safety status."""
    owners = f"tunnel owner '{m.tunnel_owner or '-'}', surfaces owner '{m.surfaces_owner or '-'}'"
    reason = f" ({m.reason})" if m.reason else ""
    return (
        f"safety: {STATE_NAMES[m.state]}{reason}; {owners}; top speed {m.max_speed:g} of "
        f"{m.hard_max_speed:g} m/s; applied {m.commands_applied}, rejected "
        f"{m.commands_rejected}, dropped {m.commands_dropped}"
        + (f"; last rejection: {m.last_rejection}" if m.last_rejection else "")
    )


class Latest:
    """The newest message of a topic (a subscription's callback): nothing older is kept."""

    def __init__(self) -> None:
        self.msg: Any = None

    def __call__(self, msg: Any) -> None:
        self.msg = msg


class Operator:
    """A named controller on the graph of ``domain_id``."""

    def __init__(self, name: str, domain_id: int | None = None, timeout: float = 10.0):
        self.name = name
        self.timeout = timeout
        if domain_id is None:
            domain_id = choose_domain(None, private=False).id  # (ROS_DOMAIN_ID, else 0)
        self.graph = Graph(domain_id)
        self._status, self._tunnel, self._wing = Latest(), Latest(), Latest()
        node = self.graph.node
        node.create_subscription(SafetyStatus, "/safety/status", self._status, qos.LATCHED)
        node.create_subscription(TunnelState, "/tunnel/state", self._tunnel, qos.SENSOR)
        node.create_subscription(WingState, "/wing/state", self._wing, qos.SENSOR)
        self.sequence = 0
        self.epoch: int | None = None  # the claim epoch of the claim held (None: none)

    @property
    def status(self) -> SafetyStatus | None:
        """The newest /safety/status (None: none yet)."""
        return self._status.msg

    def close(self) -> None:
        self.graph.close()

    def latest_status(self) -> SafetyStatus:
        if not self.graph.spin_until(lambda: self.status is not None, self.timeout):
            raise CommandFailed(
                f"no /safety/status: is the twin running on ROS domain {self.graph.domain_id}?"
            )
        assert self.status is not None
        return self.status

    def claim(self, tunnel: bool, surfaces: bool, release: bool = False) -> None:
        req = ClaimControl.Request(
            controller=self.name,
            tunnel=tunnel,
            surfaces=surfaces,
            release=release,
            first_sequence=0 if release else self.sequence + 1,
        )
        try:
            resp = self.graph.call(ClaimControl, "/tunnel/claim", req, self.timeout)
        except TimeoutError as err:
            raise CommandFailed(
                f"{err}: is the twin running on ROS domain {self.graph.domain_id}?"
            ) from err
        if resp is None or not resp.success:
            raise CommandFailed(f"claim refused: {resp.message if resp else 'no answer'}")
        self.epoch = None if release else int(resp.epoch)

    def check_claim(self) -> None:
        """Fail (stop sending) when the status shows an emergency stop, or another claim epoch
        than the claim's: a stop has voided the claim."""
        m = self.status
        if m is None or self.epoch is None:
            return
        if m.state == SafetyStatus.STATE_ESTOP or m.claim_epoch != self.epoch:
            self.epoch = None
            why = m.reason if m.state == SafetyStatus.STATE_ESTOP else "reset since"
            raise CommandFailed(
                f"emergency stop ({why}): the claim of '{self.name}' ended and nothing more is "
                "sent; after the reset, give a new command"
            )

    def trigger(self, service: str) -> str:
        try:
            resp = self.graph.call(Trigger, service, Trigger.Request(), self.timeout)
        except TimeoutError as err:
            raise CommandFailed(
                f"{err}: is the twin running on ROS domain {self.graph.domain_id}?"
            ) from err
        if resp is None or not resp.success:
            raise CommandFailed(resp.message if resp else f"no answer from {service}")
        return str(resp.message)

    def send(self, msg: TunnelCommand | SurfaceCommand) -> None:
        self.sequence += 1
        msg.controller, msg.sequence = self.name, self.sequence
        topic = "/tunnel/command" if isinstance(msg, TunnelCommand) else "/surfaces/command"
        self.graph.send(topic, msg, self.timeout)

    def command(self, msg: TunnelCommand | SurfaceCommand, hold: Hold) -> None:
        """Claim, send ``msg`` (again every KEEPALIVE s while holding), check that the rig took
        it, release."""
        tunnel = isinstance(msg, TunnelCommand)
        self.latest_status()
        self.claim(tunnel=tunnel, surfaces=not tunnel)
        try:
            t_end = time.monotonic() + hold.seconds
            self.send(msg)
            self._check_taken(msg)
            while time.monotonic() < t_end:
                self.graph.spin_for(min(KEEPALIVE, max(t_end - time.monotonic(), 0.0)))
                self.check_claim()
                if time.monotonic() < t_end:
                    self.send(msg)
        finally:
            if self.epoch is not None:  # (a stop ended it already)
                self.claim(tunnel=tunnel, surfaces=not tunnel, release=True)

    def _check_taken(self, msg: TunnelCommand | SurfaceCommand) -> None:
        """The rig's own state shows the command within TAKEN_WITHIN s, or the twin refused it
        (its status says why)."""
        if not self.graph.spin_until(lambda: self._shows(msg), TAKEN_WITHIN):
            reason = self.status.last_rejection if self.status is not None else ""
            raise CommandFailed(f"not taken by the rig: {reason or 'no reason given'}")

    def _shows(self, msg: TunnelCommand | SurfaceCommand) -> bool:
        """The latest tunnel or wing state holds what ``msg`` asked for."""
        if isinstance(msg, TunnelCommand):
            t = self._tunnel.msg
            return t is not None and bool(t.airspeed_setpoint == msg.airspeed_setpoint)
        w = self._wing.msg
        return w is not None and (w.eta_te, w.eta_le) == (msg.eta_te, msg.eta_le)


def hold_from(seconds: float | None, once: bool) -> Hold:
    """--hold S / --once, as a Hold (neither: until Ctrl-C)."""
    if once:
        return Hold(0.0)
    if seconds is None:
        return Hold(math.inf)
    if not (math.isfinite(seconds) and seconds >= 0.0):
        raise CommandFailed(f"--hold {seconds}: must be a number of seconds >= 0")
    return Hold(seconds)
