"""Seconds <-> stamps, and the stamp read straight from CDR bytes."""

from __future__ import annotations

import pytest
from builtin_interfaces.msg import Time
from rclpy.serialization import serialize_message
from rollwing_msgs.msg import R30AChannel

from rollwing_ros.interfaces.stamps import (
    cdr_header_stamp,
    header_seconds,
    ns_to_time,
    to_seconds,
    to_time,
)


def _r30a(t: float, frame: str = "r30a") -> R30AChannel:
    m = R30AChannel()
    m.header.stamp = to_time(t)
    m.header.frame_id = frame
    return m


@pytest.mark.parametrize("t", [0.0, 1.5, 12345.000999, 2.0**31 - 1.0])
@pytest.mark.parametrize("frame", ["", "r30a", "a much longer frame id than usual"])
def test_header_stamp_is_read_from_the_cdr_bytes(t: float, frame: str) -> None:
    assert cdr_header_stamp(serialize_message(_r30a(t, frame))) == pytest.approx(t, abs=1e-9)


def test_header_stamp_of_a_truncated_message_is_an_error() -> None:
    with pytest.raises(ValueError, match="too short"):
        cdr_header_stamp(b"\x00\x01\x00\x00\x01")


@pytest.mark.parametrize("t", [0.0, 0.25, 1.999999999, 12345.000999, 2.0**31 - 1.0])
def test_seconds_to_time_and_back(t: float) -> None:
    stamp = to_time(t)
    assert 0 <= stamp.nanosec <= 999_999_999
    assert to_seconds(stamp) == pytest.approx(t, abs=1e-9)


def test_nanoseconds_round_up_to_the_next_second_are_clamped() -> None:
    # 0.9999999999 s rounds to 1e9 ns, which a Time cannot hold: it stays in the same second.
    assert to_time(0.9999999999) == Time(sec=0, nanosec=999_999_999)


def test_integer_nanoseconds_and_header_seconds() -> None:
    assert ns_to_time(12_345_678_901) == Time(sec=12, nanosec=345_678_901)
    assert header_seconds(_r30a(3.5)) == 3.5
