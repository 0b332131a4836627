"""The raw messages of a finished MCAP file, fast: through its summary's chunk index and each
chunk's message indexes, whole channels at once with numpy.

rollwing_ros.bag.salvage reads any file, damaged or not, and builds a message object per record
(some 5-10 us each: a 15-minute run at 1 kHz is a million of them). A file its writer finished
has a summary (read with the mcap library: schemas, channels, statistics and the chunk index),
and after each chunk a message index per channel: the log time and the offset of each of the
channel's messages within the uncompressed chunk (https://mcap.dev/spec, Message Index). So a
chunk is read where the chunk index says, decompressed, its size and CRC checked (as salvage
checks them), and each wanted channel's messages taken at once from its index: a message record
at each offset (opcode, length, channel id checked for every one, vectorised), its data behind
the 31 bytes of record header and message fields.

Anything unexpected (no summary, a chunk or index that does not check, counts that differ from
the summary's statistics) returns None, and the caller reads the file with the salvaging scanner
instead: this is a fast path, never a second opinion.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path
from typing import Any

import numpy as np
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.records import Chunk
from numpy.typing import NDArray

_RECORD = struct.Struct("<BQ")
_INDEX_HEAD = struct.Struct("<BQHI")  # opcode, length, channel id, entries length
_INDEX_ENTRY = np.dtype([("log", "<u8"), ("offset", "<u8")])
#: A message record: opcode (1), length (8), channel id (2), sequence (4), log and publish time
#: (8 + 8), then the data.
HEADER = 31


@dataclass
class Channel:
    """One channel's messages in file order: log times (ns) and the data, as a block of rows when
    every message has the same length, else as bytes."""

    log_ns: NDArray[np.int64]
    block: NDArray[np.uint8] | None = None
    datas: list[bytes] | None = None

    def __len__(self) -> int:
        return int(self.log_ns.shape[0])

    def messages(self) -> list[bytes]:
        if self.datas is not None:
            return self.datas
        assert self.block is not None
        return [row.tobytes() for row in self.block]


@dataclass
class Walked:
    """One file's wanted channels, with its schemas and channels."""

    schemas: dict[int, Any]
    channels: dict[int, Any]
    messages: dict[int, Channel] = field(default_factory=dict)
    #: Messages per channel id, as the summary's statistics count them.
    counts: dict[int, int] = field(default_factory=dict)


def _decompress(chunk: Chunk) -> bytes | None:
    if chunk.compression == "zstd":
        import zstandard

        raw: bytes = zstandard.decompress(chunk.data, chunk.uncompressed_size)
    elif chunk.compression == "lz4":
        import lz4.frame

        raw = lz4.frame.decompress(chunk.data)
    elif chunk.compression == "":
        raw = bytes(chunk.data)
    else:
        return None
    if len(raw) != chunk.uncompressed_size:
        return None
    if chunk.uncompressed_crc and zlib.crc32(raw) != chunk.uncompressed_crc:
        return None
    return raw


def _index(data: bytes, at: int, cid: int) -> NDArray[Any] | None:
    """The entries of the message index record of channel ``cid`` at file offset ``at``."""
    if at + _INDEX_HEAD.size > len(data):
        return None
    op, length, index_cid, entries = _INDEX_HEAD.unpack_from(data, at)
    start = at + _INDEX_HEAD.size
    if (
        op != Opcode.MESSAGE_INDEX
        or index_cid != cid
        or entries % 16
        or entries + 6 != length
        or start + entries > len(data)
    ):
        return None
    return np.frombuffer(data, dtype=_INDEX_ENTRY, count=entries // 16, offset=start)


def _take(raw: bytes, entries: NDArray[Any], cid: int) -> tuple[NDArray[Any], NDArray[Any]] | None:
    """(log times, [offset, end) of the data) of a channel's messages in one chunk, checked."""
    buf = np.frombuffer(raw, dtype=np.uint8)
    off = entries["offset"].astype(np.int64)
    if off.shape[0] == 0:
        return np.zeros(0, dtype=np.int64), np.zeros((0, 2), dtype=np.int64)
    if off.min() < 0 or off.max() + HEADER > buf.shape[0]:
        return None
    head = buf[off[:, None] + np.arange(HEADER)]  # (n, 31)
    opcode = head[:, 0]
    length = head[:, 1:9].copy().view("<u8")[:, 0].astype(np.int64)
    channel = head[:, 9:11].copy().view("<u2")[:, 0]
    log = head[:, 15:23].copy().view("<u8")[:, 0].astype(np.int64)
    end = off + 9 + length
    if (
        np.any(opcode != Opcode.MESSAGE)
        or np.any(channel != cid)
        or np.any(length < 22)
        or end.max() > buf.shape[0]
    ):
        return None
    return log, np.column_stack([off + HEADER, end])


def walk(path: str | Path, wanted: set[str]) -> Walked | None:
    """The messages of ``wanted`` topics in ``path``, or None if the file is not a finished,
    sound, indexed MCAP file (see the module docstring)."""
    try:
        data = Path(path).read_bytes()
        summary = make_reader(BytesIO(data)).get_summary()
    except Exception:  # no summary, or one the library cannot read: the salvaging scan decides
        return None
    if summary is None or not summary.chunk_indexes or summary.statistics is None:
        return None
    keep = [cid for cid, ch in summary.channels.items() if ch.topic in wanted]
    stats = dict(summary.statistics.channel_message_counts)
    logs: dict[int, list[NDArray[Any]]] = {cid: [] for cid in keep}
    spans: dict[int, list[tuple[bytes, NDArray[Any]]]] = {cid: [] for cid in keep}
    try:
        for ci in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset):
            pos = ci.chunk_start_offset
            if pos + 9 > len(data):
                return None
            opcode, length = _RECORD.unpack_from(data, pos)
            if opcode != Opcode.CHUNK or pos + 9 + length > len(data):
                return None
            mine = [cid for cid in keep if cid in ci.message_index_offsets]
            if not mine:
                continue
            raw = _decompress(Chunk.read(ReadDataStream(BytesIO(data[pos + 9 : pos + 9 + length]))))
            if raw is None:
                return None
            for cid in mine:
                entries = _index(data, ci.message_index_offsets[cid], cid)
                taken = None if entries is None else _take(raw, entries, cid)
                if taken is None:
                    return None
                logs[cid].append(taken[0])
                spans[cid].append((raw, taken[1]))
    except Exception:  # a chunk record the library cannot parse
        return None
    out = Walked(dict(summary.schemas), dict(summary.channels), {}, stats)
    for cid in keep:
        log = np.concatenate(logs[cid]) if logs[cid] else np.zeros(0, dtype=np.int64)
        if log.shape[0] != stats.get(cid, 0):
            return None
        out.messages[cid] = _gather(log, spans[cid])
    return out


def _gather(log: NDArray[np.int64], spans: list[tuple[bytes, NDArray[Any]]]) -> Channel:
    """A channel's data from its chunks: a block of rows if all have one length."""
    sizes = np.concatenate([s[:, 1] - s[:, 0] for _, s in spans]) if spans else np.zeros(0)
    if sizes.shape[0] and np.all(sizes == sizes[0]):
        size = int(sizes[0])
        rows = []
        for raw, s in spans:
            buf = np.frombuffer(raw, dtype=np.uint8)
            index_type = np.int32 if buf.shape[0] < 2**31 - size else np.int64
            starts: Any = s[:, 0:1].astype(index_type)
            rows.append(buf[starts + np.arange(size, dtype=index_type)])
        return Channel(log, block=np.concatenate(rows))
    datas = [raw[a:b] for raw, s in spans for a, b in s.tolist()]
    return Channel(log, datas=datas)
