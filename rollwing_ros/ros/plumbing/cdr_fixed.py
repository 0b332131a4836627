"""CDR bytes of a message of fixed layout, written with one struct call, for publishing as bytes.

The twin publishes a tunnel and a wing state with every chunk of sim time: thousands a second of
wall time when it runs faster than real time. Filling a rosidl message (each field's setter checks
its value) and letting rclpy convert and serialise it cost about 35 us a message; packing the same
values costs about 2 us. A message whose fields are a ``std_msgs/Header`` with a fixed frame_id
followed by primitive scalars has a fixed layout in CDR (XCDR1, little endian, as rmw_fastrtps
writes it): after the 4-byte encapsulation header, the stamp's sec (int32) and nanosec (uint32),
the frame_id as a uint32 length (with its NUL) and its bytes, then each field aligned to its own
size counted from the end of the encapsulation header. That layout is the one the bag readers
decode flat streams with (rollwing_ros.bag.flat_cdr: ``message_fields`` of the message's
definition, ``layout``); :class:`FixedCdr` writes it, alignment padding as zeros.
tests/ros/plumbing/test_cdr_fixed.py holds it to rclpy's own serialisation and deserialises its bytes with
rclpy.
"""

from __future__ import annotations

import struct
from typing import Any

from rollwing_ros.bag.flat_cdr import layout, message_fields
from rollwing_ros.interfaces.definitions import full_definition

#: struct format of each numpy field type a flat layout holds (kind, size).
_STRUCT = {
    ("f", 8): "d",
    ("f", 4): "f",
    ("i", 8): "q",
    ("u", 8): "Q",
    ("i", 4): "i",
    ("u", 4): "I",
    ("i", 2): "h",
    ("u", 2): "H",
    ("i", 1): "b",
    ("u", 1): "B",
}
_ENCAPSULATION_LE = b"\x00\x01\x00\x00"


def type_name(msg_type: Any) -> str:
    """``pkg/msg/Name`` of a rosidl message class."""
    return f"{msg_type.__module__.split('.')[0]}/msg/{msg_type.__name__}"


class FixedCdr:
    """CDR bytes of ``msg_type`` messages with frame ``frame_id``: :meth:`encode` takes the stamp
    and the fields after the header, in the message's order (:attr:`fields`)."""

    def __init__(self, msg_type: Any, frame_id: str):
        fields = message_fields(full_definition(type_name(msg_type)))
        if fields is None:
            raise ValueError(
                f"{msg_type.__name__} is not a std_msgs/Header followed by fixed-size primitives"
            )
        self.fields: tuple[str, ...] = tuple(name for _, name in fields)
        fid = frame_id.encode()
        dtype = layout(fields, fid)
        placed: Any = dtype.fields or {}
        pos = 4 + 12 + len(fid) + 1  # the encapsulation header, sec, nanosec, the frame_id
        fmt = "<"
        for name in self.fields:
            kind, at = placed[name][0], placed[name][1]
            fmt += "x" * (at - pos) + _STRUCT[(kind.kind, kind.itemsize)]
            pos = at + kind.itemsize
        self.msg_type = msg_type
        self.frame_id = frame_id
        self._head = struct.Struct("<iI")
        self._frame = struct.pack("<I", len(fid) + 1) + fid + b"\x00"
        self._tail = struct.Struct(fmt)
        self.size = dtype.itemsize

    def encode(self, sec: int, nanosec: int, *values: Any) -> bytes:
        """The message's bytes: stamp ``sec``/``nanosec``, then one value per field."""
        return (
            _ENCAPSULATION_LE
            + self._head.pack(sec, nanosec)
            + self._frame
            + self._tail.pack(*values)
        )


__all__ = ["FixedCdr", "type_name"]
