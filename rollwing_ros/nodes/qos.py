"""QoS profiles of the project's topics (ARCHITECTURE.md: sensors best effort, commands reliable,
results latched)."""

from __future__ import annotations

from rclpy.qos import QoSDurabilityPolicy, QoSProfile, QoSReliabilityPolicy, qos_profile_sensor_data

SENSOR = qos_profile_sensor_data
#: Commands and status: every message matters.
RELIABLE = QoSProfile(depth=10, reliability=QoSReliabilityPolicy.RELIABLE)
#: Results and configuration: late joiners get the last one.
LATCHED = QoSProfile(
    depth=1,
    reliability=QoSReliabilityPolicy.RELIABLE,
    durability=QoSDurabilityPolicy.TRANSIENT_LOCAL,
)
#: Sensor streams when they must reach a recorder losslessly: reliable, with a deep history for
#: repairs while a reader is descheduled (keep-last, so the publisher never blocks).
SENSOR_RELIABLE = QoSProfile(depth=2000, reliability=QoSReliabilityPolicy.RELIABLE)
