"""The executor-free inboxes: the stamp sampler over a real graph (real rclpy, real DDS)."""

from __future__ import annotations

import pytest
from rollwing_msgs.msg import R30AChannel

from rollwing_ros.interfaces.stamps import to_time
from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
from rollwing_ros.ros.plumbing.inbox import StampSampler
from rollwing_ros.ros.plumbing.qos import SENSOR_RELIABLE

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


def _greedy(stamps: list[float], period: float) -> list[float]:
    """The rule per sample: keep a stamp at least ``period`` after the last kept one (follow a
    reset)."""
    out: list[float] = []
    last = -float("inf")
    for t in stamps:
        if t < last:
            last = -float("inf")
        if t - last >= period * (1.0 - 1e-6):
            out.append(t)
            last = t
    return out


def test_block_sampler_keeps_what_the_per_sample_rule_keeps() -> None:
    """Blocks of 1 kHz samples (rollwing_msgs/R30ABlock, 37 samples each, so the spacing runs
    across block boundaries), then a reset: the sampler keeps the same samples as the rule
    applied sample by sample, and the newest stamp it saw."""
    import numpy as np
    from rollwing_msgs.msg import R30ABlock

    from rollwing_ros.interfaces import r30a_block
    from rollwing_ros.ros.plumbing.inbox import R30ASampler

    n, size, fs = 1110, 37, 1000.0
    stamps_ns = [round(k * 1e6) for k in range(n)] + [round(k * 1e6) for k in range(370)]
    with Graph(fresh_domain_id()) as g:
        sampler = R30ASampler(g.node, 200.0)
        pub = g.node.create_publisher(R30ABlock, "/r30a/block", SENSOR_RELIABLE)
        assert g.spin_until(lambda: pub.get_subscription_count() > 0, 10.0)
        kept: list[tuple[float, float]] = []
        for i in range(0, len(stamps_ns), size):
            block = np.array(stamps_ns[i : i + size], dtype=np.int64)
            arrays = {name: np.zeros(len(block), dtype=dt) for name, dt in r30a_block.ARRAYS}
            arrays["roll_rate"] = block * 1e-9
            pub.publish(r30a_block.encode("r30a", int(block[0]), 1.0 / fs, arrays))
            kept += sampler.take()
        assert g.spin_until(lambda: (kept.extend(sampler.take()) or len(kept)) >= 222 + 74, 10.0)
        sampler.destroy()
    expected = _greedy([1e-9 * t for t in stamps_ns], 1.0 / 200.0)
    assert [t for t, _ in kept] == pytest.approx(expected, abs=1e-12)
    assert [w for _, w in kept] == pytest.approx(expected, abs=1e-12)
    assert sampler.newest_ns == max(stamps_ns)
