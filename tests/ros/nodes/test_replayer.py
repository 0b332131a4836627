"""The replayer over a real DDS graph (separate processes, private domains)."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from rollwing_ros.bag.reader import read_bag
from rollwing_ros.interfaces.stamps import header_seconds
from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec

pytestmark = pytest.mark.ros
REF = Path(__file__).resolve().parents[3] / "bags" / "reference" / "ref_r0_flexible"
#: The reference bag as recorded before issue 26, with an older SweepStatus (kept as a fixture:
#: bags/reference is re-recorded with the current definitions; tests/fixtures/old_definitions).
OLD_DEFINITIONS = (
    Path(__file__).resolve().parents[2] / "fixtures" / "old_definitions" / "ref_r0_flexible"
)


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
    """A copy of the old-definition reference bag (the fixture), damaged: 4 KB of random bytes in a chunk a third of the way
    in, truncated at half its length, or empty."""
    import random
    import shutil

    from mcap.reader import make_reader

    bag = tmp_path / how
    shutil.copytree(OLD_DEFINITIONS, bag)
    f = bag / f"{OLD_DEFINITIONS.name}_0.mcap"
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
    from bag.mcap_intact import intact_messages
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.qos import QoSProfile

    bag = _damaged(tmp_path, how)
    # What is intact, by the mcap library's own reader, not the package's scanner (which the
    # replayer reads through): a scanner bug shows as a difference.
    original = OLD_DEFINITIONS / f"{OLD_DEFINITIONS.name}_0.mcap"
    intact = intact_messages(bag / original.name, original)
    expected = [t for topic, t in intact if topic == "/diagnostics"]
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
    full = sum(1 for _ in read_bag(OLD_DEFINITIONS, ["/diagnostics"]).topic("/diagnostics"))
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
    """The old-definition bag's /sweep/status predates its 'reason' field: playing its bytes as
    the installed type would decode garbage, so it is skipped by name (exit 1); /diagnostics
    plays."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.qos import QoSProfile

    domain = fresh_domain_id()
    with Graph(domain) as g:
        got = g.collect(DiagnosticArray, "/diagnostics", QoSProfile(depth=1000))
        args = ("--topics", "/sweep/status", "/diagnostics", "--rate", "10")
        code = _finish(g, replay(tmp_path, domain, OLD_DEFINITIONS, *args))
    log = (tmp_path / "replay.log").read_text()
    assert code == 1
    assert "/sweep/status: not played, recorded with another definition" in log
    assert len(got) == len(read_bag(OLD_DEFINITIONS, ["/diagnostics"]).topic("/diagnostics"))


def test_replay_of_no_bag_exits_2(tmp_path: Path) -> None:
    play = NodeProcess(
        NodeSpec("rollwing_ros.replay", arguments=(str(tmp_path / "nope"),)),
        domain_id=fresh_domain_id(),
        log_path=str(tmp_path / "replay.log"),
    ).start()
    assert play.proc is not None
    assert play.proc.wait(timeout=30) == 2
    assert "no such bag" in play.log() and "Traceback" not in play.log()


def test_sample_times_spread_each_block_back_from_its_log_time() -> None:
    """A block's last sample at the block's log time, the others before it by their stamps at
    the recording's pace (at most real time), never before the previous block."""
    from rollwing_ros.ros.nodes.replayer import sample_times

    ms = 1_000_000
    stamps = np.arange(12, dtype=np.int64) * 10 * ms  # 4 blocks of 3 samples, 10 ms apart
    counts = np.array([3, 3, 3, 3])
    # real time: each block logged 30 ms after the one before: samples 10 ms apart, in order
    log = 5 * ms + np.array([20, 50, 80, 110]) * ms
    t = sample_times(log, counts, stamps)
    np.testing.assert_array_equal(t, stamps + 5 * ms)
    # four times faster than real time: 7.5 ms between blocks, samples 2.5 ms apart
    fast = np.array([0, 7_500_000, 15_000_000, 22_500_000])
    np.testing.assert_array_equal(np.diff(sample_times(fast, counts, stamps)), 2_500_000)
    # a pause before the third block: its samples at the real-time pace just before it
    paused = np.array([20, 50, 1000, 1030]) * ms
    t = sample_times(paused, counts, stamps)
    np.testing.assert_array_equal(t[6:9], np.array([980, 990, 1000]) * ms)
    # blocks at one log time: all their samples at once, in order
    t = sample_times(np.array([0, 0, 7 * ms, 7 * ms]), counts, stamps)
    assert np.all(np.diff(t) >= 0) and np.all(t[3:6] == 0) and t[-1] == 7 * ms
    # an empty block is no sample, and no knot
    t = sample_times(np.array([0, 1, 30 * ms]), np.array([3, 0, 3]), stamps[:6])
    np.testing.assert_array_equal(t[3:], np.array([10, 20, 30]) * ms)


def test_expand_serialises_every_sample_and_names_a_damaged_block() -> None:
    """expand, without a graph: each sample of the blocks as the R30AChannel rclpy reads back,
    in stamp order; a block that does not decode left out and said (the replay exits 1)."""
    from bag.r30a_bags import BLOCK, PERIOD, sweep
    from rclpy.serialization import deserialize_message
    from rollwing_msgs.msg import R30AChannel

    from rollwing_ros.interfaces.r30a_block import encode
    from rollwing_ros.ros.nodes.replayer import expand

    s = sweep()
    datas = [encode("r30a", int(s.stamp_ns[b * BLOCK]), PERIOD, s.block(b)) for b in range(4)]
    datas[2] = datas[2][:100]
    out = expand([(int(s.block_log_ns[b]), b, d) for b, d in enumerate(datas)])
    assert out.problem is not None and out.problem.startswith("/r30a/block: a block undecodable")
    keep = np.r_[0 : 2 * BLOCK, 3 * BLOCK : 4 * BLOCK]
    assert len(out.datas) == keep.size and out.largest == BLOCK
    assert np.all(np.diff(out.times) >= 0)
    assert out.index.tolist() == list(range(BLOCK)) * 3
    for j, i in enumerate(keep.tolist()):
        m = deserialize_message(out.datas[j], R30AChannel)
        assert m.header.stamp.sec * 10**9 + m.header.stamp.nanosec == s.stamp_ns[i]
        assert m.roll_rate == s.fields["roll_rate"][i] and m.status == s.fields["status"][i]


def test_expanded_blocks_reach_a_per_sample_subscriber_sample_by_sample(tmp_path: Path) -> None:
    """--expand-blocks: a bag of /r30a/block blocks from a twin four times faster than real
    time (tests/bag/r30a_bags.py) plays as per-sample /r30a: every sample, in stamp order, with
    its stamp to the nanosecond and its values, with the block topic's recorded QoS (reliable,
    transient local), over the span of the recording; no block is published."""
    from bag.r30a_bags import sweep, write_sweep
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from rollwing_msgs.msg import R30AChannel

    from rollwing_ros.interfaces.qos import profile_dict
    from rollwing_ros.ros.nodes.replayer import sample_times

    s = sweep(pace=0.25)
    latched = [profile_dict("reliable", "transient_local")]
    bag = write_sweep(tmp_path / "blocks", "blocks", s, qos=latched)
    n = s.stamp_ns.shape[0]
    domain = fresh_domain_id()
    with Graph(domain) as g:
        got: list[tuple[float, R30AChannel]] = []  # (publication time s, sample)
        g.node.create_subscription(
            R30AChannel,
            "/r30a",
            lambda m, info: got.append((info["source_timestamp"] * 1e-9, m)),
            QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE),
        )
        play = replay(tmp_path, domain, bag, "--expand-blocks", "--topics", "/r30a")
        try:
            assert g.spin_until(lambda: len(got) > 0, 30.0), play.log()
            info = g.node.get_publishers_info_by_topic("/r30a")
            blocks = g.node.get_publishers_info_by_topic("/r30a/block")
            assert g.spin_until(lambda: len(got) >= n or not play.alive(), 30.0)
            g.spin_for(0.3)
        finally:
            play.stop()
    assert len(got) == n, play.log()
    stamps = np.array([m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _, m in got])
    np.testing.assert_array_equal(stamps, s.stamp_ns)
    for name in ("output_voltage", "excitation_voltage", "adc_code", "angle", "roll_rate"):
        np.testing.assert_array_equal([getattr(m, name) for _, m in got], s.fields[name])
    assert [m.status for _, m in got] == s.fields["status"].tolist()
    assert {m.header.frame_id for _, m in got} == {"r30a"}
    assert blocks == [] and len(info) == 1
    assert info[0].qos_profile.reliability == ReliabilityPolicy.RELIABLE
    assert info[0].qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
    # each sample published at its own time (the source timestamps: what the replayer did, not
    # when this busy receiver got to it): the blocks' 1.9 s of log time, spread over it
    expected = sample_times(s.block_log_ns, np.full(s.blocks, 20), s.stamp_ns)
    rec_t = (expected - expected[0]) * 1e-9
    arr = np.array([a for a, _ in got]) - got[0][0]
    span = rec_t[-1]
    assert span * 0.95 <= arr[-1] <= span + 1.0
    assert np.percentile(np.abs(arr - rec_t), 95) < 0.05 * span


def test_without_expand_blocks_blocks_replay_as_blocks(tmp_path: Path) -> None:
    from bag.r30a_bags import sweep, write_sweep
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rollwing_msgs.msg import R30ABlock, R30AChannel

    s = sweep(pace=0.25)
    bag = write_sweep(tmp_path / "blocks", "blocks", s)
    domain = fresh_domain_id()
    with Graph(domain) as g:
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        blocks = g.collect(R30ABlock, "/r30a/block", qos)
        samples = g.collect(R30AChannel, "/r30a", qos)
        args = ("--topics", "/r30a/block", "/r30a", "--rate", "4")
        code = _finish(g, replay(tmp_path, domain, bag, *args))
    assert code == 0, (tmp_path / "replay.log").read_text()
    assert samples == [] and len(blocks) == s.blocks
    np.testing.assert_array_equal(np.asarray(blocks[7].roll_rate), s.block(7)["roll_rate"])
    assert blocks[7].header.stamp.nanosec == int(s.stamp_ns[7 * 20]) % 10**9
