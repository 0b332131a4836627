"""Take a fast stamped stream (the R30A channel at 1 kHz, or far more in sim time) at a bounded rate.

A node that only needs a stream at tens or hundreds of samples per second of stamp time should not
pay rclpy's executor for every message: at the twin's sim-time rates the callback overhead alone
takes a core. A :class:`StampSampler` holds a raw, best-effort subscription on a private node that
no executor spins; :meth:`StampSampler.take` drains it (bytes only, no deserialisation), reads each
message's ``header.stamp`` straight from the CDR bytes, and deserialises just the messages whose
stamps are at least ``1 / rate`` apart. What it keeps is spaced evenly in stamp time whatever the
publisher's rate or the time scale.
"""

from __future__ import annotations

import itertools
import struct
from typing import Any

from rclpy.node import Node
from rclpy.qos import QoSHistoryPolicy, QoSProfile, QoSReliabilityPolicy
from rclpy.serialization import deserialize_message

_LE = struct.Struct("<iI")
_BE = struct.Struct(">iI")
_ids = itertools.count()


def cdr_header_stamp(data: bytes) -> float:
    """``header.stamp`` (s) of a serialised message whose first field is a std_msgs/Header.

    The 4-byte CDR encapsulation header says the byte order (its second byte: 1 little endian,
    0 big endian); the stamp's sec (int32) and nanosec (uint32) follow at offsets 4 and 8.
    """
    if len(data) < 12:
        raise ValueError(f"{len(data)} bytes: too short for a CDR message with a header")
    sec, nsec = (_LE if data[1] & 1 else _BE).unpack_from(data, 4)
    return sec + 1e-9 * nsec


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
        # A node of its own, never added to an executor, so nothing takes from the subscription
        # but take(); it shares the owner's context (and so its domain and remappings).
        self._node = Node(
            f"{owner.get_name()}_sampler_{next(_ids)}",
            namespace=owner.get_namespace(),
            context=owner.context,
            start_parameter_services=False,
        )
        qos = QoSProfile(
            history=QoSHistoryPolicy.KEEP_LAST,
            depth=depth,
            reliability=QoSReliabilityPolicy.BEST_EFFORT,
        )
        self._sub = self._node.create_subscription(msg_type, topic, lambda _m: None, qos, raw=True)

    def take(self) -> list[Any]:
        """Everything that arrived since the last call, thinned to the rate, oldest first."""
        out: list[Any] = []
        while True:
            got = self._sub.handle.take_message(self.msg_type, True)
            if got is None:
                return out
            data = got[0]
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

    def destroy(self) -> None:
        self._node.destroy_node()
