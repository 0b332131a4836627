"""Reference bags: independent readers, compare against the recorded sweep result, damaged bags,
malformed ramp profiles. No ROS graph needed."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import pytest
import yaml

from rollwing_ros import compare
from rollwing_ros.bag.reader import read_bag
from rollwing_ros.sweep.profile import ProfileError, load_profile

REF = Path(__file__).resolve().parent.parent / "bags" / "reference"
BAGS = sorted(p for p in REF.iterdir() if p.is_dir() and not p.name.startswith("."))
TOPICS = {
    "/r30a": "rollwing_msgs/msg/R30AChannel",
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


@pytest.mark.parametrize("bag", BAGS, ids=lambda b: b.name)
def test_compare_reproduces_the_recorded_sweep_result(bag: Path, tmp_path: Path) -> None:
    res = compare.analyse(str(bag), 1.0)
    assert not res["problems"]
    rec, ex = res["recorded_result"], res["extracted"]
    for key in ("start_speed", "stop_speed", "reversal_speed_rising", "reversal_speed_falling"):
        if rec[key] is None:
            assert ex[key] is None
        else:
            assert ex[key] == pytest.approx(rec[key], abs=0.05), key
    for key in ("friction_band_rising", "friction_band_falling"):
        for a, b in zip(ex[key], rec[key], strict=True):
            assert (a is None and b is None) or a == pytest.approx(b, abs=0.05)
    compare.write([res], tmp_path)
    assert (tmp_path / "comparison.png").stat().st_size > 10_000
    assert "sweep result" in (tmp_path / "comparison.md").read_text()


def test_truncated_bag_reports_and_keeps_what_it_could_read(tmp_path: Path) -> None:
    src = BAGS[1] / f"{BAGS[1].name}_0.mcap"
    cut = tmp_path / "cut.mcap"
    data = src.read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    res = compare.analyse(str(cut), 1.0)
    assert res["problems"] and str(cut) in res["problems"][0]
    assert len(res["points"]) > 10  # the first half of the sweep
    full = compare.analyse(str(BAGS[1]), 1.0)
    assert len(res["points"]) < len(full["points"])


def test_corrupted_bag_reports_the_file_and_problem(tmp_path: Path) -> None:
    src = BAGS[1] / f"{BAGS[1].name}_0.mcap"
    bad = tmp_path / "bad.mcap"
    from mcap.reader import make_reader

    with open(src, "rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    target = chunks[len(chunks) // 3]  # damage the compressed data of a chunk a third of the way in
    data = bytearray(src.read_bytes())
    mid = target.chunk_start_offset + 200
    data[mid : mid + 4096] = b"\xff" * 4096
    bad.write_bytes(bytes(data))
    d = read_bag(bad, ["/tunnel/state"])
    assert d.problems and all(str(bad) == p.path for p in d.problems)
    assert d.problems[-1].problem
    assert len(d.topic("/tunnel/state")) > 0


def test_missing_bag_is_a_clear_error(tmp_path: Path) -> None:
    res = compare.analyse(str(tmp_path / "nope"), 1.0)
    assert res["points"] == [] and "no such bag" in res["problems"][0]
    empty = tmp_path / "empty"
    empty.mkdir()
    assert "no .mcap" in compare.analyse(str(empty), 1.0)["problems"][0]


@pytest.mark.parametrize(
    "text,match",
    [
        ("name: x\n", "KeyError: 'up'"),
        ("up: [5, 10]\ndown: {start: 10, stop: 5, step: -1}\n", "step must be positive"),
        ("up: [5, 1000]\ndown: [5]\n", "outside 0..100"),
        ("up: [5]\ndown: [4]\nsettle: {window: 0}\n", "settle.window must be positive"),
        ("up: [5]\ndown: [4]\nrepeats: 0\n", "repeats"),
        ("up: [5\n", "not valid YAML"),
        ("up: [5]\ndown: [4]\neta_te: {value: 90, unit: deg}\n", "45 deg"),
    ],
)
def test_malformed_profile_names_file_and_problem(tmp_path: Path, text: str, match: str) -> None:
    p = tmp_path / "bad_profile.yaml"
    p.write_text(text)
    with pytest.raises(ProfileError, match=match) as err:
        load_profile(p)
    assert str(p) in str(err.value)


def test_shipped_profiles_load() -> None:
    for name in ("r0_flexible", "r1_flexible", "r-1_flexible", "r0_rigid", "r1_rigid", "r-1_rigid"):
        prof = load_profile(name)
        assert prof.up[0] < prof.up[-1] and prof.down[0] > prof.down[-1]
        assert math.isclose(prof.eta_te, math.radians(5.0))


def test_copy_of_reference_bag_still_reads(tmp_path: Path) -> None:
    dst = tmp_path / BAGS[0].name
    shutil.copytree(BAGS[0], dst)
    assert len(read_bag(dst, ["/sweep/result"]).topic("/sweep/result")) == 1
