"""The replayer over a real DDS graph (separate processes, private domains)."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from rollwing_ros.bag.reader import read_bag
from rollwing_ros.interfaces.stamps import header_seconds
from rollwing_ros.ros.graph import Graph, fresh_domain_id
from rollwing_ros.ros.launch import NodeProcess, NodeSpec

pytestmark = pytest.mark.ros
REF = Path(__file__).resolve().parents[2] / "bags" / "reference" / "ref_r0_flexible"


def test_replay_gives_same_messages_in_order_with_timing_and_qos(tmp_path: Path) -> None:
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from rollwing_msgs.msg import SweepResult, TunnelState

    bag = read_bag(REF, ["/tunnel/state"])
    recorded = bag.topic("/tunnel/state")
    log0 = recorded[0][0]
    expected = [(t, header_seconds(m)) for t, m in recorded if t - log0 <= 6e9]
    domain = fresh_domain_id()
    with Graph(domain) as g:
        got: list[tuple[float, float]] = []
        g.node.create_subscription(
            TunnelState,
            "/tunnel/state",
            lambda m: got.append((time.monotonic(), header_seconds(m))),
            QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT),
        )
        latched = g.collect(
            SweepResult,
            "/sweep/result",
            QoSProfile(
                depth=1,
                reliability=ReliabilityPolicy.RELIABLE,
                durability=DurabilityPolicy.TRANSIENT_LOCAL,
            ),
        )
        play = NodeProcess(
            NodeSpec(
                "rollwing_ros.replay",
                arguments=(
                    str(REF),
                    "--topics",
                    "/tunnel/state",
                    "/sweep/result",
                    "--duration",
                    "6",
                    "--wait-for-subscribers",
                    "10",
                ),
            ),
            domain_id=domain,
            log_path=str(tmp_path / "replay.log"),
        ).start()
        try:
            assert g.spin_until(lambda: len(got) > 0, 30.0), play.log()
            info = g.node.get_publishers_info_by_topic("/tunnel/state")
            assert g.spin_until(lambda: len(got) >= len(expected) or not play.alive(), 30.0)
            g.spin_for(0.5)
        finally:
            play.stop()
    assert [s for _, s in got] == [s for _, s in expected], play.log()
    assert info and info[0].qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
    # Timing: elapsed time at each message against the bag's, within 5 % of the span.
    arr = np.array([a for a, _ in got]) - got[0][0]
    rec_t = (np.array([t for t, _ in expected]) - expected[0][0]) * 1e-9
    span = rec_t[-1]
    assert arr[-1] == pytest.approx(span, rel=0.05)
    assert np.percentile(np.abs(arr - rec_t), 95) < 0.05 * span
    assert latched == []  # /sweep/result lies beyond the first 6 s of the bag
