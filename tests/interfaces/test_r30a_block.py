"""rollwing_ros/interfaces/r30a_block.py against rclpy's own serialisation of R30ABlock."""

from __future__ import annotations

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rollwing_msgs.msg import R30ABlock

from rollwing_ros.interfaces.r30a_block import ARRAYS, BlockError, decode, encode, last_stamp_ns

STAMP_NS = 1_765_000_000 * 10**9 + 123_456_789


def arrays(n: int, seed: int = 1) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    out = {}
    for name, dtype in ARRAYS:
        if dtype == "<f8":
            out[name] = rng.normal(size=n)
        else:
            out[name] = rng.integers(0, 3 if dtype == "u1" else 2**20, size=n).astype(dtype)
    return out


def rclpy_block(frame_id: str, values: dict[str, np.ndarray]) -> R30ABlock:
    m = R30ABlock()
    m.header.frame_id = frame_id
    m.header.stamp.sec, m.header.stamp.nanosec = divmod(STAMP_NS, 10**9)
    m.sample_period = 0.001
    for name, v in values.items():
        setattr(m, name, v.tolist() if name == "status" else v)
    return m


@pytest.mark.parametrize("n", [0, 1, 3, 20, 1000])
@pytest.mark.parametrize("frame_id", ["r30a", "", "seven77"])
def test_encode_and_decode_agree_with_rclpy(n: int, frame_id: str) -> None:
    values = arrays(n)
    ours = encode(frame_id, STAMP_NS, 0.001, values)
    theirs = bytes(serialize_message(rclpy_block(frame_id, values)))
    # the same layout (rclpy leaves the alignment padding uninitialised, so the bytes may differ
    # there; for an empty block its length also counts padding it does not write)
    assert len(ours) == len(theirs) or n == 0
    back = deserialize_message(ours, R30ABlock)
    assert (back.header.stamp.sec, back.header.stamp.nanosec) == divmod(STAMP_NS, 10**9)
    assert back.header.frame_id == frame_id and back.sample_period == 0.001
    for data in (ours, theirs):
        d = decode(data)
        assert d.stamp_ns == STAMP_NS and d.frame_id == frame_id and len(d) == n
        assert d.sample_period == 0.001
        for name, v in values.items():
            np.testing.assert_array_equal(d.arrays[name], v)
            np.testing.assert_array_equal(np.asarray(getattr(back, name)), v)
        assert last_stamp_ns(data) == STAMP_NS + max(n - 1, 0) * 1_000_000


def test_sample_stamps_are_first_plus_k_periods() -> None:
    d = decode(encode("r30a", STAMP_NS, 0.001, arrays(5)))
    np.testing.assert_array_equal(d.stamps_ns() - STAMP_NS, np.arange(5) * 1_000_000)


def test_bad_bytes_are_refused_by_name() -> None:
    good = encode("r30a", STAMP_NS, 0.001, arrays(20))
    with pytest.raises(BlockError, match="too short"):
        decode(good[:10])
    with pytest.raises(BlockError, match="ends after"):
        decode(good[:-30])
    with pytest.raises(BlockError, match="big-endian"):
        decode(b"\x00\x00" + good[2:])
    uneven = arrays(20)
    uneven["status"] = uneven["status"][:5]
    with pytest.raises(BlockError, match="status: 5 values for 20 samples"):
        encode("r30a", STAMP_NS, 0.001, uneven)
