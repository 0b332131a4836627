"""Serialise a batch of R30A samples to CDR in one vectorised pass, for publishing as bytes.

The twin publishes the R30A channel at 1 kHz of sim time, many thousands of messages per second of
wall time when it runs faster than real time. Filling an rclpy message and letting rclpy convert
and serialise it costs about 9 us a message; publishing ready CDR bytes costs about 1.5 us. The
layout of rollwing_msgs/R30AChannel (with a fixed frame_id) does not change from one message to the
next, so :class:`R30ACdr` finds each field's byte offset once, by serialising probe messages with
rclpy itself, and then writes a whole batch into a numpy structured array with those offsets. The
bytes are rclpy's except for the alignment padding, which rclpy leaves uninitialised and this
writes as zeros (tests/test_cdr_batch.py compares them and deserialises them with rclpy), so every
subscriber, the recorder and any bag reader see the same messages as before.
"""

from __future__ import annotations

import struct
from typing import Any

import numpy as np
from numpy.typing import NDArray
from rclpy.serialization import serialize_message
from rollwing_msgs.msg import R30AChannel

#: (field, numpy little-endian format, struct format) of every value written per sample.
FIELDS = (
    ("sec", "<i4", "<i"),
    ("nanosec", "<u4", "<I"),
    ("output_voltage", "<f8", "<d"),
    ("excitation_voltage", "<f8", "<d"),
    ("adc_code", "<i4", "<i"),
    ("angle", "<f8", "<d"),
    ("roll_rate", "<f8", "<d"),
    ("status", "u1", "<B"),
)


def _probe(frame_id: str, **values: Any) -> bytes:
    m = R30AChannel()
    m.header.frame_id = frame_id
    m.header.stamp.sec = values.pop("sec", 0)
    m.header.stamp.nanosec = values.pop("nanosec", 0)
    for k, v in values.items():
        setattr(m, k, v)
    return bytes(serialize_message(m))


class R30ACdr:
    """CDR bytes of R30AChannel messages with frame ``frame_id``, a batch at a time."""

    def __init__(self, frame_id: str):
        self.frame_id = frame_id
        self.template = _probe(frame_id)
        if self.template[1] != 1:
            raise ValueError("expected little-endian CDR from rclpy")
        self.size = len(self.template)
        offsets = [self._locate(frame_id, name, fmt) for name, _, fmt in FIELDS]
        self.dtype = np.dtype(
            {
                "names": [f[0] for f in FIELDS],
                "formats": [f[1] for f in FIELDS],
                "offsets": offsets,
                "itemsize": self.size,
            }
        )
        # What is not a field, the encapsulation header or the frame_id is alignment padding,
        # which rclpy leaves uninitialised: zero it, as a deterministic CDR writer does.
        meaning = np.zeros(self.size, dtype=bool)
        frame = 4 + 8  # encapsulation header, stamp; then the string's length and characters
        meaning[: frame + 4 + len(frame_id.encode()) + 1] = True
        for (_, fmt, _), at in zip(FIELDS, offsets, strict=True):
            meaning[at : at + np.dtype(fmt).itemsize] = True
        self.padding = ~meaning
        template = np.frombuffer(self.template, dtype=np.uint8).copy()
        template[self.padding] = 0
        self.template = template.tobytes()

    def _locate(self, frame_id: str, name: str, fmt: str) -> int:
        """The byte offset of field ``name``: the one place where three probe messages carrying
        three distinctive values of it all hold those values' bytes. (rclpy leaves padding bytes
        uninitialised, so neither a diff against a template nor one probe would do.)"""
        size = struct.calcsize(fmt)
        places: set[int] | None = None
        for fill, last in ((0xA5, 0x25), (0x5A, 0x1A), (0x3C, 0x7E)):
            marker = struct.unpack(fmt, bytes([fill] * (size - 1) + [last]))[0]
            data = _probe(frame_id, **{name: marker})
            packed = struct.pack(fmt, marker)
            here = {i for i in range(len(data) - size + 1) if data[i : i + size] == packed}
            places = here if places is None else places & here
        if places is None or len(places) != 1:
            raise ValueError(f"cannot locate R30AChannel.{name} in its CDR layout")
        return places.pop()

    def serialize(
        self,
        stamps: NDArray[np.floating[Any]],
        output_voltage: NDArray[np.floating[Any]],
        excitation_voltage: NDArray[np.floating[Any]],
        adc_code: NDArray[np.integer[Any]],
        angle: NDArray[np.floating[Any]],
        roll_rate: NDArray[np.floating[Any]],
        status: NDArray[np.integer[Any]],
    ) -> bytes:
        """The messages back to back, ``self.size`` bytes each; stamps in seconds (>= 0)."""
        sec = np.floor(stamps)
        nsec = np.minimum(np.rint((stamps - sec) * 1e9), 999_999_999)
        return self.serialize_ns(
            sec.astype(np.int64) * 1_000_000_000 + nsec.astype(np.int64),
            output_voltage,
            excitation_voltage,
            adc_code,
            angle,
            roll_rate,
            status,
        )

    def serialize_ns(
        self,
        stamps_ns: NDArray[np.integer[Any]],
        output_voltage: NDArray[np.floating[Any]],
        excitation_voltage: NDArray[np.floating[Any]],
        adc_code: NDArray[np.integer[Any]],
        angle: NDArray[np.floating[Any]],
        roll_rate: NDArray[np.floating[Any]],
        status: NDArray[np.integer[Any]],
    ) -> bytes:
        """:meth:`serialize` with the stamps as integer nanoseconds, kept exactly (a wall-clock
        stamp in float seconds is good to a few hundred ns only): for samples whose stamps come
        as integers, such as those of a recorded R30ABlock."""
        sec, nsec = np.divmod(np.asarray(stamps_ns, dtype=np.int64), 1_000_000_000)
        return self._fill(
            sec, nsec, output_voltage, excitation_voltage, adc_code, angle, roll_rate, status
        )

    def _fill(self, sec: NDArray[np.int64], nsec: NDArray[np.int64], *values: Any) -> bytes:
        n = sec.shape[0]
        buf = np.frombuffer(self.template * n, dtype=np.uint8).copy()
        out = buf.view(self.dtype)  # writes go into buf, whose padding stays as in the template
        out["sec"] = sec
        out["nanosec"] = nsec
        for (name, _, _), v in zip(FIELDS[2:], values, strict=True):
            out[name] = v
        return buf.tobytes()
