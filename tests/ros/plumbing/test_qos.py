"""The QoS a recorder or a replayer takes from what publishers offered."""

from __future__ import annotations

from rclpy.qos import QoSDurabilityPolicy, QoSReliabilityPolicy

from rollwing_ros.interfaces.qos import Offered
from rollwing_ros.ros.plumbing import qos


def test_matching_qos_is_reliable_and_latched_only_when_offered() -> None:
    q = qos.matching_qos(Offered(reliable=True, latched=True), depth=7)
    assert q.depth == 7
    assert q.reliability == QoSReliabilityPolicy.RELIABLE
    assert q.durability == QoSDurabilityPolicy.TRANSIENT_LOCAL
    q = qos.matching_qos(Offered(reliable=False, latched=False), depth=7)
    assert q.reliability == QoSReliabilityPolicy.BEST_EFFORT
    assert q.durability == QoSDurabilityPolicy.VOLATILE


def test_the_project_profiles() -> None:
    assert qos.LATCHED.durability == QoSDurabilityPolicy.TRANSIENT_LOCAL
    assert qos.RELIABLE.reliability == QoSReliabilityPolicy.RELIABLE
    assert qos.SENSOR.reliability == QoSReliabilityPolicy.BEST_EFFORT
    assert qos.SENSOR_RELIABLE.depth >= 1000
