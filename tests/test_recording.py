"""Recorder and replay over a real DDS graph (separate processes, private domains)."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from rollwing_ros.bag.reader import read_bag
from rollwing_ros.launcher import NodeProcess
from rollwing_ros.participant import Graph, fresh_domain_id

pytestmark = pytest.mark.ros
REF = Path(__file__).resolve().parent.parent / "bags" / "reference" / "ref_r0_flexible"


def _stamp(m) -> float:
    return m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec


def test_nothing_lost_at_1khz_for_60_s_of_sim_time(tmp_path: Path) -> None:
    from rollwing_msgs.msg import TunnelCommand
    from rosgraph_msgs.msg import Clock

    domain = fresh_domain_id()
    bag = tmp_path / "lossless"
    sim = NodeProcess(
        "rollwing_ros.sim_node",
        [
            "--ros-args",
            "-p",
            "own_clock:=true",
            "-p",
            "time_scale:=1.0",
            "-p",
            "reliable_sensors:=true",
        ],
        domain_id=domain,
        log_path=str(tmp_path / "sim.log"),
    ).start()
    rec = NodeProcess(
        "rollwing_ros.recorder",
        ["--output", str(bag)],
        domain_id=domain,
        log_path=str(tmp_path / "rec.log"),
    ).start()
    try:
        with Graph(domain) as g:
            clock = g.collect(Clock, "/clock", 10)
            assert g.spin_until(lambda: g.node.count_subscribers("/r30a") >= 1, 20.0), rec.log()
            g.spin_for(1.0)
            g.send("/tunnel/command", TunnelCommand(airspeed_setpoint=15.0))
            from rollwing_ros.experiment import set_time_scale

            set_time_scale(g, 0.0)  # as fast as the twin can: well above 1 kHz of wall time
            t0 = clock[-1].clock.sec if clock else 0
            w0 = time.monotonic()
            assert g.spin_until(lambda: clock and clock[-1].clock.sec > t0 + 62, 120.0)
            wall = time.monotonic() - w0
        sim.stop()
        time.sleep(0.5)
    finally:
        sim.stop()
        rec.stop()
    data = read_bag(bag, ["/r30a", "/tunnel/command"])
    assert not data.problems
    stamps = np.array([_stamp(m) for _, m in data.topic("/r30a")])
    span = stamps[-1] - stamps[0]
    assert span > 60.0
    # Every sample between the first and the last recorded one is there, in order.
    steps = np.round(np.diff(stamps) * 1000.0).astype(int)
    assert np.all(steps == 1), f"gaps: {np.unique(steps, return_counts=True)}"
    assert len(stamps) == round(span * 1000.0) + 1
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["custom_data"]["rollwing.lost/r30a"] == "0"
    names = {t["topic_metadata"]["name"] for t in meta["topics_with_message_count"]}
    assert {
        "/r30a",
        "/tunnel/state",
        "/wing/state",
        "/clock",
        "/diagnostics",
        "/tunnel/command",
    } <= names
    print(
        f"\n{len(stamps)} R30A samples over {span:.1f} s of sim time recorded in {wall:.1f} s of wall time: "
        f"{len(stamps) / wall:.0f} messages/s, none lost"
    )


def test_sigkill_leaves_completed_chunks_readable(tmp_path: Path) -> None:
    domain = fresh_domain_id()
    bag = tmp_path / "killed"
    sim = NodeProcess(
        "rollwing_ros.sim_node",
        ["--ros-args", "-p", "own_clock:=true", "-p", "time_scale:=5.0"],
        domain_id=domain,
    ).start()
    rec = NodeProcess("rollwing_ros.recorder", ["--output", str(bag)], domain_id=domain).start()
    try:
        time.sleep(6.0)
        assert rec.proc is not None
        os.kill(rec.proc.pid, signal.SIGKILL)
        rec.proc.wait()
    finally:
        sim.stop()
    data = read_bag(bag, ["/r30a"])
    assert data.problems and "summary" in data.problems[0].problem
    assert len(data.topic("/r30a")) > 1000


def test_replay_gives_same_messages_in_order_with_timing_and_qos(tmp_path: Path) -> None:
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from rollwing_msgs.msg import SweepResult, TunnelState

    bag = read_bag(REF, ["/tunnel/state"])
    recorded = bag.topic("/tunnel/state")
    log0 = recorded[0][0]
    expected = [(t, _stamp(m)) for t, m in recorded if t - log0 <= 6e9]
    domain = fresh_domain_id()
    with Graph(domain) as g:
        got: list[tuple[float, float]] = []
        g.node.create_subscription(
            TunnelState,
            "/tunnel/state",
            lambda m: got.append((time.monotonic(), _stamp(m))),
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
            "rollwing_ros.replay",
            [
                str(REF),
                "--topics",
                "/tunnel/state",
                "/sweep/result",
                "--duration",
                "6",
                "--wait-for-subscribers",
                "10",
            ],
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


def test_recorder_reports_what_is_in_the_bag_on_diagnostics(tmp_path: Path) -> None:
    """A latched message published before the recorder starts is recorded, and the recorder's
    /diagnostics say so (the experiment waits for this before it stops the publishers)."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.qos import QoSProfile
    from std_msgs.msg import String

    from rollwing_ros.nodes.qos import LATCHED
    from rollwing_ros.recorder import recorded_count

    domain = fresh_domain_id()
    bag = tmp_path / "latched"
    rec = NodeProcess("rollwing_ros.recorder", ["--output", str(bag)], domain_id=domain)
    with Graph(domain) as g:
        pub = g.node.create_publisher(String, "/latched_note", LATCHED)
        pub.publish(String(data="before the recorder"))
        diag = g.collect(DiagnosticArray, "/diagnostics", QoSProfile(depth=50))
        try:
            rec.start()

            def counted() -> int:
                return max(
                    (n for m in diag if (n := recorded_count(m, "/latched_note")) is not None),
                    default=0,
                )

            assert g.spin_until(lambda: counted() >= 1, 30.0)
            assert counted() == 1
        finally:
            rec.stop()
    data = read_bag(bag, ["/latched_note"])
    assert [m.data for _, m in data.topic("/latched_note")] == ["before the recorder"]


def test_losses_on_a_topic_with_two_publishers_are_not_guessed(tmp_path: Path) -> None:
    """rclpy gives each message its publisher's sequence number but not the publisher: with two
    publishers on a topic the recorder cannot count losses, and says so instead of a number."""
    from std_msgs.msg import String

    from rollwing_ros.nodes.qos import RELIABLE

    domain = fresh_domain_id()
    bag = tmp_path / "two"
    rec = NodeProcess("rollwing_ros.recorder", ["--output", str(bag)], domain_id=domain)
    with Graph(domain) as g:
        pubs = [g.node.create_publisher(String, "/twice", RELIABLE) for _ in range(2)]
        try:
            rec.start()
            assert g.spin_until(lambda: all(p.get_subscription_count() > 0 for p in pubs), 30.0)
            for k in range(20):
                for i, p in enumerate(pubs):
                    p.publish(String(data=f"{i}:{k}"))
                g.spin_for(0.01)
            g.spin_for(1.0)
        finally:
            rec.stop()
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["custom_data"]["rollwing.received/twice"] == "40"
    assert meta["custom_data"]["rollwing.lost/twice"] == "n/a (2 publishers)"
    data = read_bag(bag, ["/twice"])
    assert sorted(m.data for _, m in data.topic("/twice")) == sorted(
        f"{i}:{k}" for i in range(2) for k in range(20)
    )
