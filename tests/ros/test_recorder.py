"""The recorder over a real DDS graph (separate processes, private domains)."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from rollwing_ros.bag.reader import read_bag
from rollwing_ros.interfaces.stamps import header_seconds
from rollwing_ros.ros.experiment import recorder, twin
from rollwing_ros.ros.graph import Graph, fresh_domain_id
from rollwing_ros.ros.launch import NodeProcess, NodeSpec

pytestmark = pytest.mark.ros
REF = Path(__file__).resolve().parents[2] / "bags" / "reference" / "ref_r0_flexible"


def test_nothing_lost_at_1khz_for_60_s_of_sim_time(tmp_path: Path) -> None:
    from rollwing_msgs.msg import TunnelCommand
    from rosgraph_msgs.msg import Clock

    domain = fresh_domain_id()
    bag = tmp_path / "lossless"
    sim = NodeProcess(
        twin({"safety.command_timeout": 0.0}),  # one command holds the tunnel for the whole run
        domain_id=domain,
        log_path=str(tmp_path / "sim.log"),
    ).start()
    rec = NodeProcess(
        recorder(bag),
        domain_id=domain,
        log_path=str(tmp_path / "rec.log"),
    ).start()
    try:
        with Graph(domain) as g:
            clock = g.collect(Clock, "/clock", 10)
            assert g.spin_until(lambda: g.node.count_subscribers("/r30a") >= 1, 20.0), rec.log()
            g.spin_for(1.0)
            g.send("/tunnel/command", TunnelCommand(airspeed_setpoint=15.0))
            assert (
                g.set_parameters("rollwing_sim", {"time_scale": 0.0}) == []
            )  # as fast as the twin can: well above 1 kHz of wall time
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
    stamps = np.array([header_seconds(m) for _, m in data.topic("/r30a")])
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
        NodeSpec("rollwing_ros.sim_node", parameters={"own_clock": True, "time_scale": 5.0}),
        domain_id=domain,
    ).start()
    rec = NodeProcess(recorder(bag), domain_id=domain).start()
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


def test_recorder_reports_what_is_in_the_bag_on_diagnostics(tmp_path: Path) -> None:
    """A latched message published before the recorder starts is recorded, and the recorder's
    /diagnostics say so (the experiment waits for this before it stops the publishers)."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.qos import QoSProfile
    from std_msgs.msg import String

    from rollwing_ros.ros.qos import LATCHED
    from rollwing_ros.ros.recorder import recorded_count

    domain = fresh_domain_id()
    bag = tmp_path / "latched"
    rec = NodeProcess(recorder(bag), domain_id=domain)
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

    from rollwing_ros.ros.qos import RELIABLE

    domain = fresh_domain_id()
    bag = tmp_path / "two"
    rec = NodeProcess(recorder(bag), domain_id=domain)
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
