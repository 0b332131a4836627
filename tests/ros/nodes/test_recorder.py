"""The recorder over a real DDS graph (separate processes, private domains)."""

from __future__ import annotations

import os
import signal
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from rollwing_ros.bag.r30a import r30a_roll_rates
from rollwing_ros.bag.reader import read_bag
from rollwing_ros.ros.jobs.experiment import recorder, twin
from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec

pytestmark = pytest.mark.ros
REF = Path(__file__).resolve().parents[3] / "bags" / "reference" / "ref_r0_flexible"


@pytest.mark.parametrize("stream", ["samples", "blocks"])
def test_nothing_lost_at_1khz_for_60_s_of_sim_time(tmp_path: Path, stream: str) -> None:
    """As fast as the twin goes, per-sample /r30a or /r30a/block: every sample is in the bag, in
    order. No rate is tuned: the recorder's credit holds the twin to its pace
    (rollwing_ros.ros.plumbing.flow)."""
    from rollwing_msgs.msg import TunnelCommand
    from rosgraph_msgs.msg import Clock

    domain = fresh_domain_id()
    bag = tmp_path / "lossless"
    sim = NodeProcess(
        # one command holds the tunnel for the whole run
        twin({"safety.command_timeout": 0.0, "r30a_stream": stream}),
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
            topic = "/r30a" if stream == "samples" else "/r30a/block"
            assert g.spin_until(lambda: g.node.count_subscribers(topic) >= 1, 20.0), rec.log()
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
    data = read_bag(bag, ["/r30a", "/r30a/block", "/tunnel/command"])
    assert not data.problems
    stamps, _ = r30a_roll_rates(data)
    assert len(data.topic(topic)) == len(data.topic("/r30a")) + len(data.topic("/r30a/block"))
    span = stamps[-1] - stamps[0]
    assert span > 60.0
    # Every sample between the first and the last recorded one is there, in order.
    steps = np.round(np.diff(stamps) * 1000.0).astype(int)
    assert np.all(steps == 1), f"gaps: {np.unique(steps, return_counts=True)}"
    assert len(stamps) == round(span * 1000.0) + 1
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["custom_data"][f"rollwing.lost{topic}"] == "0"
    names = {t["topic_metadata"]["name"] for t in meta["topics_with_message_count"]}
    assert {
        topic,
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


@contextmanager
def _recording(tmp_path: Path, name: str) -> Iterator[tuple[Graph, NodeProcess, Path, Any]]:
    """A twin running as fast as it can (reliable sensors, as the experiment runs it) and a
    recorder of everything; yields (graph, recorder process, bag, reported counts by topic)."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.qos import QoSProfile
    from rollwing_msgs.msg import TunnelCommand

    domain = fresh_domain_id()
    bag = tmp_path / name
    sim = NodeProcess(
        twin({"safety.command_timeout": 0.0, "time_scale": 0.0}),
        domain_id=domain,
        log_path=str(tmp_path / "sim.log"),
    ).start()
    rec = NodeProcess(recorder(bag), domain_id=domain, log_path=str(tmp_path / "rec.log")).start()
    try:
        with Graph(domain) as g:
            diag = g.collect(DiagnosticArray, "/diagnostics", QoSProfile(depth=100))
            reported = _reported(diag)
            # (as fast as possible the R30A channel goes out as blocks)
            assert g.spin_until(lambda: reported().get("/r30a/block", 0) > 0, 30.0), rec.log()
            g.send("/tunnel/command", TunnelCommand(airspeed_setpoint=15.0))
            yield g, rec, bag, reported
    finally:
        sim.stop()
        rec.stop()


def _reported(diag: list[Any]) -> Any:

    def reported() -> dict[str, int]:
        """What the recorder last said is in its bag, by topic."""
        out: dict[str, int] = {}
        for m in diag:
            for st in m.status:
                if st.name == "rollwing_recorder":
                    for kv in st.values:
                        if kv.key.startswith("received "):
                            out[kv.key[9:]] = max(out.get(kv.key[9:], 0), int(kv.value))
        return out

    return reported


@pytest.mark.parametrize("seed", [11, 12, 13])
def test_sigkill_at_a_random_moment_loses_nothing_reported(tmp_path: Path, seed: int) -> None:
    """SIGKILL the recorder at a random moment: every message it reported as received is in the
    recovered bag, metadata.yaml is within one chunk of it, and rosbags and mcap read it."""
    import random

    from mcap.reader import make_reader
    from rosbags.highlevel import AnyReader

    from rollwing_ros.bag.__main__ import main as bag_tool
    from rollwing_ros.bag.salvage import scan

    with _recording(tmp_path, "killed") as (g, rec, bag, reported):
        g.spin_for(random.Random(seed).uniform(1.0, 6.0))
        said = reported()
        assert rec.proc is not None
        os.kill(rec.proc.pid, signal.SIGKILL)
        rec.proc.wait()
    out = tmp_path / "recovered"
    assert bag_tool(["recover", str(bag), str(out)]) == 1  # the open chunk was cut off
    got = {t: len(v) for t, v in read_bag(out).messages.items()}
    short = {t: (n, got.get(t, 0)) for t, n in said.items() if got.get(t, 0) < n}
    assert not short, f"reported, then lost (reported, recovered): {short}"
    killed = scan(bag / "killed_0.mcap")
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    total = sum(got.values())
    assert total == len(killed.messages)
    assert 0 <= total - meta["message_count"] <= max(killed.chunk_messages)
    with AnyReader([out]) as r:
        assert sum(c.msgcount for c in r.connections) == total
    with open(out / "recovered_0.mcap", "rb") as f:
        assert sum(1 for _ in make_reader(f).iter_messages()) == total
    print(
        f"\nseed {seed}: reported {said.get('/r30a/block')} /r30a/block before the kill, recovered "
        f"{got.get('/r30a/block')}; metadata.yaml {meta['message_count']} of {total} messages "
        f"(chunks of at most {max(killed.chunk_messages)})"
    )


def test_sigterm_finalises_the_bag_and_says_so(tmp_path: Path) -> None:
    from mcap.reader import make_reader

    from rollwing_ros.bag.salvage import scan

    with _recording(tmp_path, "terminated") as (g, rec, bag, _reported_counts):
        g.spin_for(2.0)
        assert rec.proc is not None
        rec.proc.send_signal(signal.SIGTERM)
        assert rec.proc.wait(timeout=20) == 128 + signal.SIGTERM
    sc = scan(bag / "terminated_0.mcap")
    assert sc.intact
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["message_count"] == len(sc.messages) > 1000
    assert int(meta["custom_data"]["rollwing.received/r30a/block"]) == sum(
        1 for m in sc.messages if sc.topic_of(m) == "/r30a/block"
    )
    with open(bag / "terminated_0.mcap", "rb") as f:
        assert make_reader(f).get_summary() is not None
    assert "stopped by SIGTERM" in rec.log()


def test_recorder_splits_files_as_rosbag2_names_it(tmp_path: Path) -> None:
    from rosbags.highlevel import AnyReader

    domain = fresh_domain_id()
    bag = tmp_path / "split"
    sim = NodeProcess(
        twin({"safety.command_timeout": 0.0, "time_scale": 1.0}), domain_id=domain
    ).start()
    rec = NodeProcess(
        NodeSpec(
            "rollwing_ros.recorder",
            arguments=("--output", str(bag), "--max-bag-duration", "1.5"),
        ),
        domain_id=domain,
        log_path=str(tmp_path / "rec.log"),
    ).start()
    try:
        time.sleep(8.0)
    finally:
        rec.stop()
        sim.stop()
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    files = meta["relative_file_paths"]
    assert len(files) >= 2 and files[0] == "split_0.mcap", rec.log()
    assert sum(f["message_count"] for f in meta["files"]) == meta["message_count"]
    with AnyReader([bag]) as r:
        assert sum(c.msgcount for c in r.connections) == meta["message_count"]
    assert not read_bag(bag).problems


def test_bad_recorder_options_exit_2(tmp_path: Path) -> None:
    rec = NodeProcess(
        NodeSpec(
            "rollwing_ros.recorder",
            arguments=("--output", str(tmp_path / "x"), "--max-bag-size", "-3"),
        ),
        domain_id=fresh_domain_id(),
        log_path=str(tmp_path / "rec.log"),
    ).start()
    assert rec.proc is not None
    assert rec.proc.wait(timeout=30) == 2
    assert "max_bag_size must be finite and >= 0" in rec.log()
    assert "Traceback" not in rec.log()


def test_recorder_reports_what_is_in_the_bag_on_diagnostics(tmp_path: Path) -> None:
    """A latched message published before the recorder starts is recorded, and the recorder's
    /diagnostics say so (the experiment waits for this before it stops the publishers)."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.qos import QoSProfile
    from std_msgs.msg import String

    from rollwing_ros.ros.plumbing.qos import LATCHED
    from rollwing_ros.ros.plumbing.recorded import recorded_count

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

    from rollwing_ros.ros.plumbing.qos import RELIABLE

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
