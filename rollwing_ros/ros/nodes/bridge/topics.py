"""The graph's topics as Foxglove channels: advertised as discovered, subscribed on ROS while a
client subscribes, taken raw into bounded queues and sent by a thread of their own.

See the package docstring for the QoS, the queues and the losses. This module also holds the
fix for subscriptions lost to a race in the SDK (foxglove-sdk 0.30: ``advertise_channels`` sends
a channel's advertisement to a client *before* it records the channel as advertised to that
client, so a client that subscribes the moment it reads the advertisement can be answered
``Unknown channel ID`` and its subscription dropped; measured about 1 in 40 channels advertised
to a connected client, more on a busy machine with the bridge niced). The bridge cannot see the
refused subscription through the listener, but the SDK logs it (logger
``foxglove.websocket.connected_client``, "attempted to subscribe to unknown channel: N"):
:class:`RefusedSubscriptions` catches that record, and the channel is advertised again under a
new id (the old one closed and unadvertised), so that the client subscribes again, as a client
that subscribes on advertisement does and as Foxglove's panels do (they subscribe by topic).
"""

from __future__ import annotations

import itertools
import logging
import queue as queue_mod
import re
import threading
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import foxglove
from rclpy.node import Node
from rclpy.qos import QoSProfile

from rollwing_ros.interfaces.definitions import DefinitionError, full_definition
from rollwing_ros.interfaces.qos import Offered, offered
from rollwing_ros.interfaces.types import message_class
from rollwing_ros.ros.nodes.recorder import EXCLUDED  # what the recorder leaves out, the bridge too
from rollwing_ros.ros.plumbing.inbox import take_all
from rollwing_ros.ros.plumbing.qos import matching_qos, offered_profiles

#: History of a latched (transient local) subscription: what a late joiner is sent.
LATCHED_DEPTH = 10
#: A channel is advertised again at most this many times (each refusal is logged).
MAX_READVERTISE = 20
SDK_LOGGER = "foxglove.websocket.connected_client"
_REFUSED = re.compile(r"attempted to subscribe to unknown channel: (\d+)")


def normalise_topics(topics: Sequence[str] | None) -> set[str] | None:
    """Topic names as the graph lists them (absolute); None for every topic."""
    if not topics:
        return None
    return {t if t.startswith("/") else f"/{t}" for t in topics}


def viewer_qos(publishers: list[Any], depth: int) -> tuple[QoSProfile, bool]:
    """The QoS a viewer subscribes with, and whether the topic is latched (package docstring)."""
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
    clients: set[tuple[int, int]] = field(default_factory=set)  # (client id, channel id)
    sub: Any = None
    latched: bool = False
    latest: tuple[bytes, int] | None = None  # the last latched message
    publishers: int = 0
    last_seq: int | None = None
    received: int = 0
    sent: int = 0
    missed: int = 0
    readvertised: int = 0
    reported: tuple[int, int] = (0, 0)  # (dropped, missed) at the last report

    def note(self, meta: dict[str, Any]) -> None:
        """Count the samples DDS lost before this one: a gap in the publication sequence numbers,
        counted with one publisher only (rclpy does not say which publisher a number is from)."""
        seq = int(meta.get("publication_sequence_number") or 0)
        last, self.last_seq = self.last_seq, seq
        if self.publishers == 1 and last is not None and seq > last + 1:
            self.missed += seq - last - 1


class RefusedSubscriptions(logging.Handler):
    """The channel ids the SDK refused a subscription to (module docstring), from its log."""

    def __init__(self, wake: threading.Event) -> None:
        super().__init__(level=logging.ERROR)
        self.wake = wake
        self.ids: queue_mod.SimpleQueue[int] = queue_mod.SimpleQueue()

    def emit(self, record: logging.LogRecord) -> None:
        m = _REFUSED.search(record.getMessage())
        if m:
            self.ids.put(int(m.group(1)))
            self.wake.set()

    def take(self) -> set[int]:
        out = set()
        while True:
            try:
                out.add(self.ids.get_nowait())
            except queue_mod.Empty:
                return out

    def install(self) -> None:
        log = logging.getLogger(SDK_LOGGER)
        log.addHandler(self)
        log.propagate = False  # (the bridge logs it on ROS, once)
        if log.getEffectiveLevel() > logging.ERROR:
            log.setLevel(logging.ERROR)

    def remove(self) -> None:
        logging.getLogger(SDK_LOGGER).removeHandler(self)


class Sender(threading.Thread):
    """Sends what the ROS thread queued to the server; the server never blocks it (a slow client
    loses the oldest messages of its own backlog)."""

    def __init__(self, topics: Callable[[], list[BridgedTopic]]):
        super().__init__(name="rollwing_bridge_sender", daemon=True)
        self.topics = topics
        self._wake = threading.Event()
        self._stopping = threading.Event()
        self._lock = threading.Lock()  # held while a channel may be replaced

    def wake(self) -> None:
        self._wake.set()

    def run(self) -> None:
        while not self._stopping.is_set():
            self._wake.wait(0.1)
            self._wake.clear()
            self.flush()
        self.flush()

    def flush(self) -> None:
        with self._lock:
            for t in self.topics():
                items = t.queue.take()
                for data, log_time in items:
                    t.channel.log(data, log_time=log_time)
                t.sent += len(items)

    def stop(self) -> None:
        self._stopping.set()
        self._wake.set()
        self.join(timeout=5.0)


class Topics:
    """Advertises the graph's topics and bridges those clients subscribe to (ROS thread)."""

    def __init__(
        self,
        node: Node,
        context: foxglove.Context,
        topics: Sequence[str] | None,
        depth: int,
        log_time: Callable[[], int],
        always: Callable[[str], bool] = lambda _name: False,
    ) -> None:
        self.node = node
        self.context = context
        self.wanted = normalise_topics(topics)
        self.depth = depth
        self.log_time = log_time
        self.always = always  # advertised with subscribers only too (the command topics)
        self.topics: dict[str, BridgedTopic] = {}
        self.by_channel: dict[int, BridgedTopic] = {}  # every id a topic ever had
        self.skipped: set[str] = set()
        self.log = node.get_logger()
        self.sender = Sender(lambda: list(self.topics.values()))
        self.sender.start()

    # -- discovery ----------------------------------------------------------------------------
    def wants(self, name: str) -> bool:
        if name in self.skipped:
            return False
        return name in self.wanted if self.wanted is not None else name not in EXCLUDED

    def discover(self, graph: dict[str, list[str]]) -> None:
        """Advertise every new topic that has a publisher (and a type we can describe)."""
        for name, types in graph.items():
            if name in self.topics:
                self.topics[name].publishers = self.node.count_publishers(name)
            elif self.wants(name) and (self.node.count_publishers(name) > 0 or self.always(name)):
                self.advertise(name, types[0])

    def channel(self, name: str, type_name: str) -> foxglove.Channel:
        schema = ros2msg_schema(type_name)
        return foxglove.Channel(name, schema=schema, message_encoding="cdr", context=self.context)

    def advertise(self, name: str, type_name: str) -> None:
        try:
            cls = message_class(type_name)
            channel = self.channel(name, type_name)
        except (DefinitionError, ImportError, AttributeError, ValueError) as err:
            self.skipped.add(name)
            self.log.warning(f"not bridging {name} ({type_name}): {err}")
            return
        topic = BridgedTopic(name, type_name, cls, channel, DropQueue(self.depth))
        self.topics[name] = topic
        self.by_channel[channel.id()] = topic
        self.log.info(f"advertising {name} [{type_name}]")

    def readvertise(self, channel_ids: set[int]) -> None:
        """Advertise again, under a new id, each channel a client's subscription to was refused
        (module docstring); its other clients are unsubscribed by the SDK and subscribe again."""
        for cid in channel_ids:
            topic = self.by_channel.get(cid)
            if topic is None or topic.channel.id() != cid:
                continue  # not ours, or advertised again already
            if topic.readvertised >= MAX_READVERTISE:
                self.log.warning(f"{topic.name}: a subscription refused again, not re-advertised")
                continue
            topic.readvertised += 1
            with self.sender._lock:
                # closed first: the SDK hands back an open channel of the same topic and schema
                topic.channel.close()
                topic.channel = self.channel(topic.name, topic.type_name)
                self.by_channel[topic.channel.id()] = topic
            self.log.info(
                f"{topic.name}: a client's subscription to channel {cid} was refused by the "
                f"server (advertised too recently); advertised again as {topic.channel.id()}"
            )

    # -- subscriptions on demand --------------------------------------------------------------
    def request(self, subscribe: bool, client: int, channel_id: int) -> None:
        topic = self.by_channel.get(channel_id)
        if topic is None:
            self.log.warning(f"client {client}: no topic has channel {channel_id}")
        elif subscribe:
            self.add_client(topic, (client, channel_id))
        else:
            self.remove_client(topic, (client, channel_id))

    def add_client(self, topic: BridgedTopic, client: tuple[int, int]) -> None:
        topic.clients.add(client)
        if topic.sub is None:
            self.subscribe(topic)
        elif topic.latest is not None:
            topic.queue.put_many([topic.latest])  # the latched value, again
            self.sender.wake()

    def remove_client(self, topic: BridgedTopic, client: tuple[int, int]) -> None:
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

    @property
    def busy(self) -> bool:
        return any(t.sub is not None for t in self.topics.values())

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
                batch.append((data, self.log_time()))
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
