"""Commands from Foxglove's Publish panel to the tunnel (Capability.ClientPublish, ``--allow-control``).

Only with ``--allow-control`` does the server offer clientPublish; without it the capability is
absent from serverInfo and the SDK refuses a client's advertise with an error status. Even then
a viewer commands only what an operator may: ``/tunnel/command`` (rollwing_msgs/TunnelCommand)
and ``/surfaces/command`` (SurfaceCommand), or those of a twin in a namespace
(``/twin_a/tunnel/command``, claimed on ``/twin_a/tunnel/claim``, watched on
``/twin_a/safety/status``); a channel on any other topic is refused with a status message (the
twin's own topics are not the viewer's to publish).

Each client is a controller of its own, ``foxglove:<client id>`` (the SDK tells no client name),
subject to the interlock like any controller (rollwing_ros.ros.nodes.safety_services,
rollwing_ros.ros.jobs.command_tool):

- its first command to an interface claims it (``/tunnel/claim``, of the twin's namespace, ``first_sequence`` the number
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
#: Topic (under the twin's namespace) -> (message class, interface claimed) of what a viewer may
#: publish: ``/tunnel/command``, or ``/twin_a/tunnel/command`` for a twin in namespace twin_a.
COMMANDS: dict[str, tuple[Any, str]] = {
    "/tunnel/command": (TunnelCommand, "tunnel"),
    "/surfaces/command": (SurfaceCommand, "surfaces"),
}
#: Wall seconds a command waits for its new publisher to match the twin before it is sent anyway.
MATCH_WAIT = 5.0


def command_topic(topic: str) -> tuple[str, Any, str] | None:
    """(namespace, message class, interface) of a command topic a viewer may publish, or None."""
    for suffix, (cls, interface) in COMMANDS.items():
        if topic.endswith(suffix):
            ns = topic[: -len(suffix)]
            if ns == "" or (ns.startswith("/") and not ns.endswith("/")):
                return ns, cls, interface
    return None


def is_command_topic(topic: str) -> bool:
    return command_topic(topic) is not None


def of(ns: str) -> str:
    """`` of /twin_a`` for a twin in a namespace, nothing for the usual one."""
    return f" of {ns}" if ns else ""


def controller_name(client_id: int) -> str:
    return f"foxglove:{client_id}"


@dataclass
class Controller:
    """One client as a controller of one twin (namespace): numbering, claims, queued commands."""

    name: str
    ns: str
    sequence: int = 0
    claims: dict[str, int] = field(default_factory=dict)  # interface -> epoch granted
    claiming: dict[str, Future[Any]] = field(default_factory=dict)
    queued: deque[tuple[str, Any, float]] = field(default_factory=deque)  # (topic, msg, since)
    channels: set[int] = field(default_factory=set)  # its client channels to this twin


@dataclass
class Twin:
    """The interlock of one namespace as the bridge watches it: its /safety/status."""

    sub: Any
    status: SafetyStatus | None = None
    reported: tuple[str, int] = ("", 0)


class ClientPublish:
    """Viewers' commands onto ROS under their claims (module docstring). ROS thread only."""

    def __init__(self, node: Node, server: Any, calls: RosCalls) -> None:
        self.node = node
        self.server = server
        self.calls = calls
        self.log = node.get_logger()
        self.controllers: dict[tuple[int, str], Controller] = {}  # (client id, namespace)
        self.channels: dict[tuple[int, int], tuple[str, str]] = {}  # -> (namespace, topic)
        self.publishers: dict[str, Any] = {}
        self.twins: dict[str, Twin] = {}
        self.twin("")  # the usual graph's (subscribed early: latched, it is there at once)

    def twin(self, ns: str) -> Twin:
        """The watched interlock of namespace ``ns`` (subscribed, its claim client made)."""
        twin = self.twins.get(ns)
        if twin is None:
            sub = self.node.create_subscription(
                SafetyStatus, f"{ns}/safety/status", lambda _m: None, qos.LATCHED
            )
            twin = self.twins[ns] = Twin(sub)
            self.calls.client(ClaimControl, f"{ns}/tunnel/claim")  # matched by the first claim
        return twin

    def tell(self, text: str, level: Any = foxglove.StatusLevel.Error) -> None:
        """A status message to the clients, and the log."""
        self.log.warning(text)
        self.server.publish_status(text, level, STATUS_ID)

    # -- the listener's events, run on the ROS thread -----------------------------------------
    def advertised(
        self, client_id: int, channel_id: int, topic: str, encoding: str, schema_name: str
    ) -> None:
        kind = command_topic(topic)
        if kind is None:
            self.tell(
                f"client {client_id} may not publish on {topic}: a viewer publishes only "
                f"{' and '.join(COMMANDS)} (of a twin, in its namespace)"
            )
            return
        ns, cls, _ = kind
        want = f"rollwing_msgs/msg/{cls.__name__}"
        if schema_name not in (want, want.replace("/msg/", "/")):
            self.tell(f"client {client_id}: {topic} carries {want}, not {schema_name!r}")
            return
        if encoding != "cdr":
            self.tell(f"client {client_id}: {topic} must be sent as cdr, not {encoding!r}")
            return
        self.twin(ns)
        c = self.controllers.setdefault((client_id, ns), Controller(controller_name(client_id), ns))
        c.channels.add(channel_id)
        self.channels[(client_id, channel_id)] = (ns, topic)
        if topic not in self.publishers:
            self.publishers[topic] = self.node.create_publisher(cls, topic, qos.RELIABLE)
        self.log.info(f"client {client_id} ({c.name}) advertises {topic}")

    def unadvertised(self, client_id: int, channel_id: int) -> None:
        ns, _ = self.channels.pop((client_id, channel_id), (None, ""))
        c = self.controllers.get((client_id, ns)) if ns is not None else None
        if c is None:
            return
        c.channels.discard(channel_id)
        if not c.channels:
            self.release(c)
            del self.controllers[(client_id, c.ns)]

    def message(self, client_id: int, channel_id: int, data: bytes) -> None:
        ns, topic = self.channels.get((client_id, channel_id), (None, ""))
        c = self.controllers.get((client_id, ns)) if ns is not None else None
        if c is None:
            self.tell(f"client {client_id}: channel {channel_id} is not a command channel")
            return
        cls = COMMANDS[topic[len(c.ns) :]][0]
        try:
            msg = deserialize_message(data, cls)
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
        for ns, twin in self.twins.items():
            self._watch_status(ns, twin)
        for c in list(self.controllers.values()):
            self._send(c)

    def _watch_status(self, ns: str, twin: Twin) -> None:
        while True:
            got = twin.sub.handle.take_message(SafetyStatus, False)
            if got is None:
                break
            twin.status = got[0]
        m = twin.status
        if m is None:
            return
        for c in self.controllers.values():
            if c.ns != ns:
                continue
            void = [
                i
                for i, epoch in c.claims.items()
                if m.state == SafetyStatus.STATE_ESTOP or m.claim_epoch != epoch
            ]
            for i in void:
                del c.claims[i]
                self.tell(
                    f"{c.name}: the {i} claim{of(ns)} ended ({m.reason or 'reset since'}); "
                    "the next command asks for a new one",
                    foxglove.StatusLevel.Warning,
                )
        rejected = (m.last_rejected_controller, int(m.last_rejected_sequence))
        if rejected != twin.reported and rejected[0].startswith("foxglove:"):
            twin.reported = rejected
            self.tell(
                f"the twin{of(ns)} rejected command {rejected[1]} of "
                f"{rejected[0]}: {m.last_rejection}"
            )

    def _send(self, c: Controller) -> None:
        while c.queued:
            topic, msg, since = c.queued[0]
            interface = COMMANDS[topic[len(c.ns) :]][1]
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
            c.claiming[interface] = self.calls.call(ClaimControl, f"{c.ns}/tunnel/claim", request)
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
            self.log.info(f"{c.name} claimed the {interface}{of(c.ns)} (epoch {response.epoch})")
            return True
        kept: deque[tuple[str, Any, float]] = deque()
        for q in c.queued:
            if COMMANDS[q[0][len(c.ns) :]][1] != interface:
                kept.append(q)
        dropped, c.queued = len(c.queued) - len(kept), kept
        self.tell(f"{c.name}: claim of the {interface}{of(c.ns)} refused: {why}; {dropped} dropped")
        return False

    def release(self, c: Controller) -> None:
        if c.claims:
            request = ClaimControl.Request(
                controller=c.name,
                tunnel="tunnel" in c.claims,
                surfaces="surfaces" in c.claims,
                release=True,
            )
            self.calls.call(ClaimControl, f"{c.ns}/tunnel/claim", request)
            self.log.info(f"{c.name} is gone: its claims are released")
        c.claims.clear()

    def close(self) -> None:
        for c in self.controllers.values():
            self.release(c)
        for twin in self.twins.values():
            self.node.destroy_subscription(twin.sub)
        for pub in self.publishers.values():
            self.node.destroy_publisher(pub)
