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


def _damaged(tmp_path: Path, how: str) -> Path:
    """A copy of the reference bag, damaged: 4 KB of random bytes in a chunk a third of the way
    in, truncated at half its length, or empty."""
    import random
    import shutil

    from mcap.reader import make_reader

    bag = tmp_path / how
    shutil.copytree(REF, bag)
    f = bag / f"{REF.name}_0.mcap"
    data = bytearray(f.read_bytes())
    if how == "damaged":
        with open(f, "rb") as fh:
            chunks = make_reader(fh).get_summary().chunk_indexes
        at = chunks[len(chunks) // 3].chunk_start_offset + 500
        data[at : at + 4096] = random.Random(3).randbytes(4096)
    elif how == "truncated":
        data = data[: len(data) // 2]
    else:
        data = bytearray()
    f.write_bytes(bytes(data))
    return bag


@pytest.mark.parametrize("how", ["damaged", "truncated", "empty"])
def test_a_damaged_bag_plays_what_is_intact_and_says_what_was_skipped(
    tmp_path: Path, how: str
) -> None:
    """No traceback: the intact /sweep/status messages are played (from after the damage too),
    the skipped bytes are named, and the exit code is 1."""
    from rclpy.qos import QoSProfile
    from rollwing_msgs.msg import SweepStatus

    from rollwing_ros.bag.salvage import scan_bag

    bag = _damaged(tmp_path, how)
    (sc,) = list(scan_bag(bag))
    expected = sum(1 for m in sc.messages if sc.topic_of(m) == "/sweep/status")
    domain = fresh_domain_id()
    with Graph(domain) as g:
        got = g.collect(SweepStatus, "/sweep/status", QoSProfile(depth=1000))
        play = NodeProcess(
            NodeSpec(
                "rollwing_ros.replay",
                arguments=(
                    str(bag),
                    "--topics",
                    "/sweep/status",
                    "--rate",
                    "50",
                    "--wait-for-subscribers",
                    "10",
                ),
            ),
            domain_id=domain,
            log_path=str(tmp_path / "replay.log"),
        ).start()
        try:
            assert play.proc is not None
            deadline = time.monotonic() + 60.0
            while play.alive() and time.monotonic() < deadline:
                g.spin_for(0.1)
            g.spin_for(0.5)
            code = play.proc.wait(timeout=5)
        finally:
            play.stop()
    log = play.log()
    assert code == 1, log
    assert "Traceback" not in log
    assert "skipped" in log or "nothing to play" in log
    assert len(got) == expected
    if how == "damaged":  # every chunk but one: most of the statuses, the last ones included
        assert expected > 100 and got[-1].phase == "done"
    if how == "empty":
        assert "nothing to play" in log and "the file is empty" in log


def test_replay_of_no_bag_exits_2(tmp_path: Path) -> None:
    play = NodeProcess(
        NodeSpec("rollwing_ros.replay", arguments=(str(tmp_path / "nope"),)),
        domain_id=fresh_domain_id(),
        log_path=str(tmp_path / "replay.log"),
    ).start()
    assert play.proc is not None
    assert play.proc.wait(timeout=30) == 2
    assert "no such bag" in play.log() and "Traceback" not in play.log()
