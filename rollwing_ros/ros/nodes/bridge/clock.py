"""The server's time (Capability.Time) and the messages' log time: the twin's clock when it has one.

When a node publishes ``/clock`` (rosgraph_msgs/Clock: the sim node with ``own_clock``), the bridge
subscribes to it as soon as it is discovered, whether or not a client wants the channel, and
broadcasts each new value as the server's time (``broadcast_time``). Every message's log time is
then the newest ``/clock`` value at its reception (the same clock), so that Foxglove's plots
against receive time and its playback clock follow sim time at any speed-up (a twin 50 times
faster than real time fills 50 s of plot in one wall second; on wall time it would be one).
Without a ``/clock`` (the twin on wall time, another graph), the log time is the wall clock, as
before. Until the first ``/clock`` value arrives the wall clock is used; the twin's sim time
starts at 0, so a viewer that connects before the first tick may see a message or two far away.

Why the newest ``/clock`` and not each message's own stamp: most messages are never
deserialised (raw CDR, and not every type has a header), and one clock for every channel keeps
the viewer's timeline, its playback position (the server's time) and the log times in step. The
price: the twin publishes ``/clock`` at most 100 times a wall second, so at a speed-up of 300 a
log time moves in 3 s steps. The shipped layout therefore plots against each message's header
stamp (``timestampMethod: headerStamp``, exact sim time); receive-time plots are as fine as the
clock.
"""

from __future__ import annotations

import time
from typing import Any

from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

TOPIC = "/clock"


class SimClock:
    """``/clock`` taken on the ROS thread and broadcast; :meth:`now_ns` for log times."""

    def __init__(self, node: Node, server: Any) -> None:
        self.node = node
        self.server = server
        self.sub: Any = None
        self.latest_ns: int | None = None
        self.broadcast = 0

    def discover(self, topics: dict[str, list[str]]) -> None:
        """Subscribe once ``/clock`` has a publisher (a keep-last 10 reader, best effort)."""
        if self.sub is not None or TOPIC not in topics:
            return
        if "rosgraph_msgs/msg/Clock" not in topics[TOPIC] or not self.node.count_publishers(TOPIC):
            return
        qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
        self.sub = self.node.create_subscription(Clock, TOPIC, lambda _m: None, qos)
        self.node.get_logger().info(
            "/clock found: the server's time and the log times are sim time"
        )

    def take(self) -> bool:
        """Take the clock's new values and broadcast the newest; True when there was one."""
        if self.sub is None:
            return False
        newest = None
        while True:
            got = self.sub.handle.take_message(Clock, False)
            if got is None:
                break
            newest = got[0]
        if newest is None:
            return False
        self.latest_ns = int(newest.clock.sec) * 1_000_000_000 + int(newest.clock.nanosec)
        self.server.broadcast_time(self.latest_ns)
        self.broadcast += 1
        return True

    def now_ns(self) -> int:
        """The log time of a message received now: sim time with a ``/clock``, else wall time."""
        return self.latest_ns if self.latest_ns is not None else time.time_ns()

    def close(self) -> None:
        if self.sub is not None:
            self.node.destroy_subscription(self.sub)
            self.sub = None
