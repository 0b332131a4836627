"""CDR bytes of a message of fixed layout, written with one struct call, for publishing as bytes.

The twin publishes a tunnel and a wing state with every chunk of sim time: thousands a second of
wall time when it runs faster than real time. Filling a rosidl message (each field's setter checks
its value) and letting rclpy convert and serialise it cost about 35 us a message; packing the same
values costs about 2 us. A message whose fields are a ``std_msgs/Header`` with a fixed frame_id
followed by primitive scalars has a fixed layout in CDR (XCDR1, little endian, as rmw_fastrtps
writes it): after the 4-byte encapsulation header, the stamp's sec (int32) and nanosec (uint32),
the frame_id as a uint32 length (with its NUL) and its bytes, then each field aligned to its own
size counted from the end of the encapsulation header. :class:`FixedCdr` reads the field list from
the message class (``get_fields_and_field_types``), lays it out so, and writes alignment padding
as zeros. tests/ros/test_cdr_fixed.py holds it to rclpy's own serialisation and deserialises its
bytes with rclpy.
"""

from __future__ import annotations

import struct
from typing import Any

#: struct format of each primitive a fixed layout may hold (rosidl type names).
PRIMITIVES = {
    "double": "d",
    "float": "f",
    "int64": "q",
    "uint64": "Q",
    "int32": "i",
    "uint32": "I",
    "int16": "h",
    "uint16": "H",
    "int8": "b",
    "uint8": "B",
    "octet": "B",
    "char": "B",
    "byte": "B",
    "boolean": "?",
}
_ENCAPSULATION_LE = b"\x00\x01\x00\x00"


def _pad(pos: int, size: int) -> int:
    return -pos % size


class FixedCdr:
    """CDR bytes of ``msg_type`` messages with frame ``frame_id``: :meth:`encode` takes the stamp
    and the fields after the header, in the message's order (:attr:`fields`)."""

    def __init__(self, msg_type: Any, frame_id: str):
        types = dict(msg_type.get_fields_and_field_types())
        names = list(types)
        if not names or types[names[0]] != "std_msgs/Header":
            raise ValueError(f"{msg_type.__name__}: a fixed layout starts with a std_msgs/Header")
        fid = frame_id.encode() + b"\x00"
        pos = 12 + len(fid)  # sec, nanosec, the string's length, its bytes
        fmt = "<"
        self.fields: tuple[str, ...] = tuple(names[1:])
        for name in self.fields:
            code = PRIMITIVES.get(types[name])
            if code is None:
                raise ValueError(
                    f"{msg_type.__name__}.{name} ({types[name]}) is not a fixed-size primitive"
                )
            size = struct.calcsize("<" + code)
            pad = _pad(pos, size)
            fmt += "x" * pad + code
            pos += pad + size
        self.msg_type = msg_type
        self.frame_id = frame_id
        self._head = struct.Struct("<iI")
        self._frame = struct.pack("<I", len(fid)) + fid
        self._tail = struct.Struct(fmt)
        self.size = 4 + pos

    def encode(self, sec: int, nanosec: int, *values: Any) -> bytes:
        """The message's bytes: stamp ``sec``/``nanosec``, then one value per field."""
        return (
            _ENCAPSULATION_LE
            + self._head.pack(sec, nanosec)
            + self._frame
            + self._tail.pack(*values)
        )


__all__ = ["PRIMITIVES", "FixedCdr"]
