"""The executor-free inboxes: the stamp sampler over a real graph (real rclpy, real DDS)."""

from __future__ import annotations

import pytest
from rollwing_msgs.msg import R30AChannel

from rollwing_ros.interfaces.stamps import to_time
from rollwing_ros.ros.graph import Graph, fresh_domain_id
from rollwing_ros.ros.inbox import StampSampler
from rollwing_ros.ros.qos import SENSOR_RELIABLE

pytestmark = pytest.mark.ros


def _r30a(t: float, frame: str = "r30a") -> R30AChannel:
    m = R30AChannel()
    m.header.stamp = to_time(t)
    m.header.frame_id = frame
    m.roll_rate = t
    return m


def test_sampler_keeps_samples_spaced_by_its_rate_and_follows_a_reset() -> None:
    with Graph(fresh_domain_id()) as g:
        sampler = StampSampler(g.node, R30AChannel, "/r30a", rate=100.0)
        pub = g.node.create_publisher(R30AChannel, "/r30a", SENSOR_RELIABLE)
        assert g.spin_until(lambda: pub.get_subscription_count() > 0, 10.0)
        kept: list[R30AChannel] = []
        stamps = [1e-3 * k for k in range(1000)] + [1e-3 * k for k in range(50)]  # then a reset
        for i, t in enumerate(stamps):
            pub.publish(_r30a(t))
            if i % 100 == 0:
                kept += sampler.take()
        assert g.spin_until(lambda: (kept.extend(sampler.take()) or sampler.received) >= 1050, 10.0)
        sampler.destroy()
    times = [m.roll_rate for m in kept]
    first, after_reset = times[:100], times[100:]
    assert first == pytest.approx([0.01 * k for k in range(100)], abs=1e-9)
    assert after_reset == pytest.approx([0.0, 0.01, 0.02, 0.03, 0.04], abs=1e-9)
    assert sampler.kept == len(kept) == 105


def test_sampler_refuses_a_rate_that_is_not_positive() -> None:
    with Graph(fresh_domain_id()) as g, pytest.raises(ValueError, match="must be positive"):
        StampSampler(g.node, R30AChannel, "/r30a", rate=0.0)
