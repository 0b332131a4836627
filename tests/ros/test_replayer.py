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


def replay(tmp_path: Path, domain: int, bag: Path, *args: str) -> NodeProcess:
    """The replay command on ``bag``, waiting up to 10 s for subscribers, logging to tmp_path."""
    return NodeProcess(
        NodeSpec(
            "rollwing_ros.replay", arguments=(str(bag), *args, "--wait-for-subscribers", "10")
        ),
        domain_id=domain,
        log_path=str(tmp_path / "replay.log"),
    ).start()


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
        play = replay(
            tmp_path, domain, REF, "--topics", "/tunnel/state", "/sweep/result", "--duration", "6"
        )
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
    # never faster than recorded; the last message may arrive late when the machine is busy (the
    # receiver shares the cores), so its bound is loose and the 95th percentile carries the check
    assert span * 0.95 <= arr[-1] <= span + 1.0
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
    """No traceback: the intact /diagnostics messages are played (from after the damage too),
    the skipped bytes are named, and the exit code is 1."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.qos import QoSProfile

    from rollwing_ros.bag.salvage import scan_bag

    bag = _damaged(tmp_path, how)
    (sc,) = list(scan_bag(bag))
    expected = [m.log_time for m in sc.messages if sc.topic_of(m) == "/diagnostics"]
    domain = fresh_domain_id()
    with Graph(domain) as g:
        got = g.collect(DiagnosticArray, "/diagnostics", QoSProfile(depth=1000))
        play = replay(tmp_path, domain, bag, "--topics", "/diagnostics", "--rate", "10")
        code = _finish(g, play)
    log = play.log()
    assert code == 1, log
    assert "Traceback" not in log
    assert "skipped" in log or "nothing to play" in log
    assert len(got) == len(expected)
    full = sum(1 for _ in read_bag(REF, ["/diagnostics"]).topic("/diagnostics"))
    if how == "damaged":  # every chunk but one: the last diagnostics (after the damage) too
        assert 0 < full - len(expected) <= 3
    if how == "empty":
        assert "nothing to play" in log and "the file is empty" in log


def _finish(g: Graph, play: NodeProcess) -> int:
    """Spin until the replay has ended (60 s at most); its exit code."""
    assert play.proc is not None
    try:
        deadline = time.monotonic() + 60.0
        while play.alive() and time.monotonic() < deadline:
            g.spin_for(0.1)
        g.spin_for(0.5)
        return play.proc.wait(timeout=5)
    finally:
        play.stop()


def test_a_topic_recorded_with_another_definition_is_not_played(tmp_path: Path) -> None:
    """The reference bags' /sweep/status predates its 'reason' field: playing its bytes as the
    installed type would decode garbage, so it is skipped by name (exit 1); /diagnostics plays."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.qos import QoSProfile

    domain = fresh_domain_id()
    with Graph(domain) as g:
        got = g.collect(DiagnosticArray, "/diagnostics", QoSProfile(depth=1000))
        args = ("--topics", "/sweep/status", "/diagnostics", "--rate", "10")
        code = _finish(g, replay(tmp_path, domain, REF, *args))
    log = (tmp_path / "replay.log").read_text()
    assert code == 1
    assert "/sweep/status: not played, recorded with another definition" in log
    assert len(got) == len(read_bag(REF, ["/diagnostics"]).topic("/diagnostics"))


def test_replay_of_no_bag_exits_2(tmp_path: Path) -> None:
    play = NodeProcess(
        NodeSpec("rollwing_ros.replay", arguments=(str(tmp_path / "nope"),)),
        domain_id=fresh_domain_id(),
        log_path=str(tmp_path / "replay.log"),
    ).start()
    assert play.proc is not None
    assert play.proc.wait(timeout=30) == 2
    assert "no such bag" in play.log() and "Traceback" not in play.log()
