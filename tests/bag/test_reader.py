"""Reading bags for analysis: damaged and copied bags. No ROS graph needed."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from rollwing_ros.bag.reader import BagError, mcap_file, read_bag

REF = Path(__file__).resolve().parents[2] / "bags" / "reference"
BAGS = sorted(p for p in REF.iterdir() if p.is_dir() and not p.name.startswith("."))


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


def test_copy_of_reference_bag_still_reads(tmp_path: Path) -> None:
    dst = tmp_path / BAGS[0].name
    shutil.copytree(BAGS[0], dst)
    assert len(read_bag(dst, ["/sweep/result"]).topic("/sweep/result")) == 1


def test_a_bag_is_its_directory_or_its_file(tmp_path: Path) -> None:
    assert mcap_file(BAGS[0]) == BAGS[0] / f"{BAGS[0].name}_0.mcap"
    assert mcap_file(BAGS[0] / f"{BAGS[0].name}_0.mcap") == BAGS[0] / f"{BAGS[0].name}_0.mcap"
    with pytest.raises(BagError, match="no such bag"):
        mcap_file(tmp_path / "nope")
