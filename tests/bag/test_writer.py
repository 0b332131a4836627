"""Bags as the recorder writes them (rosbag2 layout, MCAP), read by independent readers:
rosbags and mcap with mcap_ros2. No ROS graph needed."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from rclpy.serialization import serialize_message
from std_msgs.msg import String

from rollwing_ros.bag.writer import BagWriter
from rollwing_ros.interfaces.qos import profile_dict

REF = Path(__file__).resolve().parents[2] / "bags" / "reference"
BAGS = sorted(p for p in REF.iterdir() if p.is_dir() and not p.name.startswith("."))
TOPICS = {
    "/r30a": "rollwing_msgs/msg/R30AChannel",
    "/r30a/block": "rollwing_msgs/msg/R30ABlock",
    "/rig/description": "std_msgs/msg/String",
    "/safety/status": "rollwing_msgs/msg/SafetyStatus",
    "/tunnel/state": "rollwing_msgs/msg/TunnelState",
    "/wing/state": "rollwing_msgs/msg/WingState",
    "/sweep/result": "rollwing_msgs/msg/SweepResult",
    "/sweep/status": "rollwing_msgs/msg/SweepStatus",
    "/clock": "rosgraph_msgs/msg/Clock",
    "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
    "/tunnel/command": "rollwing_msgs/msg/TunnelCommand",
    "/surfaces/command": "rollwing_msgs/msg/SurfaceCommand",
}


def test_three_reference_bags() -> None:
    assert [b.name for b in BAGS] == ["ref_r-1_flexible", "ref_r0_flexible", "ref_r1_flexible"]


@pytest.mark.parametrize("bag", BAGS, ids=lambda b: b.name)
def test_rosbags_reads_directory_and_bare_mcap(bag: Path) -> None:
    from rosbags.highlevel import AnyReader

    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    counts = {
        t["topic_metadata"]["name"]: t["message_count"] for t in meta["topics_with_message_count"]
    }
    for path in (bag, bag / f"{bag.name}_0.mcap"):
        with AnyReader([path]) as r:
            types = {c.topic: c.msgtype for c in r.connections}
            assert types == TOPICS
            assert {c.topic: c.msgcount for c in r.connections} == counts
            conn = next(c for c in r.connections if c.topic == "/sweep/result")
            ((_, _, raw),) = list(r.messages(connections=[conn]))
            result = r.deserialize(raw, conn.msgtype)
            assert len(result.points) > 40
    assert meta["message_count"] == sum(counts.values())


@pytest.mark.parametrize("bag", BAGS[:1], ids=lambda b: b.name)
def test_mcap_ros2_reads_with_qos_and_hash(bag: Path) -> None:
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    with open(bag / f"{bag.name}_0.mcap", "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert reader.get_header().profile == "ros2"
        assert {s.encoding for s in summary.schemas.values()} == {"ros2msg"}
        for ch in summary.channels.values():
            assert ch.message_encoding == "cdr"
            assert ch.metadata["topic_type_hash"].startswith("RIHS01_")
            assert yaml.safe_load(ch.metadata["offered_qos_profiles"])[0]["reliability"] in (
                "reliable",
                "best_effort",
            )
        latched = next(ch for ch in summary.channels.values() if ch.topic == "/sweep/result")
        assert (
            yaml.safe_load(latched.metadata["offered_qos_profiles"])[0]["durability"]
            == "transient_local"
        )
        assert any(m.name == "rosbag2" for m in reader.iter_metadata())
        n = sum(1 for _ in reader.iter_decoded_messages(topics=["/wing/state"]))
        assert (
            n
            == summary.statistics.channel_message_counts[
                next(c.id for c in summary.channels.values() if c.topic == "/wing/state")
            ]
        )


def test_a_written_bag_reads_back_with_rosbags(tmp_path: Path) -> None:
    from rosbags.highlevel import AnyReader

    with BagWriter(tmp_path / "small") as w:
        info = w.add_topic("/note", "std_msgs/msg/String", [profile_dict("reliable", "volatile")])
        for k in range(5):
            w.write(info, bytes(serialize_message(String(data=f"n{k}"))), 1000 + k, 1000 + k)
    meta = yaml.safe_load((tmp_path / "small" / "metadata.yaml").read_text())
    assert meta["rosbag2_bagfile_information"]["message_count"] == 5
    with AnyReader([tmp_path / "small"]) as r:
        got = [r.deserialize(raw, c.msgtype).data for c, _, raw in r.messages()]
    assert got == [f"n{k}" for k in range(5)]


def test_a_bag_directory_is_never_overwritten(tmp_path: Path) -> None:
    (tmp_path / "taken").mkdir()
    (tmp_path / "taken" / "x").write_text("")
    with pytest.raises(FileExistsError, match="not empty"):
        BagWriter(tmp_path / "taken")


def _note(k: int) -> bytes:
    return bytes(serialize_message(String(data=f"n{k}")))


def test_chunks_close_on_log_time_and_report_only_what_is_closed(tmp_path: Path) -> None:
    """A chunk closes after max_chunk_duration of log time; ``flushed`` counts only closed chunks,
    and metadata.yaml (rewritten at each close) says what they hold."""
    w = BagWriter(tmp_path / "timed", max_chunk_duration=0.5)
    info = w.add_topic("/note", "std_msgs/msg/String", [profile_dict("reliable", "volatile")])
    for k in range(10):  # 10 messages 0.1 s apart
        w.write(info, _note(k), 1_000_000_000 + k * 100_000_000, 0)
    # closed at the 6th message (0.5 s after the first) and not since
    assert (info.count, info.flushed) == (10, 5)
    meta = yaml.safe_load((tmp_path / "timed" / "metadata.yaml").read_text())
    assert meta["rosbag2_bagfile_information"]["message_count"] == 5
    assert not w.tick(1_000_000_000 + 900_000_000)  # the open chunk began at 0.5 s
    assert w.tick(1_000_000_000 + 1_000_000_000)  # ... and holds 0.5 s by 1.0 s
    assert info.flushed == 10
    w.close()


def test_a_bag_splits_into_complete_files_listed_in_metadata(tmp_path: Path) -> None:
    from mcap.reader import make_reader
    from rosbags.highlevel import AnyReader

    with BagWriter(tmp_path / "split", max_bag_duration=1.0) as w:
        info = w.add_topic("/note", "std_msgs/msg/String", [profile_dict("reliable", "volatile")])
        for k in range(25):  # 2.4 s of log time: three files of 1 s
            w.write(info, _note(k), 1_000_000_000 + k * 100_000_000, 0)
    meta = yaml.safe_load((tmp_path / "split" / "metadata.yaml").read_text())
    bag = meta["rosbag2_bagfile_information"]
    assert bag["relative_file_paths"] == ["split_0.mcap", "split_1.mcap", "split_2.mcap"]
    assert [f["message_count"] for f in bag["files"]] == [10, 10, 5]
    assert bag["message_count"] == 25
    for f in bag["relative_file_paths"]:  # each file complete: summary, statistics
        with open(tmp_path / "split" / f, "rb") as fh:
            assert make_reader(fh).get_summary().statistics.message_count > 0
    with AnyReader([tmp_path / "split"]) as r:
        got = [r.deserialize(raw, c.msgtype).data for c, _, raw in r.messages()]
    assert got == [f"n{k}" for k in range(25)]


def test_split_by_size(tmp_path: Path) -> None:
    with BagWriter(tmp_path / "big", max_bag_size=2000, max_chunk_duration=0.0) as w:
        info = w.add_topic("/note", "std_msgs/msg/String", [profile_dict("reliable", "volatile")])
        for k in range(200):
            w.write(info, _note(k), 1_000_000_000 + k, 0)
    files = sorted((tmp_path / "big").glob("*.mcap"))
    assert len(files) > 2
    from rollwing_ros.bag.reader import read_bag

    got = [m.data for _, m in read_bag(tmp_path / "big").topic("/note")]
    assert got == [f"n{k}" for k in range(200)]


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"max_chunk_duration": -1.0}, "max_chunk_duration"),
        ({"max_bag_size": -5}, "max_bag_size"),
        ({"max_bag_duration": float("nan")}, "max_bag_duration"),
        ({"compression": "gzip"}, "compression"),
    ],
)
def test_bad_writer_options_are_refused(tmp_path: Path, kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        BagWriter(tmp_path / "bad", **kwargs)


@pytest.mark.parametrize("bag", BAGS, ids=lambda b: b.name)
def test_reference_bags_carry_the_installed_definitions(bag: Path) -> None:
    """Issue 26: the shipped bags replayed with exit 1 because their topics were recorded with
    older definitions, which the replayer will not play. Every schema in them must have the
    field layout of the installed interface of its type (the replayer's own check)."""
    from rollwing_ros.bag.salvage import scan_bag
    from rollwing_ros.interfaces.definitions import full_definition, layout

    stale = [
        schema.name
        for scan in scan_bag(bag)
        for schema in scan.schemas.values()
        if layout(schema.data.decode()) != layout(full_definition(schema.name))
    ]
    assert stale == [], f"{bag.name}: re-record it (bags/README.md): {stale}"
