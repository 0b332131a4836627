"""The twin's vectorised R30A serialiser against rclpy's own serialisation."""

from __future__ import annotations

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rollwing_msgs.msg import R30AChannel

from rollwing_ros.interfaces.stamps import to_time
from rollwing_ros.ros.plumbing.cdr_batch import R30ACdr


def _batch(n: int, seed: int = 0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    edge = np.array([0.0, 0.9999999999, 1.0, 123.4565, 2.0**31 - 2.0, 1e-10, 0.5e-9])
    return {
        "stamps": np.concatenate([edge, rng.uniform(0.0, 1e6, n)]),
        "output_voltage": rng.normal(size=n + edge.size),
        "excitation_voltage": rng.normal(3.0, 1e-3, n + edge.size),
        "adc_code": rng.integers(-32768, 32768, n + edge.size),
        "angle": rng.normal(0.0, 100.0, n + edge.size),
        "roll_rate": rng.normal(0.0, 30.0, n + edge.size),
        "status": rng.integers(0, 3, n + edge.size),
    }


def _message(b: dict[str, np.ndarray], i: int, frame: str) -> R30AChannel:
    m = R30AChannel()
    m.header.frame_id = frame
    m.header.stamp = to_time(float(b["stamps"][i]))
    m.output_voltage = float(b["output_voltage"][i])
    m.excitation_voltage = float(b["excitation_voltage"][i])
    m.adc_code = int(b["adc_code"][i])
    m.angle = float(b["angle"][i])
    m.roll_rate = float(b["roll_rate"][i])
    m.status = int(b["status"][i])
    return m


@pytest.mark.parametrize("frame", ["r30a", "", "a longer frame id"])
def test_batch_bytes_are_rclpys_but_for_padding_and_deserialise_to_the_same_message(
    frame: str,
) -> None:
    cdr = R30ACdr(frame)
    b = _batch(2000)
    data = cdr.serialize(**b)
    n = b["stamps"].size
    assert len(data) == n * cdr.size
    keep = ~cdr.padding
    for i in range(n):
        ours = data[i * cdr.size : (i + 1) * cdr.size]
        ref = bytes(serialize_message(_message(b, i, frame)))
        assert len(ref) == cdr.size
        assert np.array_equal(
            np.frombuffer(ours, np.uint8)[keep], np.frombuffer(ref, np.uint8)[keep]
        ), i
        assert not np.frombuffer(ours, np.uint8)[cdr.padding].any()
        assert deserialize_message(ours, R30AChannel) == _message(b, i, frame)


def test_an_empty_batch_is_no_bytes() -> None:
    cdr = R30ACdr("r30a")
    empty = {k: v[:0] for k, v in _batch(0).items()}
    assert cdr.serialize(**empty) == b""


def test_stamps_in_nanoseconds_are_kept_exactly() -> None:
    """serialize_ns: the same bytes as serialize where a stamp in seconds is exact, and a
    wall-clock stamp to the nanosecond (in float seconds it is good to some 200 ns only)."""
    cdr = R30ACdr("r30a")
    b = _batch(50)
    values = {k: v for k, v in b.items() if k != "stamps"}
    whole = np.arange(b["stamps"].size, dtype=np.int64) * 250_000_000  # quarter seconds
    assert cdr.serialize_ns(whole, **values) == cdr.serialize(whole * 1e-9, **values)
    wall = 1_797_134_244_228_991_135 + np.arange(b["stamps"].size, dtype=np.int64) * 1_000_001
    data = cdr.serialize_ns(wall, **values)
    for i in range(wall.size):
        m = deserialize_message(data[i * cdr.size : (i + 1) * cdr.size], R30AChannel)
        assert m.header.stamp.sec * 10**9 + m.header.stamp.nanosec == wall[i]
        assert m.roll_rate == b["roll_rate"][i] and m.adc_code == b["adc_code"][i]
