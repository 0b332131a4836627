"""Everything intact in an MCAP file, whatever happened to it: the salvaging scanner.

A file cut off by SIGKILL has no summary; a file with damaged bytes has a chunk that no longer
decompresses or fails its CRC. :func:`scan` walks the file record by record and checks each one
(bounds, a parse that uses exactly the record's length, for a chunk its decompression and the CRC
of its records). At a record that fails it resynchronises: it searches on from the next byte for
the next chunk that passes every check (or the summary the footer points to), and skips only the
bytes in between, saying where and why. So a bag with 4 KB damaged in the middle gives back every
chunk but the damaged one, and a truncated bag every chunk before the cut.

Channels and schemas are taken from every intact chunk, from the summary section when the footer
is intact, and, for a message whose channel record was in a damaged chunk, from the bag's
metadata.yaml (``rollwing.channels/<file>`` of ``rollwing_ros.bag.writer``: the topic by channel
id, its type and QoS from the topic list, the definition from the message packages).

The MCAP format: https://mcap.dev/spec (records: opcode u8, length u64 LE, content).
"""

from __future__ import annotations

import json
import struct
import zlib
from collections.abc import Iterator
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path
from typing import Any

import yaml
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import (
    Attachment,
    AttachmentIndex,
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    Message,
    MessageIndex,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)

MAGIC = b"\x89MCAP0\r\n"
_RECORD = struct.Struct("<BQ")
_MESSAGE = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time
_FOOTER_LEN = 1 + 8 + 20  # opcode, length, summary start, summary offset start, crc

_READERS: dict[int, Any] = {
    Opcode.ATTACHMENT: Attachment.read,
    Opcode.ATTACHMENT_INDEX: AttachmentIndex.read,
    Opcode.CHANNEL: Channel.read,
    Opcode.CHUNK: Chunk.read,
    Opcode.CHUNK_INDEX: ChunkIndex.read,
    Opcode.DATA_END: DataEnd.read,
    Opcode.FOOTER: Footer.read,
    Opcode.HEADER: Header.read,
    Opcode.MESSAGE_INDEX: MessageIndex.read,
    Opcode.METADATA: Metadata.read,
    Opcode.METADATA_INDEX: MetadataIndex.read,
    Opcode.SCHEMA: Schema.read,
    Opcode.STATISTICS: Statistics.read,
    Opcode.SUMMARY_OFFSET: SummaryOffset.read,
}


class BadRecord(ValueError):
    """A record that fails a check (the message says which)."""


@dataclass
class Skipped:
    """Bytes of a file that could not be read."""

    offset: int
    length: int
    reason: str

    def __str__(self) -> str:
        return f"{self.length} bytes at offset {self.offset} skipped: {self.reason}"


@dataclass
class Scan:
    """What :func:`scan` found in one file."""

    path: Path
    size: int
    header: Header | None = None
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: list[Message] = field(default_factory=list)
    metadata: list[Metadata] = field(default_factory=list)
    #: Chunks read intact, and the messages of each.
    chunks: int = 0
    chunk_messages: list[int] = field(default_factory=list)
    skipped: list[Skipped] = field(default_factory=list)
    #: The footer and the summary are intact: the writer finished the file.
    finished: bool = False
    #: Messages whose channel is known nowhere (they are not in ``messages``).
    orphans: int = 0

    @property
    def intact(self) -> bool:
        """Finished, nothing skipped, nothing orphaned."""
        return self.finished and not self.skipped and not self.orphans

    def problems(self) -> list[str]:
        """What is wrong with the file, one line each (empty for an intact file)."""
        out = [f"{self.path}: {s}" for s in self.skipped]
        if self.orphans:
            out.append(f"{self.path}: {self.orphans} messages of unknown channels dropped")
        if not self.finished and not self.skipped and self.size:
            out.append(f"{self.path}: no summary (the writer did not finish the file)")
        return out

    def topic_of(self, message: Message) -> str:
        return self.channels[message.channel_id].topic

    def channel_counts(self) -> dict[int, int]:
        """The messages read of each channel id (0 for a channel without any)."""
        counts = dict.fromkeys(self.channels, 0)
        for m in self.messages:
            counts[m.channel_id] = counts.get(m.channel_id, 0) + 1
        return counts


def _parse(data: bytes | memoryview, pos: int) -> tuple[int, int, Any]:
    """The record at ``pos``: (opcode, total length, parsed record); raises BadRecord."""
    n = len(data)
    if pos + 9 > n:
        raise BadRecord(f"the file ends inside a record header ({n - pos} bytes left)")
    opcode, length = _RECORD.unpack_from(data, pos)
    end = pos + 9 + length
    if end > n:
        raise BadRecord(
            f"a record of {length} bytes (opcode 0x{opcode:02x}) runs past the end of the file "
            f"({n - pos - 9} bytes left): the file is truncated"
        )
    content = data[pos + 9 : end]
    stream = ReadDataStream(BytesIO(content))
    try:
        if opcode == Opcode.MESSAGE:
            rec = Message.read(stream, length)
        elif opcode in _READERS:
            rec = _READERS[opcode](stream)
        else:
            raise BadRecord(f"unknown opcode 0x{opcode:02x}")
    except BadRecord:
        raise
    except Exception as err:  # a parse that runs off its record
        raise BadRecord(f"opcode 0x{opcode:02x} unreadable ({type(err).__name__})") from err
    if stream.count != length:
        raise BadRecord(f"opcode 0x{opcode:02x}: {stream.count} of {length} bytes parsed")
    return opcode, end - pos, rec


def chunk_records(chunk: Chunk) -> list[Any]:
    """The schemas, channels and messages of a chunk, checked: decompression, size, CRC and the
    bounds of every record inside; raises BadRecord."""
    try:
        if chunk.compression == "zstd":
            import zstandard

            raw = zstandard.decompress(chunk.data, chunk.uncompressed_size)
        elif chunk.compression == "lz4":
            import lz4.frame

            raw = lz4.frame.decompress(chunk.data)
        elif chunk.compression == "":
            raw = chunk.data
        else:
            raise BadRecord(f"chunk compression {chunk.compression[:20]!r} unknown")
    except BadRecord:
        raise
    except Exception as err:
        raise BadRecord(f"chunk does not decompress ({type(err).__name__}: {err})") from err
    if len(raw) != chunk.uncompressed_size:
        raise BadRecord(f"chunk decompresses to {len(raw)} bytes, not {chunk.uncompressed_size}")
    if chunk.uncompressed_crc and zlib.crc32(raw) != chunk.uncompressed_crc:
        raise BadRecord("chunk CRC mismatch")
    out: list[Any] = []
    pos, n = 0, len(raw)
    while pos < n:
        if pos + 9 > n:
            raise BadRecord("a record inside the chunk is cut off")
        opcode, length = _RECORD.unpack_from(raw, pos)
        if opcode == Opcode.MESSAGE and 22 <= length <= n - pos - 9:
            cid, seq, log_time, pub_time = _MESSAGE.unpack_from(raw, pos + 9)
            end = pos + 9 + length
            out.append(Message(cid, log_time, raw[pos + 31 : end], pub_time, seq))
            pos = end
            continue
        opcode, size, rec = _parse(raw, pos)
        if opcode not in (Opcode.SCHEMA, Opcode.CHANNEL):
            raise BadRecord(f"opcode 0x{opcode:02x} inside a chunk")
        out.append(rec)
        pos += size
    return out


def _summary(data: bytes, scan: Scan) -> int | None:
    """Schemas and channels from the summary section, if the footer is intact; returns where
    the summary starts (None: no valid footer)."""
    n = len(data)
    if n < 8 + _FOOTER_LEN + 8 or data[-8:] != MAGIC:
        return None
    try:
        opcode, _size, footer = _parse(data, n - 8 - _FOOTER_LEN)
    except BadRecord:
        return None
    if opcode != Opcode.FOOTER or not (8 <= footer.summary_start <= n - 8 - _FOOTER_LEN):
        return None
    start, end = footer.summary_start, n - 8 - _FOOTER_LEN
    if footer.summary_crc:
        crc = zlib.crc32(data[start : n - 8 - 4])
        if crc != footer.summary_crc:
            return None
    pos = start
    try:
        while pos < end:
            opcode, size, rec = _parse(data, pos)
            if opcode == Opcode.SCHEMA:
                scan.schemas.setdefault(rec.id, rec)
            elif opcode == Opcode.CHANNEL:
                scan.channels.setdefault(rec.id, rec)
            pos += size
    except BadRecord:
        return None
    scan.finished = True
    return start


def _resync(data: bytes, start: int, summary_start: int | None) -> tuple[int, Any]:
    """The next offset at or after ``start`` where a checked chunk (or the summary) begins, with
    the chunk's records; (len(data), None) if there is none."""
    n = len(data)
    chunk_op = bytes([Opcode.CHUNK])
    pos = start
    limit = summary_start if summary_start is not None else n
    while True:
        pos = data.find(chunk_op, pos, limit)
        if pos < 0:
            return (summary_start if summary_start is not None else n), None
        if pos + 9 <= n:
            length = _RECORD.unpack_from(data, pos)[1]
            if pos + 9 + length <= n:
                try:
                    _op, _size, chunk = _parse(data, pos)
                    return pos, (chunk, chunk_records(chunk))
                except BadRecord:
                    pass
        pos += 1


def scan(path: str | Path, channel_hint: dict[int, tuple[Channel, Schema]] | None = None) -> Scan:
    """Read everything intact in one MCAP file (see the module docstring); never raises for
    damage, only for a file that cannot be opened (OSError)."""
    p = Path(path)
    data = p.read_bytes()
    out = Scan(p, len(data))
    n = len(data)
    if n == 0:
        out.skipped.append(Skipped(0, 0, "the file is empty"))
        return out
    summary_start = _summary(data, out)
    end = summary_start if summary_start is not None else n
    if data[:8] == MAGIC:
        pos = 8
    else:
        pos, found = _resync(data, 0, summary_start)
        out.skipped.append(Skipped(0, pos, "no MCAP magic at the start"))
        if found is not None:
            pos = _take_chunk(out, pos, data, found)
    while pos < end:
        try:
            opcode, size, rec = _parse(data, pos)
            if opcode == Opcode.CHUNK:
                records = chunk_records(rec)
            elif opcode == Opcode.FOOTER:
                break
        except BadRecord as err:
            nxt, found = _resync(data, pos + 1, summary_start)
            out.skipped.append(Skipped(pos, nxt - pos, str(err)))
            pos = nxt
            if found is not None:
                pos = _take_chunk(out, pos, data, found)
            continue
        if opcode == Opcode.CHUNK:
            _keep(out, records, chunk=True)
        elif opcode == Opcode.HEADER:
            out.header = rec
        elif opcode in (Opcode.SCHEMA, Opcode.CHANNEL, Opcode.MESSAGE):
            _keep(out, [rec])
        elif opcode == Opcode.METADATA:
            out.metadata.append(rec)
        pos += size
    _place(out, channel_hint or {})
    return out


def _take_chunk(out: Scan, pos: int, data: bytes, found: tuple[Any, list[Any]]) -> int:
    _chunk, records = found
    _keep(out, records, chunk=True)
    return pos + 9 + _RECORD.unpack_from(data, pos)[1]


def _keep(out: Scan, records: list[Any], chunk: bool = False) -> None:
    if chunk:
        out.chunks += 1
        out.chunk_messages.append(sum(isinstance(r, Message) for r in records))
    for rec in records:
        if isinstance(rec, Message):
            out.messages.append(rec)
        elif isinstance(rec, Channel):
            out.channels.setdefault(rec.id, rec)
        elif isinstance(rec, Schema):
            out.schemas.setdefault(rec.id, rec)


def _place(out: Scan, hint: dict[int, tuple[Channel, Schema]]) -> None:
    """Give every message a known channel (from the hint if need be); drop the rest."""
    missing = {m.channel_id for m in out.messages} - set(out.channels)
    for cid in missing & set(hint):
        ch, schema = hint[cid]
        sid = next((s.id for s in out.schemas.values() if s.name == schema.name), None)
        if sid is None:
            sid = max([0, *out.schemas, *(h[1].id for h in hint.values())]) + 1
            out.schemas[sid] = Schema(
                id=sid, name=schema.name, encoding=schema.encoding, data=schema.data
            )
        out.channels[cid] = Channel(
            id=cid,
            topic=ch.topic,
            message_encoding=ch.message_encoding,
            metadata=ch.metadata,
            schema_id=sid,
        )
    for ch in list(out.channels.values()):
        if ch.schema_id and ch.schema_id not in out.schemas:
            del out.channels[ch.id]
    if missing - set(out.channels):
        kept = [m for m in out.messages if m.channel_id in out.channels]
        out.orphans += len(out.messages) - len(kept)
        out.messages = kept


# ---------------------------------------------------------------- bags (directories)
def bag_files(path: str | Path) -> list[Path]:
    """The .mcap files of a bag given as its directory (in the order of metadata.yaml, else by
    split index) or as one file. Raises FileNotFoundError."""
    p = Path(path)
    if p.is_dir():
        meta = read_metadata(p)
        listed = [p / f for f in meta.get("relative_file_paths", [])] if meta else []
        found = sorted(p.glob("*.mcap"), key=_split_index)
        files = [f for f in listed if f.exists()] + [f for f in found if f not in listed]
        if not files:
            raise FileNotFoundError(f"{p}: no .mcap file in this bag directory")
        return files
    if not p.exists():
        raise FileNotFoundError(f"{p}: no such bag")
    return [p]


def _split_index(f: Path) -> tuple[int, str]:
    stem = f.stem
    head, _, idx = stem.rpartition("_")
    return (int(idx), head) if head and idx.isdigit() else (-1, stem)


def read_metadata(directory: Path) -> dict[str, Any] | None:
    """The rosbag2_bagfile_information of a bag directory, or None (absent or unreadable)."""
    try:
        raw = yaml.safe_load((directory / "metadata.yaml").read_text())
        info = raw["rosbag2_bagfile_information"]
        return info if isinstance(info, dict) else None
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        return None


def channel_hint(meta: dict[str, Any] | None, file_name: str) -> dict[int, tuple[Channel, Schema]]:
    """Channels of one file of a bag, from its metadata.yaml (see the module docstring)."""
    if not meta:
        return {}
    try:
        ids = json.loads(meta.get("custom_data", {}).get(f"rollwing.channels/{file_name}", "{}"))
        topics = {
            t["topic_metadata"]["name"]: t["topic_metadata"]
            for t in meta.get("topics_with_message_count", [])
        }
    except (ValueError, TypeError, KeyError, AttributeError):
        return {}
    from rollwing_ros.interfaces.definitions import DefinitionError, full_definition

    out: dict[int, tuple[Channel, Schema]] = {}
    for key, topic in ids.items():
        tm = topics.get(topic)
        if tm is None:
            continue
        try:
            definition = full_definition(tm["type"])
        except (DefinitionError, ImportError, ValueError, KeyError):
            continue
        qos = yaml.safe_dump(tm.get("offered_qos_profiles", []), sort_keys=False).strip()
        cid = int(key)
        meta_ch = {
            "offered_qos_profiles": qos,
            "topic_type_hash": str(tm.get("type_description_hash", "")),
        }
        out[cid] = (
            Channel(id=cid, topic=topic, message_encoding="cdr", metadata=meta_ch, schema_id=0),
            Schema(id=0, name=tm["type"], encoding="ros2msg", data=definition.encode()),
        )
    return out


def scan_bag(path: str | Path, meta: dict[str, Any] | None = None) -> Iterator[Scan]:
    """:func:`scan` of every file of a bag, in order, with the hints of its metadata.yaml
    (``meta``, if the caller has read it already)."""
    files = bag_files(path)
    if meta is None and Path(path).is_dir():
        meta = read_metadata(files[0].parent)
    for f in files:
        yield scan(f, channel_hint(meta, f.name))


__all__ = [
    "BadRecord",
    "Scan",
    "Skipped",
    "bag_files",
    "channel_hint",
    "chunk_records",
    "read_metadata",
    "scan",
    "scan_bag",
]
