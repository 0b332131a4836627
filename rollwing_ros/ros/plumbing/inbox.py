"""Subscriptions that a node drains itself, without rclpy's executor.

:class:`Inbox` holds a subscription on a private node that no executor spins, so that nothing
takes from it but :meth:`Inbox.take`: a loop can poll it at every step for the cost of one
take_message (microseconds when it is empty) where a spin of the executor costs about a
millisecond. The twin polls its commands this way after every chunk of sim time, so that a command
takes effect within one chunk however fast the twin runs.

:class:`StampSampler` takes a fast stamped stream (the R30A channel at 1 kHz, or far more in sim
time) at a bounded rate: a node that only needs tens or hundreds of samples per second of stamp
time should not pay the executor for every message (at the twin's sim-time rates the callback
overhead alone takes a core). It drains a raw, best-effort inbox (bytes only), reads each message's
``header.stamp`` straight from the CDR bytes, and deserialises just the messages whose stamps are at
least ``1 / rate`` apart: what it keeps is spaced evenly in stamp time whatever the publisher's rate
or the time scale. :class:`R30ASampler` does the same for the twin's R30A channel in either of
its forms (per-sample /r30a, /r30a/block), and keeps the newest stamp it has taken for a reader
that sends flow-control credit.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from typing import Any

import numpy as np
from rclpy.node import Node
from rclpy.qos import QoSHistoryPolicy, QoSProfile, QoSReliabilityPolicy
from rclpy.serialization import deserialize_message

from rollwing_ros.interfaces import r30a_block
from rollwing_ros.interfaces.stamps import cdr_header_stamp

_ids = itertools.count()


def take_all(sub: Any, msg_type: Any, raw: bool) -> Iterator[tuple[Any, dict[str, Any]]]:
    """Everything waiting on subscription ``sub``, oldest first, as (message or bytes, info):
    take_message until it returns nothing (info has the sequence number and source time)."""
    while True:
        got = sub.handle.take_message(msg_type, raw)
        if got is None:
            return
        yield got


class Inbox:
    """Messages of ``msg_type`` on ``topic`` (QoS ``qos``), taken only by :meth:`take`."""

    def __init__(self, owner: Node, msg_type: Any, topic: str, qos: QoSProfile, raw: bool = False):
        self.msg_type = msg_type
        self.raw = raw
        # A node of its own, never added to an executor; it shares the owner's context (and so
        # its domain and remappings) and namespace, so relative topic names resolve alike.
        self._node = Node(
            f"{owner.get_name()}_inbox_{next(_ids)}",
            namespace=owner.get_namespace(),
            context=owner.context,
            start_parameter_services=False,
        )
        self._sub = self._node.create_subscription(msg_type, topic, lambda _m: None, qos, raw=raw)

    @property
    def topic_name(self) -> str:
        """The topic's fully qualified name."""
        return str(self._sub.topic_name)

    def take(self) -> list[Any]:
        """Everything that arrived since the last call, oldest first (bytes if ``raw``)."""
        return [data for data, _info in take_all(self._sub, self.msg_type, self.raw)]

    def destroy(self) -> None:
        self._node.destroy_node()


class StampSampler:
    """Messages of ``msg_type`` on ``topic``, at most ``rate`` per second of their stamps."""

    def __init__(self, owner: Node, msg_type: Any, topic: str, rate: float, depth: int = 5000):
        if not rate > 0.0:
            raise ValueError(f"sample rate {rate} Hz: must be positive")
        self.msg_type = msg_type
        self.period = 1.0 / rate
        self.t_last = -float("inf")
        self.received = 0
        self.kept = 0
        qos = QoSProfile(
            history=QoSHistoryPolicy.KEEP_LAST,
            depth=depth,
            reliability=QoSReliabilityPolicy.BEST_EFFORT,
        )
        self._inbox = Inbox(owner, msg_type, topic, qos, raw=True)

    @property
    def topic_name(self) -> str:
        """The topic's fully qualified name."""
        return self._inbox.topic_name

    def take(self) -> list[Any]:
        """Everything that arrived since the last call, thinned to the rate, oldest first."""
        out: list[Any] = []
        for data in self._inbox.take():
            self.received += 1
            try:
                t = cdr_header_stamp(data)
            except ValueError:
                continue
            if t < self.t_last:
                self.t_last = -float("inf")  # the stamps went back (a reset, a new run): follow
            if t - self.t_last < self.period * (1.0 - 1e-6):
                continue
            self.t_last = t
            self.kept += 1
            out.append(deserialize_message(data, self.msg_type))
        return out

    def destroy(self) -> None:
        self._inbox.destroy()


class R30ASampler:
    """(stamp s, roll rate rad/s) of the R30A channel from /r30a and /r30a/block, at most ``rate``
    per second of stamp time, oldest first; ``newest_ns``: the newest sample stamp taken."""

    def __init__(self, owner: Node, rate: float, depth: int = 5000):
        from rollwing_msgs.msg import R30ABlock, R30AChannel

        self.samples = StampSampler(owner, R30AChannel, "r30a", rate, depth)
        qos = QoSProfile(
            history=QoSHistoryPolicy.KEEP_LAST,
            depth=depth,
            reliability=QoSReliabilityPolicy.BEST_EFFORT,
        )
        self._blocks = Inbox(owner, R30ABlock, "r30a/block", qos, raw=True)
        self.period = self.samples.period
        self.t_last = -float("inf")
        self.newest_ns = 0
        self.bad_blocks = 0

    @property
    def topic_names(self) -> tuple[str, str]:
        """The fully qualified names of the channel's two forms (/r30a, /r30a/block)."""
        return self.samples.topic_name, self._blocks.topic_name

    def take(self) -> list[tuple[float, float]]:
        out: list[tuple[float, float]] = []
        for msg in self.samples.take():
            out.append((msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec, msg.roll_rate))
        if out:
            self.newest_ns = max(self.newest_ns, round(self.samples.t_last * 1e9))
        for data in self._blocks.take():
            try:
                block = r30a_block.decode(data)
            except r30a_block.BlockError:
                self.bad_blocks += 1
                continue
            if len(block) == 0:
                continue
            stamps = block.stamps_ns()
            self.newest_ns = max(self.newest_ns, int(stamps[-1]))
            out.extend(self._spaced(stamps, block.arrays["roll_rate"]))
        if len(out) > 1:
            out.sort(key=lambda s: s[0])
        return out

    def _spaced(self, stamps_ns: Any, roll_rate: Any) -> list[tuple[float, float]]:
        """A block's samples at least ``period`` apart in stamp time after the last one kept (the
        block's stamps are evenly spaced: the first kept, then every k-th)."""
        t = stamps_ns * 1e-9
        if t[0] < self.t_last:
            self.t_last = -float("inf")  # the stamps went back (a reset): follow
        least = self.period * (1.0 - 1e-6)
        i0 = int(np.searchsorted(t - self.t_last, least, side="left"))
        if i0 >= t.size:
            return []
        step = 1
        if t.size > 1:
            dt = (t[-1] - t[0]) / (t.size - 1)
            step = max(int(np.ceil(least / dt - 1e-9)), 1) if dt > 0.0 else t.size
        idx = np.arange(i0, t.size, step)
        self.t_last = float(t[idx[-1]])
        return list(zip(t[idx].tolist(), roll_rate[idx].tolist(), strict=True))

    def destroy(self) -> None:
        self.samples.destroy()
        self._blocks.destroy()
