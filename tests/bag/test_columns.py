"""The R30A channel read into columns (rollwing_ros.bag.columns) from blocks: the same /r30a
stream as from the same samples per sample, merged in stamp order when a bag holds both, and a
damaged block a problem line. (The columns of the other streams: tests/shadow_replay.)"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from bag.r30a_bags import BLOCK, FORMS, sweep, write_sweep

from rollwing_ros.bag import mcap_walk
from rollwing_ros.bag.columns import BULK_FIELDS, read_recording
from rollwing_ros.interfaces.definitions import full_definition


@pytest.fixture(scope="module")
def bags(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("columns")
    return {form: write_sweep(d / form, form) for form in FORMS}


def test_blocks_give_the_same_columns_as_the_samples(bags: dict[str, Path]) -> None:
    s = sweep()
    per_sample = read_recording(bags["samples"])
    blocks = read_recording(bags["blocks"])
    a, b = per_sample.stream("/r30a"), blocks.stream("/r30a")
    assert b.fast and not blocks.problems and len(b) == len(s.stamp_ns)
    np.testing.assert_array_equal(a.stamp_ns, b.stamp_ns)
    np.testing.assert_array_equal(b.stamp_ns, s.stamp_ns)
    for name in BULK_FIELDS["/r30a"]:
        np.testing.assert_array_equal(a[name], b[name])
        np.testing.assert_array_equal(b[name], s.fields[name])
        assert a[name].dtype == b[name].dtype
    # each sample logged at its block's log time
    np.testing.assert_array_equal(b.log_ns, np.repeat(s.block_log_ns, BLOCK))
    # what the bag holds, per topic: messages (blocks for /r30a/block)
    assert blocks.counts == {"/tunnel/state": 750, "/r30a/block": s.blocks}
    assert per_sample.counts == {"/tunnel/state": 750, "/r30a": len(s.stamp_ns)}


def test_samples_and_blocks_are_merged_in_stamp_order(bags: dict[str, Path]) -> None:
    s = sweep()
    rec = read_recording(bags["both"])
    r = rec.stream("/r30a")
    np.testing.assert_array_equal(r.stamp_ns, s.stamp_ns)
    np.testing.assert_array_equal(r["roll_rate"], s.fields["roll_rate"])
    np.testing.assert_array_equal(r["adc_code"], s.fields["adc_code"])
    # even blocks were recorded per sample (log time 1 ms after each stamp), odd ones as blocks
    per_block = r.log_ns.reshape(-1, BLOCK)
    np.testing.assert_array_equal(per_block[0], s.stamp_ns[:BLOCK] + 1_000_000)
    assert np.all(per_block[1] == s.block_log_ns[1])
    assert rec.counts["/r30a"] == (s.blocks + 1) // 2 * BLOCK
    assert rec.counts["/r30a/block"] == s.blocks // 2


def test_a_damaged_block_is_a_problem_line(tmp_path: Path) -> None:
    s = sweep()
    bag = write_sweep(tmp_path / "damaged", "blocks", damaged=(3, 40))
    rec = read_recording(bag)  # no exception
    assert len(rec.problems) == 1
    assert rec.problems[0].startswith("/r30a/block: 2 blocks undecodable, left out (block 3: ")
    r = rec.stream("/r30a")
    keep = np.ones(s.blocks, dtype=bool)
    keep[[3, 40]] = False
    np.testing.assert_array_equal(r.stamp_ns, s.stamp_ns.reshape(-1, BLOCK)[keep].reshape(-1))
    assert rec.counts["/r30a/block"] == s.blocks


def test_blocks_of_a_cut_file_are_read_by_the_salvaging_scanner(
    bags: dict[str, Path], tmp_path: Path
) -> None:
    bag = tmp_path / "cut"
    shutil.copytree(bags["blocks"], bag)
    f = next(bag.glob("*.mcap"))
    data = f.read_bytes()
    f.write_bytes(data[: len(data) * 2 // 3])
    assert mcap_walk.walk(f, {"/r30a/block"}) is None
    rec = read_recording(bag)
    r = rec.stream("/r30a")
    assert rec.problems and 0 < len(r) < len(sweep().stamp_ns)
    np.testing.assert_array_equal(r.stamp_ns, sweep().stamp_ns[: len(r)])


def test_blocks_recorded_with_another_definition_are_not_read(tmp_path: Path) -> None:
    from rollwing_ros.bag.writer import BagWriter
    from rollwing_ros.interfaces.qos import profile_dict

    other = full_definition("rollwing_msgs/msg/R30ABlock").replace(
        "float64 sample_period", "float32 sample_period"
    )
    with BagWriter(tmp_path / "other") as w:
        info = w.add_topic(
            "/r30a/block",
            "rollwing_msgs/msg/R30ABlock",
            [profile_dict("reliable", "volatile")],
            definition=other,
        )
        w.write(info, b"\x00\x01\x00\x00" + bytes(60), 10**9, 10**9)
    rec = read_recording(tmp_path / "other")
    assert len(rec.stream("/r30a")) == 0
    assert rec.problems == [
        "/r30a/block: 1 block not read: recorded with another definition of "
        "rollwing_msgs/msg/R30ABlock than the one this reader decodes"
    ]
