"""The salvaging scanner and the bag tools over damaged files: every intact chunk comes back,
only damaged bytes are skipped, independent readers read what recover writes. No ROS graph."""

from __future__ import annotations

import json
import os
import random
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader

from rollwing_ros.bag.__main__ import main as bag_tool
from rollwing_ros.bag.reader import read_bag
from rollwing_ros.bag.salvage import scan, scan_bag

#: The bag whose counts these tests know: the reference bag as recorded before issue 26, kept
#: verbatim as a fixture (bags/reference is re-recorded when the interfaces change).
REF = Path(__file__).resolve().parents[1] / "fixtures" / "old_definitions" / "ref_r0_flexible"
MCAP = REF / "ref_r0_flexible_0.mcap"


def chunk_indexes(path: Path) -> list:
    with open(path, "rb") as f:
        return list(make_reader(f).get_summary().chunk_indexes)


def damaged_copy(tmp_path: Path, offset: int, length: int = 4096, seed: int = 1) -> Path:
    bag = tmp_path / "damaged"
    shutil.copytree(REF, bag)
    f = bag / "damaged_0.mcap"
    (bag / MCAP.name).rename(f)
    data = bytearray(f.read_bytes())
    data[offset : offset + length] = random.Random(seed).randbytes(length)
    f.write_bytes(bytes(data))
    # metadata.yaml names the old file: a user's renamed bag; the reader finds the .mcap anyway
    return bag


def test_an_intact_bag_is_read_whole() -> None:
    (sc,) = list(scan_bag(REF))
    assert sc.intact and sc.chunks == len(chunk_indexes(MCAP))
    meta = yaml.safe_load((REF / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert len(sc.messages) == meta["message_count"]


@pytest.mark.parametrize("where", [0.25, 0.5, 0.75])
def test_four_kb_damaged_loses_only_the_damaged_chunk(tmp_path: Path, where: float) -> None:
    chunks = chunk_indexes(MCAP)
    target = chunks[int(len(chunks) * where)]
    bag = damaged_copy(tmp_path, target.chunk_start_offset + 100)
    (sc,) = list(scan_bag(bag))
    with open(MCAP, "rb") as f:
        reader = make_reader(f)
        total = sum(1 for _ in reader.iter_messages())
        lost = sum(
            1
            for _ in reader.iter_messages(
                start_time=target.message_start_time, ending_at=target.message_end_time
            )
        )
    assert sc.chunks == len(chunks) - 1
    # every message outside the damaged chunk's time span is back
    assert len(sc.messages) >= total - lost
    assert len(sc.skipped) == 1 and "chunk" in sc.skipped[0].reason
    assert sc.skipped[0].offset == target.chunk_start_offset


def test_recover_writes_a_bag_rosbags_and_mcap_read(tmp_path: Path) -> None:
    from rosbags.highlevel import AnyReader

    chunks = chunk_indexes(MCAP)
    bag = damaged_copy(tmp_path, chunks[len(chunks) // 2].chunk_start_offset + 300)
    out = tmp_path / "recovered"
    assert bag_tool(["recover", str(bag), str(out)]) == 1  # 1: something was skipped
    (sc,) = list(scan_bag(bag))
    with AnyReader([out]) as r:
        assert sum(c.msgcount for c in r.connections) == len(sc.messages)
        conn = next(c for c in r.connections if c.topic == "/sweep/result")
        assert len(list(r.messages(connections=[conn]))) == 1
    with open(out / "recovered_0.mcap", "rb") as f:
        reader = make_reader(f)
        assert sum(1 for _ in reader.iter_messages()) == len(sc.messages)
    meta = yaml.safe_load((out / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["message_count"] == len(sc.messages)
    assert "chunk" in meta["custom_data"]["rollwing.recovered_skipped"]
    # recovering a sound bag changes nothing
    again = tmp_path / "again"
    assert bag_tool(["recover", str(out), str(again)]) == 0
    assert bag_tool(["recover", str(out), str(again)]) == 2  # the output exists


def test_truncated_bags_keep_every_complete_chunk(tmp_path: Path) -> None:
    data = MCAP.read_bytes()
    chunks = chunk_indexes(MCAP)
    rng = random.Random(7)
    for cut in [rng.randrange(100, len(data)) for _ in range(5)]:
        f = tmp_path / f"cut{cut}.mcap"
        f.write_bytes(data[:cut])
        sc = scan(f)
        complete = [c for c in chunks if c.chunk_start_offset + c.chunk_length <= cut]
        assert sc.chunks == len(complete), cut
        assert not sc.finished and not sc.intact
        assert sc.problems()


@pytest.mark.parametrize(
    "content, problem",
    [
        (b"", "empty"),
        (b"not an mcap file at all" * 10, "no MCAP magic"),
        (b"\x89MCAP0\r\n", "no summary"),
    ],
)
def test_empty_and_foreign_files_are_said_not_raised(
    tmp_path: Path, content: bytes, problem: str
) -> None:
    f = tmp_path / "x.mcap"
    f.write_bytes(content)
    sc = scan(f)
    assert not sc.messages
    assert any(problem in p for p in sc.problems())
    d = read_bag(f)
    assert not d.messages and d.problems


def test_a_lost_channel_record_is_restored_from_metadata(tmp_path: Path) -> None:
    """Damage the first chunk (it holds every channel record): the messages of later chunks are
    placed by the channel ids in metadata.yaml (written by the recorder's BagWriter)."""
    from rclpy.serialization import serialize_message
    from std_msgs.msg import String

    from rollwing_ros.bag.writer import BagWriter
    from rollwing_ros.interfaces.qos import profile_dict

    bag = tmp_path / "lost"
    with BagWriter(bag, max_chunk_duration=0.1) as w:
        info = w.add_topic("/note", "std_msgs/msg/String", [profile_dict("reliable", "volatile")])
        for k in range(50):
            w.write(info, bytes(serialize_message(String(data=f"n{k}"))), 10**9 + k * 10**7, 0)
    f = bag / "lost_0.mcap"
    # wipe the summary too, as a killed writer leaves none
    with open(f, "rb") as fh:
        first = make_reader(fh).get_summary().chunk_indexes[0]
    data = bytearray(f.read_bytes())
    data[first.chunk_start_offset + 40 : first.chunk_start_offset + 60] = b"\0" * 20
    f.write_bytes(bytes(data[: first.chunk_start_offset + first.chunk_length + 2000]))
    d = read_bag(bag, ["/note"])
    got = [m.data for _, m in d.topic("/note")]
    assert got and got[-1].startswith("n") and "n0" not in got
    assert d.problems


def test_info_from_the_summary_and_by_scanning(tmp_path: Path, capsys) -> None:
    assert bag_tool(["info", str(REF)]) == 0
    table = capsys.readouterr().out
    assert "Messages:          106416" in table
    assert "Topic: /r30a | Type: rollwing_msgs/msg/R30AChannel | Count: 57952" in table
    assert "QoS: reliable, volatile" in table and "from its summary" in table
    cut = tmp_path / "cut"
    cut.mkdir()
    (cut / "cut_0.mcap").write_bytes(MCAP.read_bytes()[: MCAP.stat().st_size // 2])
    assert bag_tool(["info", str(cut), "--json"]) == 1
    info = json.loads(capsys.readouterr().out)
    assert info["files"][0]["source"] == "scan"
    assert 0 < info["message_count"] < 106416 and info["problems"]
    assert bag_tool(["info", str(tmp_path / "nope")]) == 2


def test_reindex_rebuilds_metadata(tmp_path: Path) -> None:
    from rosbags.highlevel import AnyReader

    bag = tmp_path / "ref_r0_flexible"
    shutil.copytree(REF, bag)
    old = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    (bag / "metadata.yaml").unlink()
    assert bag_tool(["reindex", str(bag)]) == 0
    new = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert new["message_count"] == old["message_count"]

    def counts(meta: dict) -> dict:
        return {
            t["topic_metadata"]["name"]: t["message_count"]
            for t in meta["topics_with_message_count"]
        }

    assert counts(new) == counts(old)
    assert new["starting_time"] == old["starting_time"]
    with AnyReader([bag]) as r:
        assert sum(c.msgcount for c in r.connections) == old["message_count"]
    assert bag_tool(["reindex", str(bag / "ref_r0_flexible_0.mcap")]) == 2


WRITER = """
import sys, time
from rclpy.serialization import serialize_message
from std_msgs.msg import String
from rollwing_ros.bag.writer import BagWriter
from rollwing_ros.interfaces.qos import profile_dict
w = BagWriter(sys.argv[1], max_chunk_duration=0.05)
info = w.add_topic("/note", "std_msgs/msg/String", [profile_dict("reliable", "volatile")])
k = 0
while True:
    w.write(info, bytes(serialize_message(String(data=f"n{k}"))), time.time_ns(), 0)
    w.tick(time.time_ns())
    if k % 200 == 0:
        print(info.flushed, flush=True)
    k += 1
    time.sleep(0.0002)
"""


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_a_writer_killed_at_a_random_moment_loses_at_most_its_open_chunk(
    tmp_path: Path, seed: int
) -> None:
    """SIGKILL a writing process: what it had reported as flushed is recovered, and
    metadata.yaml is within one chunk of what recover finds."""
    bag = tmp_path / "killed"
    env = {k: v for k, v in os.environ.items() if k != "_ROS_WHEELS_BOOTSTRAP_COMPLETE"}
    p = subprocess.Popen(
        [sys.executable, "-c", WRITER, str(bag)], stdout=subprocess.PIPE, text=True, env=env
    )
    assert p.stdout is not None
    want = random.Random(seed).randrange(5, 40)
    reported = 0
    for _ in range(want):
        reported = int(p.stdout.readline())
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    out = tmp_path / "recovered"
    bag_tool(["recover", str(bag), str(out)])
    got = read_bag(out, ["/note"]).topic("/note")
    assert len(got) >= reported
    assert [m.data for _, m in got] == [f"n{k}" for k in range(len(got))]
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    # within one chunk: a chunk holds at most 0.05 s of messages written every >= 0.2 ms
    assert 0 <= len(got) - meta["message_count"] <= 300
