"""A bag read once into columns (rollwing_ros.bag.columns): the fast path through
the MCAP indexes agrees with the salvaging reader, and a damaged file falls back to it."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
from shadow_replay.helpers import Synthetic

from rollwing_ros.bag import mcap_walk
from rollwing_ros.bag.columns import ArrayBag, read_recording
from rollwing_ros.bag.reader import read_bag
from rollwing_ros.interfaces.stamps import header_seconds


def test_the_fast_path_agrees_with_the_reader(synthetic: Synthetic) -> None:
    f = sorted(synthetic.bag.glob("*.mcap"))[0]
    assert mcap_walk.walk(f, {"/r30a"}) is not None  # a finished file: the fast path
    rec = read_recording(synthetic.bag)
    ref = read_bag(synthetic.bag)
    for topic in ("/r30a", "/tunnel/state", "/wing/state"):
        s = rec.stream(topic)
        assert s.fast
        msgs = [m for _, m in ref.topic(topic)]
        assert len(s) == len(msgs)
        stamps = np.array([round(header_seconds(m) * 1e9) for m in msgs])
        assert np.max(np.abs(s.stamp_ns - stamps)) <= 1
        np.testing.assert_array_equal(
            s["roll_rate" if topic != "/tunnel/state" else "airspeed"],
            [m.roll_rate if topic != "/tunnel/state" else m.airspeed for m in msgs],
        )
    assert len(rec.topic("/tunnel/command")) == len(ref.topic("/tunnel/command"))
    assert rec.counts["/r30a"] == len(ref.topic("/r30a"))


def test_a_cut_file_is_read_by_the_salvaging_scanner(synthetic: Synthetic, tmp_path: Path) -> None:
    bag = tmp_path / "cut"
    shutil.copytree(synthetic.bag, bag)
    f = sorted(bag.glob("*.mcap"))[0]
    data = f.read_bytes()
    f.write_bytes(data[: len(data) // 2])
    assert mcap_walk.walk(f, {"/r30a"}) is None
    rec = read_recording(bag)
    assert rec.problems
    full = len(synthetic.record.stream("/r30a"))
    assert 0 < len(rec.stream("/r30a")) < full


def test_array_bag_reads_like_bag_data(synthetic: Synthetic) -> None:
    rec = read_recording(synthetic.bag)
    view = ArrayBag(rec.streams, {"/tunnel/state": ("airspeed", "airspeed_setpoint")})
    ref = read_bag(synthetic.bag, ["/tunnel/state"]).topic("/tunnel/state")
    mine = view.topic("/tunnel/state")
    assert len(mine) == len(ref)
    for (_, a), (_, b) in zip(mine[:50], ref[:50], strict=True):
        assert (a.header.stamp.sec, a.header.stamp.nanosec) == (
            b.header.stamp.sec,
            b.header.stamp.nanosec,
        )
        assert a.airspeed == b.airspeed and a.airspeed_setpoint == b.airspeed_setpoint
    assert view.topic("/nothing") == []
