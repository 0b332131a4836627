"""Decode a whole stream of flat CDR messages at once, into numpy columns.

A shadow replay reads the R30A channel (up to 1 kHz: about a million messages in a 15-minute
run) and the tunnel and wing state. Decoding message by message costs some 20 us each; but these
messages are *flat* (a std_msgs/Header, then fixed-size primitives) and their frame_id does not
change, so every message of a stream has the same length and layout. The layout follows from the
bag's own schema (so an older R30AChannel definition decodes too) by the CDR rules ROS 2 uses:
after the 4-byte encapsulation header, each primitive is aligned to its size (at most 8) relative
to the start of the payload; the header is sec (int32), nanosec (uint32), then the frame_id as a
uint32 length (with the terminating NUL) and its characters.

:func:`decode_flat` returns None when the stream is not flat and uniform, or when the columns do
not agree with the library decoder on the first, a middle and the last message; the caller then
decodes message by message.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rollwing_ros.interfaces.definitions import SEPARATOR

#: Fixed-size ROS 2 primitives: numpy little-endian type and size.
PRIMITIVES: dict[str, str] = {
    "bool": "u1",
    "byte": "u1",
    "char": "u1",
    "uint8": "u1",
    "int8": "i1",
    "uint16": "<u2",
    "int16": "<i2",
    "uint32": "<u4",
    "int32": "<i4",
    "uint64": "<u8",
    "int64": "<i8",
    "float32": "<f4",
    "float64": "<f8",
}
HEADER_TYPES = ("std_msgs/Header", "std_msgs/msg/Header", "Header")


@dataclass(frozen=True)
class Columns:
    """A decoded stream: header stamps (ns) and one array per field."""

    stamp_ns: NDArray[np.int64]
    fields: dict[str, NDArray[Any]]
    frame_id: str


def message_fields(definition: str) -> list[tuple[str, str]] | None:
    """(type, name) of the main message's fields, or None if it is not a Header followed by
    fixed-size primitives (constants and comments skipped)."""
    main = definition.split(SEPARATOR)[0]
    fields: list[tuple[str, str]] = []
    for raw in main.splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        if "=" in line:
            continue  # a constant: TYPE NAME=VALUE
        parts = line.split()
        if len(parts) < 2:
            return None
        fields.append((parts[0], parts[1]))
    if not fields or fields[0][0] not in HEADER_TYPES:
        return None
    if any(t not in PRIMITIVES for t, _ in fields[1:]):
        return None
    return fields[1:]


def layout(
    fields: Sequence[tuple[str, str]], frame_id: bytes, itemsize: int | None = None
) -> np.dtype[Any]:
    """The numpy dtype of one serialised message with this ``frame_id`` (bytes, no NUL);
    ``itemsize``: the message's length if a writer padded its end (rclpy does not)."""
    names = ["sec", "nanosec"]
    formats = ["<i4", "<u4"]
    offsets = [4, 8]
    pos = 12 + len(frame_id) + 1  # relative to the payload (after the encapsulation header)
    for type_name, name in fields:
        fmt = PRIMITIVES[type_name]
        size = np.dtype(fmt).itemsize
        pos = (pos + size - 1) // size * size
        names.append(name)
        formats.append(fmt)
        offsets.append(4 + pos)
        pos += size
    if itemsize is not None and itemsize < 4 + pos:
        raise ValueError(f"{itemsize} bytes: shorter than the layout's {4 + pos}")
    spec: Any = {
        "names": names,
        "formats": formats,
        "offsets": offsets,
        "itemsize": 4 + pos if itemsize is None else itemsize,
    }
    return np.dtype(spec)


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, float) or isinstance(b, float):
        fa, fb = float(a), float(b)
        return fa == fb or (math.isnan(fa) and math.isnan(fb))
    return bool(a == b)


def decode_flat(
    datas: Sequence[bytes],
    definition: str,
    check: Callable[[bytes], Any] | None = None,
) -> Columns | None:
    """Every message of ``datas`` decoded at once (see the module docstring), or None."""
    if not datas or any(len(d) != len(datas[0]) for d in datas):
        return None
    block = np.frombuffer(b"".join(datas), dtype=np.uint8).reshape(len(datas), len(datas[0]))
    return decode_block(block, definition, check)


def decode_block(
    block: NDArray[np.uint8],
    definition: str,
    check: Callable[[bytes], Any] | None = None,
) -> Columns | None:
    """Messages of one length, one per row of ``block`` (n, length), decoded at once; None if
    the definition is not flat, the frame_id varies, or ``check`` (the library's decoder, on the
    first, a middle and the last message) disagrees."""
    n, length = block.shape
    fields = message_fields(definition)
    if n == 0 or fields is None or length < 16 or block[0, 1] != 1:  # little-endian CDR only
        return None
    first = block[0].tobytes()
    n_frame = struct.unpack_from("<I", first, 12)[0]
    if n_frame < 1 or 16 + n_frame > length:
        return None
    frame = first[16 : 16 + n_frame - 1]  # the length counts the terminating NUL
    if layout(fields, frame).itemsize > length:
        return None
    # rclpy pads nothing at the end; a writer that pads to 4 or 8 bytes is taken too
    dtype = layout(fields, frame, length)
    head = block[:, 12 : 16 + n_frame]
    if not (head == head[0]).all():
        return None
    rows = np.ascontiguousarray(block).reshape(-1).view(dtype)
    cols = {name: rows[name].copy() for _, name in fields}
    stamp_ns = rows["sec"].astype(np.int64) * 1_000_000_000 + rows["nanosec"].astype(np.int64)
    if check is not None:
        for i in sorted({0, n // 2, n - 1}):
            try:
                msg = check(block[i].tobytes())
            except Exception:  # the library cannot decode it: neither can we trust ours
                return None
            st = msg.header.stamp
            if int(st.sec) * 1_000_000_000 + int(st.nanosec) != int(stamp_ns[i]):
                return None
            for _, name in fields:
                if not _same(getattr(msg, name), cols[name][i].item()):
                    return None
    return Columns(stamp_ns, cols, frame.decode(errors="replace"))
