"""The Foxglove bridge: the live ROS 2 graph over the Foxglove WebSocket protocol (the library
behind ``python -m rollwing_ros.bridge``; the wheels have no foxglove_bridge).

Every ROS topic that has a publisher is advertised, as it is discovered (the graph is polled every
0.3 s), as one Foxglove channel: message encoding ``cdr``, schema encoding ``ros2msg``, schema
name the ROS type (``rollwing_msgs/msg/R30AChannel``, as rosbag2 and foxglove_bridge write it),
schema data its full definition with every dependency (rollwing_ros.interfaces.definitions). The
messages are the raw CDR bytes, never deserialised, with log_time the reception time (wall clock,
ns), so that every topic shares one clock in the viewer whoever owns sim time.

A topic is subscribed on ROS only while a Foxglove client is subscribed to its channel: the first
client's subscribe creates the subscription, the last one's unsubscribe (or disconnect) destroys
it. The bridge never slows the twin:

- QoS: best effort, volatile, keep-last ``queue`` for every topic, which matches reliable and
  best-effort publishers alike and asks them for nothing (a reliable reader would make a reliable
  publisher keep and repair samples for it). Latched topics (every publisher transient local:
  /safety/status, /sweep/result, /gearing/schedule) are the exception: reliable and transient
  local, or a viewer would never see the latched value; they carry a few messages in a run.
- One thread takes from the raw subscriptions with take_message (rollwing_ros.ros.plumbing.inbox.take_all,
  no executor) into a bounded queue per topic; a second thread sends from those queues to the
  WebSocket server. A full queue drops its oldest message and counts it; the server in turn keeps
  a bounded backlog per client (``message_backlog_size``, the oldest dropped), so a client that
  reads slowly, or not at all, only loses its own messages. A DDS reader that falls behind loses
  samples at the reader (keep-last), never at the writer; those are counted from sequence gaps.
- The command runs at niceness 10 (``--nice``): on a busy machine the twin gets the CPU first,
  and the bridge, falling behind, drops instead (counted).
- It publishes nothing on ROS: no rosout, no parameter services. Drops and misses are logged as
  one summary line at most every 5 s and shown to the clients as a Foxglove status message.

A client subscribing to a latched topic that is already subscribed gets the last latched message
again (the server cannot send to one client alone: clients already subscribed see it twice).

To run it beside a tunnel test: ``NodeProcess(bridge_spec(port))`` (its own process, stopped
with SIGINT, watching its supervisor like the other nodes), or :func:`serve` with a
``stop_event`` in a thread or child process of one's own.

Exit codes: 0 stopped by SIGINT, by ``stop_event`` or because its supervisor is gone; 128 + 15
stopped by SIGTERM; 2 a bad option, bad --ros-args, or a port it cannot serve on.
"""

from __future__ import annotations

import itertools
import os
import queue as queue_mod
import signal
import sys
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Protocol

import foxglove
import rclpy
from foxglove.websocket import ChannelView, Client, ServerListener
from rclpy._rclpy_pybind11 import RCLError
from rclpy.exceptions import NameValidationException
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.signals import SignalHandlerOptions

from rollwing_ros.interfaces.definitions import DefinitionError, full_definition
from rollwing_ros.interfaces.qos import Offered, offered
from rollwing_ros.interfaces.types import message_class
from rollwing_ros.ros.nodes.recorder import EXCLUDED  # what the recorder leaves out, the bridge too
from rollwing_ros.ros.plumbing.discovery import rclpy_init
from rollwing_ros.ros.plumbing.inbox import take_all
from rollwing_ros.ros.plumbing.launch import NodeSpec
from rollwing_ros.ros.plumbing.qos import matching_qos, offered_profiles
from rollwing_ros.ros.plumbing.security import check_security
from rollwing_ros.ros.plumbing.supervision import ParentWatch

NAME = "rollwing_bridge"
DEFAULT_PORT = 8765  # Foxglove's
DEFAULT_HOST = "127.0.0.1"
DEFAULT_QUEUE = 1000
#: The command runs at this niceness (a viewer yields the CPU to the twin).
DEFAULT_NICE = 10
DISCOVER_PERIOD = 0.3
REPORT_PERIOD = 5.0
#: History of a latched (transient local) subscription: what a late joiner is sent.
LATCHED_DEPTH = 10
#: The server's per-client queue is at least this long: its control queue (advertisements, status)
#: has the same length, and a client whose control queue fills is disconnected.
MIN_BACKLOG = 256


class StopFlag(Protocol):
    """What stops :func:`serve` from outside: a threading.Event or a multiprocessing.Event."""

    def is_set(self) -> bool: ...


def layout_path() -> Path:
    """The Foxglove layout for a tunnel test shipped with the package (import it in Foxglove)."""
    return Path(str(resources.files("rollwing_ros") / "layouts" / "tunnel.json"))


def bridge_spec(
    port: int = DEFAULT_PORT,
    host: str = DEFAULT_HOST,
    topics: Sequence[str] | None = None,
    queue: int = DEFAULT_QUEUE,
    nice: int = DEFAULT_NICE,
) -> NodeSpec:
    """The bridge as a node process (rollwing_ros.ros.plumbing.launch.NodeProcess), e.g. beside a run."""
    args = ["--port", str(port), "--host", host, "--queue", str(queue), "--nice", str(nice)]
    if topics:
        args += ["--topics", *topics]
    return NodeSpec("rollwing_ros.bridge", arguments=tuple(args))


def normalise_topics(topics: Sequence[str] | None) -> set[str] | None:
    """Topic names as the graph lists them (absolute); None for every topic."""
    if not topics:
        return None
    return {t if t.startswith("/") else f"/{t}" for t in topics}


def viewer_qos(publishers: list[Any], depth: int) -> tuple[QoSProfile, bool]:
    """The QoS a viewer subscribes with, and whether the topic is latched (module docstring)."""
    offer = offered(offered_profiles(publishers))
    if offer.latched:
        return matching_qos(offer, LATCHED_DEPTH), True
    return matching_qos(Offered(reliable=False, latched=False), depth), False


def ros2msg_schema(type_name: str) -> foxglove.Schema:
    """The Foxglove schema of a ROS type: its full ros2msg definition, named as rosbag2 does."""
    return foxglove.Schema(
        name=type_name, encoding="ros2msg", data=full_definition(type_name).encode()
    )


class DropQueue:
    """A bounded FIFO between two threads: when full, the oldest item goes, and is counted."""

    def __init__(self, maxlen: int):
        self.maxlen = maxlen
        self._items: deque[tuple[bytes, int]] = deque(maxlen=maxlen)
        self._lock = threading.Lock()
        self.dropped = 0

    def put_many(self, items: list[tuple[bytes, int]]) -> None:
        """Queue (CDR bytes, log time) items, oldest first."""
        with self._lock:
            self.dropped += max(len(self._items) + len(items) - self.maxlen, 0)
            self._items.extend(items)

    def take(self) -> list[tuple[bytes, int]]:
        """Everything queued, oldest first."""
        with self._lock:
            out = list(self._items)
            self._items.clear()
        return out

    def clear(self) -> None:
        with self._lock:
            self._items.clear()


@dataclass
class BridgedTopic:
    """One ROS topic and its Foxglove channel; ``sub`` exists while ``clients`` is not empty."""

    name: str
    type_name: str
    msg_class: Any
    channel: foxglove.Channel
    queue: DropQueue
    clients: set[int] = field(default_factory=set)
    sub: Any = None
    latched: bool = False
    latest: tuple[bytes, int] | None = None  # the last latched message
    publishers: int = 0
    last_seq: int | None = None
    received: int = 0
    sent: int = 0
    missed: int = 0
    reported: tuple[int, int] = (0, 0)  # (dropped, missed) at the last report

    def note(self, meta: dict[str, Any]) -> None:
        """Count the samples DDS lost before this one: a gap in the publication sequence numbers,
        counted with one publisher only (rclpy does not say which publisher a number is from)."""
        seq = int(meta.get("publication_sequence_number") or 0)
        last, self.last_seq = self.last_seq, seq
        if self.publishers == 1 and last is not None and seq > last + 1:
            self.missed += seq - last - 1


class Requests(ServerListener):
    """The server's listener: subscribe and unsubscribe requests of clients, handed from the
    server's thread to the ROS thread (which alone touches rclpy)."""

    def __init__(self) -> None:
        self.pending: queue_mod.SimpleQueue[tuple[bool, int, int]] = queue_mod.SimpleQueue()
        self.event = threading.Event()

    def on_subscribe(self, client: Client, channel: ChannelView) -> None:
        self.pending.put((True, int(client.id), int(channel.id)))
        self.event.set()

    def on_unsubscribe(self, client: Client, channel: ChannelView) -> None:
        self.pending.put((False, int(client.id), int(channel.id)))
        self.event.set()

    def take(self) -> list[tuple[bool, int, int]]:
        out = []
        while True:
            try:
                out.append(self.pending.get_nowait())
            except queue_mod.Empty:
                return out

    def wait(self, timeout: float) -> None:
        self.event.wait(timeout)
        self.event.clear()


class Sender(threading.Thread):
    """Sends what the ROS thread queued to the server; the server never blocks it (a slow client
    loses the oldest messages of its own backlog)."""

    def __init__(self, topics: Callable[[], list[BridgedTopic]]):
        super().__init__(name="rollwing_bridge_sender", daemon=True)
        self.topics = topics
        self._wake = threading.Event()
        self._stopping = threading.Event()

    def wake(self) -> None:
        self._wake.set()

    def run(self) -> None:
        while not self._stopping.is_set():
            self._wake.wait(0.1)
            self._wake.clear()
            self.flush()
        self.flush()

    def flush(self) -> None:
        for t in self.topics():
            items = t.queue.take()
            for data, log_time in items:
                t.channel.log(data, log_time=log_time)
            t.sent += len(items)

    def stop(self) -> None:
        self._stopping.set()
        self._wake.set()
        self.join(timeout=5.0)


class Bridge:
    """Advertises the graph's topics on a Foxglove server and bridges those clients subscribe to.

    Drive it from one thread: :meth:`step` (or :meth:`run`), then :meth:`close`.
    """

    def __init__(
        self,
        node: Node,
        server: Any,
        context: foxglove.Context,
        requests: Requests,
        topics: Sequence[str] | None = None,
        queue: int = DEFAULT_QUEUE,
    ):
        self.node = node
        self.server = server
        self.context = context
        self.requests = requests
        self.wanted = normalise_topics(topics)
        self.depth = queue
        self.topics: dict[str, BridgedTopic] = {}
        self.by_channel: dict[int, BridgedTopic] = {}
        self.skipped: set[str] = set()
        self.log = node.get_logger()
        self.sender = Sender(lambda: list(self.topics.values()))
        self.sender.start()
        self._next_discover = self._next_report = 0.0

    # -- discovery ----------------------------------------------------------------------------
    def wants(self, name: str) -> bool:
        if name in self.skipped:
            return False
        return name in self.wanted if self.wanted is not None else name not in EXCLUDED

    def discover(self) -> None:
        """Advertise every new topic that has a publisher (and a type we can describe)."""
        for name, types in self.node.get_topic_names_and_types():
            if name in self.topics:
                self.topics[name].publishers = self.node.count_publishers(name)
            elif self.wants(name) and self.node.count_publishers(name) > 0:
                self.advertise(name, types[0])

    def advertise(self, name: str, type_name: str) -> None:
        try:
            cls = message_class(type_name)
            schema = ros2msg_schema(type_name)
        except (DefinitionError, ImportError, AttributeError, ValueError) as err:
            self.skipped.add(name)
            self.log.warning(f"not bridging {name} ({type_name}): {err}")
            return
        channel = foxglove.Channel(
            name, schema=schema, message_encoding="cdr", context=self.context
        )
        topic = BridgedTopic(name, type_name, cls, channel, DropQueue(self.depth))
        self.topics[name] = topic
        self.by_channel[channel.id()] = topic
        self.log.info(f"advertising {name} [{type_name}]")

    # -- subscriptions on demand --------------------------------------------------------------
    def apply_requests(self) -> None:
        for subscribe, client, channel_id in self.requests.take():
            topic = self.by_channel.get(channel_id)
            if topic is None:
                continue
            if subscribe:
                self.add_client(topic, client)
            else:
                self.remove_client(topic, client)

    def add_client(self, topic: BridgedTopic, client: int) -> None:
        topic.clients.add(client)
        if topic.sub is None:
            self.subscribe(topic)
        elif topic.latest is not None:
            topic.queue.put_many([topic.latest])  # the latched value, again
            self.sender.wake()

    def remove_client(self, topic: BridgedTopic, client: int) -> None:
        topic.clients.discard(client)
        if not topic.clients and topic.sub is not None:
            self.node.destroy_subscription(topic.sub)
            topic.sub = None
            topic.queue.clear()
            topic.latest = topic.last_seq = None
            self.log.info(f"unsubscribed {topic.name} (no client left)")

    def subscribe(self, topic: BridgedTopic) -> None:
        publishers = self.node.get_publishers_info_by_topic(topic.name)
        topic.publishers = len(publishers)
        qos, topic.latched = viewer_qos(publishers, self.depth)
        topic.sub = self.node.create_subscription(
            topic.msg_class, topic.name, lambda _m: None, qos, raw=True
        )
        kind = "reliable, transient local" if topic.latched else "best effort"
        self.log.info(f"subscribed {topic.name} ({kind}) for a client")

    # -- the take loop ------------------------------------------------------------------------
    def drain(self) -> int:
        """Take what arrived on every subscription (at most a queue's worth each) into the
        topics' queues; the number taken."""
        n = 0
        for topic in self.topics.values():
            if topic.sub is None:
                continue
            batch = []
            for data, meta in itertools.islice(
                take_all(topic.sub, topic.msg_class, True), self.depth
            ):
                batch.append((data, time.time_ns()))
                topic.note(meta)
            if batch:
                if topic.latched:
                    topic.latest = batch[-1]
                topic.queue.put_many(batch)
                topic.received += len(batch)
                n += len(batch)
        if n:
            self.sender.wake()
        return n

    def step(self) -> None:
        """One pass: discovery when due, clients' requests, the take, the report when due."""
        now = time.monotonic()
        if now >= self._next_discover:
            self.discover()
            self._next_discover = now + DISCOVER_PERIOD
        self.apply_requests()
        if not self.drain():
            busy = any(t.sub is not None for t in self.topics.values())
            self.requests.wait(0.001 if busy else 0.05)
        if now >= self._next_report:
            self.report()
            self._next_report = now + REPORT_PERIOD

    def run(self, stop: Callable[[], bool]) -> None:
        while not stop():
            self.step()

    # -- reporting ----------------------------------------------------------------------------
    def losses_since_report(self) -> list[str]:
        """What each topic dropped (queue full) and missed (DDS) since the last report."""
        out = []
        for t in self.topics.values():
            dropped, missed = t.queue.dropped - t.reported[0], t.missed - t.reported[1]
            t.reported = (t.queue.dropped, t.missed)
            if dropped or missed:
                out.append(f"{t.name} {dropped} dropped, {missed} missed")
        return out

    def report(self) -> None:
        """Say what was lost since the last report: one log line and a status for the clients."""
        losses = self.losses_since_report()
        if not losses:
            return
        text = (
            f"in the last {REPORT_PERIOD:.0f} s: {'; '.join(losses)} (dropped: a queue of "
            f"{self.depth} was full; missed: lost by DDS before the bridge took them)"
        )
        self.log.warning(text)
        self.server.publish_status(text, foxglove.StatusLevel.Warning, "rollwing_bridge.losses")

    def summary(self) -> str:
        topics = list(self.topics.values())
        return (
            f"{sum(t.received for t in topics)} messages taken, "
            f"{sum(t.sent for t in topics)} sent, {sum(t.queue.dropped for t in topics)} dropped, "
            f"{sum(t.missed for t in topics)} missed, on {len(topics)} advertised topics"
        )

    def close(self) -> None:
        """Send what is queued, drop the subscriptions and close the channels."""
        self.sender.stop()
        for t in self.topics.values():
            if t.sub is not None:
                self.node.destroy_subscription(t.sub)
                t.sub = None
            t.channel.close()
        self.log.info(self.summary())


class _Signals:
    """SIGINT and SIGTERM noted, not raised: the loop stops and cleans up."""

    def __init__(self) -> None:
        self.received = 0
        signal.signal(signal.SIGINT, self._on)
        signal.signal(signal.SIGTERM, self._on)

    def _on(self, sig: int, _frame: Any) -> None:
        self.received = sig


def check_options(port: int, queue: int, nice: int = 0) -> str | None:
    """Why the options cannot be served, or None."""
    if not 0 <= port <= 65535:
        return f"--port {port}: must be 0..65535 (0: any free port)"
    if queue < 1:
        return f"--queue {queue}: must be at least 1"
    if not 0 <= nice <= 19:
        return f"--nice {nice}: must be 0..19"
    return None


def start_server(host: str, port: int, queue: int) -> tuple[Any, foxglove.Context, Requests]:
    """The Foxglove WebSocket server on its own context (only the bridge's channels).

    Raises:
        RuntimeError: the address cannot be served (the port is in use, an unknown host).
    """
    context = foxglove.Context()
    requests = Requests()
    server = foxglove.start_server(
        name=NAME,
        host=host,
        port=port,
        context=context,
        server_listener=requests,
        message_backlog_size=max(queue, MIN_BACKLOG),
    )
    return server, context, requests


def ros_node(ros_args: Sequence[str] | None) -> Node:
    """The bridge's node in a context of its own: it publishes nothing (no rosout, no parameter
    services). Raises RCLError or NameValidationException for bad ROS arguments."""
    context = rclpy.Context()
    rclpy_init(
        args=[NAME, *(ros_args or [])],
        context=context,
        signal_handler_options=SignalHandlerOptions.NO,
    )
    try:
        return rclpy.create_node(
            NAME, context=context, enable_rosout=False, start_parameter_services=False
        )
    except BaseException:
        rclpy.try_shutdown(context=context)
        raise


def _error(text: str) -> int:
    print(f"{NAME}: {text}", file=sys.stderr, flush=True)
    return 2


def _stopper(
    stop_event: StopFlag | None, signals: _Signals | None, node: Node
) -> Callable[[], bool]:
    parent = ParentWatch()

    def stop() -> bool:
        if stop_event is not None and stop_event.is_set():
            return True
        if signals is not None and signals.received:
            return True
        if parent.gone():
            node.get_logger().warning(f"the supervising process (pid {parent.pid}) is gone")
            return True
        return False

    return stop


def serve(
    port: int = DEFAULT_PORT,
    host: str = DEFAULT_HOST,
    topics: Sequence[str] | None = None,
    queue: int = DEFAULT_QUEUE,
    ros_args: Sequence[str] | None = None,
    stop_event: StopFlag | None = None,
    nice: int = 0,
) -> int:
    """Serve the graph on ws://host:port until SIGINT/SIGTERM or ``stop_event``; the exit code.

    With ``stop_event`` (a threading or multiprocessing Event) it installs no signal handler, so
    it may run in any thread; without one it must run in the main thread. ``nice`` lowers the
    scheduling priority of the calling thread and of every thread the bridge starts (DDS,
    WebSocket server, sender), so that on a busy machine the twin gets the CPU first and the
    bridge drops (counted) instead (the command's default is 10).
    """
    problem = check_options(port, queue, nice)
    if problem is not None:
        return _error(problem)
    if nice:
        os.nice(nice)
    refused = check_security(NAME)
    if refused is not None:
        return refused
    signals = _Signals() if stop_event is None else None
    try:
        server, context, requests = start_server(host, port, queue)
    except RuntimeError as err:
        return _error(f"cannot serve on {host}:{port}: {str(err).removeprefix('FoxgloveError: ')}")
    try:
        node = ros_node(ros_args)
    except (RCLError, NameValidationException, ValueError) as err:
        server.stop()
        return _error(f"bad ROS arguments: {str(err).splitlines()[0]}")
    bridge = Bridge(node, server, context, requests, topics, queue)
    node.get_logger().info(
        f"serving the ROS graph on ws://{host}:{server.port} (Foxglove WebSocket: "
        f"{server.app_url()}); layout to import: {layout_path()}"
    )
    try:
        bridge.run(_stopper(stop_event, signals, node))
    finally:
        bridge.close()
        server.stop()
        ros_context = node.context
        node.destroy_node()
        rclpy.try_shutdown(context=ros_context)
    return 128 + signal.SIGTERM if signals is not None and signals.received == signal.SIGTERM else 0
