"""Seconds <-> ROS time stamps (builtin_interfaces/Time), in one place."""

from __future__ import annotations

import math
import struct
from typing import Any

from builtin_interfaces.msg import Time

_LE = struct.Struct("<iI")
_BE = struct.Struct(">iI")


def sec_nanosec(t: float) -> tuple[int, int]:
    """(sec, nanosec) of a stamp from seconds (>= 0), nanoseconds rounded (as :func:`to_time`)."""
    sec = math.floor(t)
    return int(sec), min(round((t - sec) * 1e9), 999_999_999)


def to_time(t: float) -> Time:
    """A builtin_interfaces/Time from seconds (>= 0), nanoseconds rounded."""
    sec, nanosec = sec_nanosec(t)
    return Time(sec=sec, nanosec=nanosec)


def ns_to_time(ns: int) -> Time:
    """A builtin_interfaces/Time from integer nanoseconds."""
    return Time(sec=ns // 10**9, nanosec=ns % 10**9)


def to_seconds(stamp: Any) -> float:
    """Seconds of anything with ``sec`` and ``nanosec`` (rclpy's Time, a rosbags-decoded one)."""
    return stamp.sec + 1e-9 * stamp.nanosec


def header_seconds(msg: Any) -> float:
    """``msg.header.stamp`` in seconds."""
    return to_seconds(msg.header.stamp)


def cdr_header_stamp(data: bytes) -> float:
    """``header.stamp`` (s) of a serialised message whose first field is a std_msgs/Header.

    The 4-byte CDR encapsulation header says the byte order (its second byte: 1 little endian,
    0 big endian); the stamp's sec (int32) and nanosec (uint32) follow at offsets 4 and 8.
    """
    if len(data) < 12:
        raise ValueError(f"{len(data)} bytes: too short for a CDR message with a header")
    sec, nsec = (_LE if data[1] & 1 else _BE).unpack_from(data, 4)
    return sec + 1e-9 * nsec
