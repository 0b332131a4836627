"""rollwing_msgs/R30ABlock as CDR bytes, written and read a whole block at a time with numpy.

A block is the R30A channel's samples of one chunk of the twin's time as arrays (msgs_spec:
R30ABlock.msg), as a data-acquisition driver publishes its buffer. The twin writes blocks and
its readers (the sweep controller, the recorder's credit, the bag readers, replay's expansion to
per-sample /r30a) read them without building a ROS message per block: the layout is plain CDR
(XCDR1, little endian, the encapsulation ROS 2 Jazzy's Fast DDS uses): the header's stamp and
frame_id, the sample period, then each array as a uint32 length and its elements, every value at
an offset (from the end of the 4-byte encapsulation header) that is a multiple of its size.
tests/interfaces/test_r30a_block.py checks the bytes against rclpy's own serialisation both ways.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

#: The arrays of a block, in message order, with their element types.
ARRAYS: tuple[tuple[str, str], ...] = (
    ("output_voltage", "<f8"),
    ("excitation_voltage", "<f8"),
    ("adc_code", "<i4"),
    ("angle", "<f8"),
    ("roll_rate", "<f8"),
    ("status", "u1"),
)
_ENCAPSULATION_LE = b"\x00\x01\x00\x00"


class BlockError(ValueError):
    """Bytes that are not an R30ABlock (short, big endian, arrays of unequal length)."""


@dataclass
class R30ABlockData:
    """One block: the first sample's stamp (integer ns), the period (s), the arrays by name."""

    stamp_ns: int
    sample_period: float
    frame_id: str
    arrays: dict[str, NDArray[np.generic]]

    def __len__(self) -> int:
        return int(self.arrays["roll_rate"].shape[0])

    def stamps_ns(self) -> NDArray[np.int64]:
        """Each sample's acquisition time, integer ns: stamp + k * period, rounded."""
        k = np.arange(len(self), dtype=np.float64)
        return self.stamp_ns + np.rint(k * (self.sample_period * 1e9)).astype(np.int64)


def _pad(n: int, align: int) -> int:
    return (-n) % align


def encode(
    frame_id: str,
    stamp_ns: int,
    sample_period: float,
    arrays: dict[str, NDArray[np.generic]],
) -> bytes:
    """The CDR bytes of one R30ABlock; ``arrays`` holds every name of :data:`ARRAYS`."""
    n = len(arrays["roll_rate"])
    fid = frame_id.encode() + b"\x00"
    parts = [_ENCAPSULATION_LE, struct.pack("<iII", stamp_ns // 10**9, stamp_ns % 10**9, len(fid))]
    pos = 12 + len(fid)  # from the end of the encapsulation header
    parts.append(fid)
    pad = _pad(pos, 8)
    parts.append(b"\x00" * pad + struct.pack("<d", sample_period))
    pos += pad + 8
    for name, dtype in ARRAYS:
        values = np.ascontiguousarray(arrays[name], dtype=dtype)
        if values.shape != (n,):
            raise BlockError(f"{name}: {values.shape[0]} values for {n} samples")
        pad = _pad(pos, 4)
        parts.append(b"\x00" * pad + struct.pack("<I", n))
        pos += pad + 4
        size = values.dtype.itemsize
        pad = _pad(pos, size) if n else 0  # Fast CDR aligns no empty array
        parts.append(b"\x00" * pad)
        parts.append(values.tobytes())
        pos += pad + n * size
    return b"".join(parts)


def decode(data: bytes | memoryview) -> R30ABlockData:
    """One R30ABlock from its CDR bytes (arrays are copies; raises BlockError on bad bytes)."""
    buf = memoryview(data)
    if len(buf) < 16:
        raise BlockError(f"{len(buf)} bytes: too short for an R30ABlock")
    if not buf[1] & 1:
        raise BlockError("big-endian CDR is not read here")
    body = buf[4:]
    try:
        sec, nsec, flen = struct.unpack_from("<iII", body, 0)
        pos = 12
        frame_id = bytes(body[pos : pos + flen]).rstrip(b"\x00").decode()
        pos += flen
        pos += _pad(pos, 8)
        (period,) = struct.unpack_from("<d", body, pos)
        pos += 8
        arrays: dict[str, NDArray[np.generic]] = {}
        count = -1
        for name, dtype in ARRAYS:
            pos += _pad(pos, 4)
            (n,) = struct.unpack_from("<I", body, pos)
            pos += 4
            if count >= 0 and n != count:
                raise BlockError(f"{name}: {n} values for {count} samples")
            count = n
            dt = np.dtype(dtype)
            if n:
                pos += _pad(pos, dt.itemsize)
            end = pos + n * dt.itemsize
            if end > len(body):
                raise BlockError(f"{name}: the block ends after {len(body)} of {end} bytes")
            arrays[name] = np.frombuffer(body, dtype=dt, count=n, offset=pos).copy()
            pos = end
    except (struct.error, UnicodeDecodeError) as err:
        raise BlockError(f"not an R30ABlock: {err}") from err
    return R30ABlockData(int(sec) * 10**9 + int(nsec), float(period), frame_id, arrays)


def last_stamp_ns(data: bytes | memoryview) -> int:
    """The acquisition time (ns) of a block's last sample, from its header and length alone."""
    buf = memoryview(data)
    if len(buf) < 16 or not buf[1] & 1:
        raise BlockError("not a little-endian R30ABlock")
    body = buf[4:]
    sec, nsec, flen = struct.unpack_from("<iII", body, 0)
    pos = 12 + flen
    pos += _pad(pos, 8)
    (period,) = struct.unpack_from("<d", body, pos)
    pos += 8
    pos += _pad(pos, 4)
    (n,) = struct.unpack_from("<I", body, pos)
    return int(sec) * 10**9 + int(nsec) + round(max(n - 1, 0) * period * 1e9)
