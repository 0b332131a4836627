"""The sweep controller's R30A sampling and its configuration errors (real rclpy, real DDS)."""

from __future__ import annotations

import subprocess
import sys

import pytest
from rclpy.serialization import serialize_message
from rollwing_msgs.msg import R30AChannel

from rollwing_ros.nodes.inbox import StampSampler, cdr_header_stamp
from rollwing_ros.nodes.qos import SENSOR_RELIABLE
from rollwing_ros.participant import Graph, fresh_domain_id

pytestmark = pytest.mark.ros


def _r30a(t: float, frame: str = "r30a") -> R30AChannel:
    m = R30AChannel()
    m.header.stamp.sec, m.header.stamp.nanosec = int(t), round((t % 1.0) * 1e9)
    m.header.frame_id = frame
    m.roll_rate = t
    return m


@pytest.mark.parametrize("t", [0.0, 1.5, 12345.000999, 2.0**31 - 1.0])
@pytest.mark.parametrize("frame", ["", "r30a", "a much longer frame id than usual"])
def test_header_stamp_is_read_from_the_cdr_bytes(t: float, frame: str) -> None:
    assert cdr_header_stamp(serialize_message(_r30a(t, frame))) == pytest.approx(t, abs=1e-9)


def test_header_stamp_of_a_truncated_message_is_an_error() -> None:
    with pytest.raises(ValueError, match="too short"):
        cdr_header_stamp(b"\x00\x01\x00\x00\x01")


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


@pytest.mark.parametrize("value", ["0.5", "nan", "'fast'"])
def test_sweep_node_refuses_a_bad_judge_rate(value: str) -> None:
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "rollwing_ros.sweep_node",
            "--ros-args",
            "-p",
            f"judge_rate:={value}",
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2, proc.stderr
    assert "judge_rate" in proc.stderr and "within [1, 100000]" in proc.stderr
