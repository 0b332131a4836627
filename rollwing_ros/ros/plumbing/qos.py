"""QoS profiles of the project's topics (docs/ARCHITECTURE.md: sensors best effort, commands
reliable, results latched), and the QoS a recorder or a replayer takes from what was offered."""

from __future__ import annotations

from typing import Any

from rclpy.qos import (
    QoSDurabilityPolicy,
    QoSHistoryPolicy,
    QoSProfile,
    QoSReliabilityPolicy,
    qos_profile_sensor_data,
)

from rollwing_ros.interfaces.qos import Offered, profile_dict

SENSOR = qos_profile_sensor_data
#: Commands and status: every message matters.
RELIABLE = QoSProfile(depth=10, reliability=QoSReliabilityPolicy.RELIABLE)
#: What a command subscriber queues: reliable and deep enough to hold a burst of ten thousand
#: commands between two polls (the twin polls after every chunk), so that none is overwritten
#: uncounted. Publishers keep RELIABLE; a sample their history overwrites before it is delivered
#: shows as a gap in the sender's sequence numbers.
COMMAND_QUEUE = QoSProfile(depth=10000, reliability=QoSReliabilityPolicy.RELIABLE)
#: Results and configuration: late joiners get the last one.
LATCHED = QoSProfile(
    depth=1,
    reliability=QoSReliabilityPolicy.RELIABLE,
    durability=QoSDurabilityPolicy.TRANSIENT_LOCAL,
)
#: Sensor streams when they must reach a recorder losslessly: reliable, with a deep history for
#: repairs while a reader is descheduled (keep-last, so the publisher never blocks).
SENSOR_RELIABLE = QoSProfile(depth=2000, reliability=QoSReliabilityPolicy.RELIABLE)
#: A node's status: reliable, and a late joiner gets the latest ones (transient local), so that a
#: reader matched just after a status went out (the sweep's first one, say) still has it.
STATUS = QoSProfile(
    depth=10,
    reliability=QoSReliabilityPolicy.RELIABLE,
    durability=QoSDurabilityPolicy.TRANSIENT_LOCAL,
)


def offered_profiles(publishers: list[Any]) -> list[dict[str, Any]]:
    """What each publisher (rclpy TopicEndpointInfo) offers, as rosbag2 records it."""
    return [
        profile_dict(
            "reliable"
            if p.qos_profile.reliability == QoSReliabilityPolicy.RELIABLE
            else "best_effort",
            "transient_local"
            if p.qos_profile.durability == QoSDurabilityPolicy.TRANSIENT_LOCAL
            else "volatile",
        )
        for p in publishers
    ]


def matching_qos(offer: Offered, depth: int) -> QoSProfile:
    """A keep-last QoS compatible with every publisher of ``offer``: reliable if they all are,
    transient local if they all are (so a latched message is kept)."""
    return QoSProfile(
        history=QoSHistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=QoSReliabilityPolicy.RELIABLE
        if offer.reliable
        else QoSReliabilityPolicy.BEST_EFFORT,
        durability=QoSDurabilityPolicy.TRANSIENT_LOCAL
        if offer.latched
        else QoSDurabilityPolicy.VOLATILE,
    )
