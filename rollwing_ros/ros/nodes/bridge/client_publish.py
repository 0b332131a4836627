"""Commands from Foxglove's Publish panel to the tunnel (Capability.ClientPublish, ``--allow-control``).

Only with ``--allow-control`` does the server offer clientPublish; without it the capability is
absent from serverInfo and the SDK refuses a client's advertise with an error status. Even then
a viewer commands only what an operator may: ``/tunnel/command`` (rollwing_msgs/TunnelCommand)
and ``/surfaces/command`` (SurfaceCommand); a channel on any other topic is refused with a
status message (the twin's own topics are not the viewer's to publish).

Each client is a controller of its own, ``foxglove:<client id>`` (the SDK tells no client name),
subject to the interlock like any controller (rollwing_ros.ros.nodes.safety_services,
rollwing_ros.ros.jobs.command_tool):

- its first command to an interface claims it (``/tunnel/claim``, ``first_sequence`` the number
  its next command gets); the bridge numbers the client's commands 1, 2, 3 ... over both
  topics and sets ``controller`` and ``sequence`` on each, whatever the client wrote there;
- a command holds only for the twin's lease (``safety.command_timeout``): the bridge sends no
  keep-alive, so a viewer that goes away leaves the watchdog to run the tunnel down;
- ``/safety/status`` is watched: an emergency stop, or another claim epoch, voids the claim, and
  the client's next command asks for a new one (refused during the stop: the client is told why;
  after the reset, a new claim, as ISO 13850 wants);
- a refused claim, and a command the twin rejects (the status names the controller and the
  sequence number), are sent to the clients as error status messages
  (id ``rollwing_bridge.control``), and logged;
- when the client unadvertises its last channel or disconnects, its claims are released.

The server calls the listener on its poll loop, which must not block: everything is handed to
the ROS thread (:class:`~.calls.RosCalls`); a command waits there while its claim is asked for
(and until its publisher has matched the twin, at most ``MATCH_WAIT`` s), in order.
"""

from __future__ import annotations

import time
from collections import deque
from concurrent.futures import Future
from dataclasses import dataclass, field
from typing import Any

import foxglove
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from rollwing_msgs.msg import SafetyStatus, SurfaceCommand, TunnelCommand
from rollwing_msgs.srv import ClaimControl

from rollwing_ros.ros.nodes.bridge.calls import RosCalls
from rollwing_ros.ros.plumbing import qos

STATUS_ID = "rollwing_bridge.control"
#: Topic -> (message class, interface claimed) of what a viewer may publish.
COMMANDS: dict[str, tuple[Any, str]] = {
    "/tunnel/command": (TunnelCommand, "tunnel"),
    "/surfaces/command": (SurfaceCommand, "surfaces"),
}
CLAIM_SERVICE = "/tunnel/claim"
#: Wall seconds a command waits for its new publisher to match the twin before it is sent anyway.
MATCH_WAIT = 5.0


def controller_name(client_id: int) -> str:
    return f"foxglove:{client_id}"


@dataclass
class Controller:
    """One client as a controller: its numbering, its claims, its queued commands."""

    name: str
    sequence: int = 0
    claims: dict[str, int] = field(default_factory=dict)  # interface -> epoch granted
    claiming: dict[str, Future[Any]] = field(default_factory=dict)
    queued: deque[tuple[str, Any, float]] = field(default_factory=deque)  # (topic, msg, since)
    channels: dict[int, str] = field(default_factory=dict)  # client channel id -> topic


class ClientPublish:
    """Viewers' commands onto ROS under their claims (module docstring). ROS thread only."""

    def __init__(self, node: Node, server: Any, calls: RosCalls) -> None:
        self.node = node
        self.server = server
        self.calls = calls
        self.log = node.get_logger()
        self.controllers: dict[int, Controller] = {}
        self.publishers: dict[str, Any] = {}
        self.status: SafetyStatus | None = None
        self._status_sub = node.create_subscription(
            SafetyStatus, "/safety/status", lambda _m: None, qos.LATCHED
        )
        self._reported: tuple[str, int] = ("", 0)
        calls.client(ClaimControl, CLAIM_SERVICE)  # made early: matched by the first claim

    def tell(self, text: str, level: Any = foxglove.StatusLevel.Error) -> None:
        """A status message to the clients, and the log."""
        self.log.warning(text)
        self.server.publish_status(text, level, STATUS_ID)

    # -- the listener's events, run on the ROS thread -----------------------------------------
    def advertised(
        self, client_id: int, channel_id: int, topic: str, encoding: str, schema_name: str
    ) -> None:
        if topic not in COMMANDS:
            self.tell(
                f"client {client_id} may not publish on {topic}: a viewer publishes only "
                f"{' and '.join(COMMANDS)}"
            )
            return
        want = f"rollwing_msgs/msg/{COMMANDS[topic][0].__name__}"
        if schema_name not in (want, want.replace("/msg/", "/")):
            self.tell(f"client {client_id}: {topic} carries {want}, not {schema_name!r}")
            return
        if encoding != "cdr":
            self.tell(f"client {client_id}: {topic} must be sent as cdr, not {encoding!r}")
            return
        c = self.controllers.setdefault(client_id, Controller(controller_name(client_id)))
        c.channels[channel_id] = topic
        if topic not in self.publishers:
            self.publishers[topic] = self.node.create_publisher(
                COMMANDS[topic][0], topic, qos.RELIABLE
            )
        self.log.info(f"client {client_id} ({c.name}) advertises {topic}")

    def unadvertised(self, client_id: int, channel_id: int) -> None:
        c = self.controllers.get(client_id)
        if c is None:
            return
        c.channels.pop(channel_id, None)
        if not c.channels:
            self.release(c)
            del self.controllers[client_id]

    def message(self, client_id: int, channel_id: int, data: bytes) -> None:
        c = self.controllers.get(client_id)
        topic = c.channels.get(channel_id) if c is not None else None
        if c is None or topic is None:
            self.tell(f"client {client_id}: channel {channel_id} is not a command channel")
            return
        try:
            msg = deserialize_message(data, COMMANDS[topic][0])
        except Exception:
            self.tell(f"{c.name}: a message on {topic} that does not decode (cdr) was dropped")
            return
        msg.controller = c.name
        c.queued.append((topic, msg, time.monotonic()))

    @property
    def busy(self) -> bool:
        """Commands wait (for a claim, or for their publisher to match)."""
        return any(c.queued for c in self.controllers.values())

    # -- each pass of the ROS loop ------------------------------------------------------------
    def pump(self) -> None:
        self._watch_status()
        for c in list(self.controllers.values()):
            self._send(c)

    def _watch_status(self) -> None:
        while True:
            got = self._status_sub.handle.take_message(SafetyStatus, False)
            if got is None:
                break
            self.status = got[0]
        m = self.status
        if m is None:
            return
        for c in self.controllers.values():
            void = [
                i
                for i, epoch in c.claims.items()
                if m.state == SafetyStatus.STATE_ESTOP or m.claim_epoch != epoch
            ]
            for i in void:
                del c.claims[i]
                self.tell(
                    f"{c.name}: the {i} claim ended ({m.reason or 'reset since'}); "
                    "the next command asks for a new one",
                    foxglove.StatusLevel.Warning,
                )
        rejected = (m.last_rejected_controller, int(m.last_rejected_sequence))
        if rejected != self._reported and rejected[0].startswith("foxglove:"):
            self._reported = rejected
            self.tell(
                f"the twin rejected command {rejected[1]} of {rejected[0]}: {m.last_rejection}"
            )

    def _send(self, c: Controller) -> None:
        while c.queued:
            topic, msg, since = c.queued[0]
            interface = COMMANDS[topic][1]
            if interface not in c.claims and not self._claimed(c, interface):
                return  # asking, or refused (the queue dropped)
            pub = self.publishers[topic]
            if pub.get_subscription_count() == 0 and time.monotonic() - since < MATCH_WAIT:
                return
            c.queued.popleft()
            c.sequence += 1
            msg.sequence = c.sequence
            pub.publish(msg)

    def _claimed(self, c: Controller, interface: str) -> bool:
        """Whether ``c`` holds ``interface`` now; asks for the claim if it does not."""
        future = c.claiming.get(interface)
        if future is None:
            request = ClaimControl.Request(
                controller=c.name,
                tunnel=interface == "tunnel",
                surfaces=interface == "surfaces",
                first_sequence=c.sequence + 1,
            )
            c.claiming[interface] = self.calls.call(ClaimControl, CLAIM_SERVICE, request)
            return False
        if not future.done():
            return False
        del c.claiming[interface]
        try:
            response = future.result()
        except Exception as err:
            response, why = None, str(err)
        else:
            why = response.message
        if response is not None and response.success:
            c.claims[interface] = int(response.epoch)
            self.log.info(f"{c.name} claimed the {interface} (epoch {response.epoch})")
            return True
        dropped = [q for q in c.queued if COMMANDS[q[0]][1] == interface]
        c.queued = deque(q for q in c.queued if COMMANDS[q[0]][1] != interface)
        self.tell(f"{c.name}: claim of the {interface} refused: {why}; {len(dropped)} dropped")
        return False

    def release(self, c: Controller) -> None:
        if c.claims:
            request = ClaimControl.Request(
                controller=c.name,
                tunnel="tunnel" in c.claims,
                surfaces="surfaces" in c.claims,
                release=True,
            )
            self.calls.call(ClaimControl, CLAIM_SERVICE, request)
            self.log.info(f"{c.name} is gone: its claims are released")
        c.claims.clear()

    def close(self) -> None:
        for c in self.controllers.values():
            self.release(c)
        self.node.destroy_subscription(self._status_sub)
        for pub in self.publishers.values():
            self.node.destroy_publisher(pub)
