"""What a bag holds, as ``ros2 bag info`` prints it: files, size, duration, start, end, message
count and per topic its type, count and offered QoS.

Each file is described from its MCAP summary (statistics and channels) when the writer finished
it, and by scanning it (rollwing_ros.bag.salvage) when not, or when asked to (``scan=True``). The
table says which, and what could not be read.

A summary is what the writer meant to write, not what the disk holds (issue 26: a bag with a
corrupted chunk was reported whole, 106,416 messages, exit 0). So by default every chunk the
summary indexes is also verified (:func:`verify_chunks`): read where the chunk index says,
decompressed, its size and CRC checked, and its message indexes read and summed against the
summary's statistics; and the summary's own CRC. A 1 GB bag takes about a second
(scripts/bench/bench_bag_info.py). A damaged chunk is a problem line, and the counts, times and
topics are those of the intact chunks (the message indexes, stored after each chunk, say what each
chunk holds); if the indexes themselves do not check, the file is scanned instead.
``summary_only=True`` (``--summary-only``) is the old fast path: the summary alone, said so in the
table (``Read: ... from its summary only (chunks not verified)``).

For the R30A blocks (/r30a/block, rollwing_msgs/R30ABlock) a scanned file also says how many
samples its blocks hold (``Samples:``; the scan has every message in hand). A summary counts
messages only, so a file described from its summary leaves the samples unsaid rather than
reading every chunk for them.
"""

from __future__ import annotations

import datetime as dt
import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.reader import make_reader

from rollwing_ros.bag.r30a import BLOCK_TYPE
from rollwing_ros.bag.salvage import Scan, bag_files, channel_hint, read_metadata, scan
from rollwing_ros.interfaces.qos import parse_profiles
from rollwing_ros.interfaces.r30a_block import BlockError, decode


@dataclass
class TopicSummary:
    name: str
    type: str
    count: int = 0
    qos: list[dict[str, Any]] = field(default_factory=list)
    #: For R30A blocks: the samples they hold (None: not known, the file was not scanned).
    samples: int | None = None


@dataclass
class FileSummary:
    path: Path
    size: int
    source: str  # "summary" (verified unless summary_only) or "scan"
    start_ns: int | None
    end_ns: int | None
    count: int
    topics: dict[str, TopicSummary]
    problems: list[str] = field(default_factory=list)
    #: For a file read from its summary: whether its chunks were verified.
    verified: bool = False


@dataclass
class BagInfo:
    path: Path
    files: list[FileSummary]
    distro: str = ""

    @property
    def count(self) -> int:
        return sum(f.count for f in self.files)

    @property
    def start_ns(self) -> int | None:
        starts = [f.start_ns for f in self.files if f.start_ns is not None]
        return min(starts) if starts else None

    @property
    def end_ns(self) -> int | None:
        ends = [f.end_ns for f in self.files if f.end_ns is not None]
        return max(ends) if ends else None

    @property
    def problems(self) -> list[str]:
        return [p for f in self.files for p in f.problems]

    def topics(self) -> dict[str, TopicSummary]:
        out: dict[str, TopicSummary] = {}
        for f in self.files:
            for t in f.topics.values():
                agg = out.get(t.name)
                if agg is None:
                    out[t.name] = TopicSummary(t.name, t.type, t.count, t.qos, t.samples)
                    continue
                agg.count += t.count
                # the samples of a topic are known only if every file says them
                if agg.samples is None or t.samples is None:
                    agg.samples = None
                else:
                    agg.samples += t.samples
        return out

    def as_dict(self) -> dict[str, Any]:
        return {
            "bag": str(self.path),
            "files": [
                {
                    "path": f.path.name,
                    "size": f.size,
                    "source": f.source,
                    "verified": f.source == "scan" or f.verified,
                    "message_count": f.count,
                    "problems": f.problems,
                }
                for f in self.files
            ],
            "start_ns": self.start_ns,
            "end_ns": self.end_ns,
            "message_count": self.count,
            "topics": {
                t.name: {
                    "type": t.type,
                    "count": t.count,
                    "qos": t.qos,
                    **({"samples": t.samples} if t.samples is not None else {}),
                }
                for t in self.topics().values()
            },
            "problems": self.problems,
        }


def bag_info(path: str | Path, force_scan: bool = False, summary_only: bool = False) -> BagInfo:
    """Describe a bag directory or one .mcap file (raises FileNotFoundError): from each file's
    summary, its chunks verified unless ``summary_only``; by scanning a file without a summary,
    or whose message indexes do not check, or every file with ``force_scan``."""
    files = bag_files(path)
    meta = read_metadata(files[0].parent) if Path(path).is_dir() else None
    out = []
    for f in files:
        summary = None if force_scan else _from_summary(f, verify=not summary_only)
        out.append(summary if summary is not None else _from_scan(f, meta))
    return BagInfo(Path(path), out, str((meta or {}).get("ros_distro", "")))


_RECORD = struct.Struct("<BQ")  # opcode, length
_CHUNK_HEAD = struct.Struct("<QQQI")  # start, end, uncompressed size, uncompressed CRC
_INDEX_HEAD = struct.Struct("<BQHI")  # opcode, length, channel id, entries length
_FOOTER = struct.Struct("<BQQQI")  # opcode, length, summary start, summary offset start, CRC


@dataclass
class Verified:
    """What :func:`verify_chunks` found: the problem lines, and per channel id the messages the
    damaged chunks hold by their message indexes (None: an index did not check either, so only a
    scan can tell what is intact); the intact chunks' first and last log times."""

    problems: list[str] = field(default_factory=list)
    lost: dict[int, int] | None = field(default_factory=dict)
    start_ns: int | None = None
    end_ns: int | None = None


def _decompressed(compression: str, data: bytes, size: int) -> bytes:
    if compression == "zstd":
        import zstandard

        out: bytes = zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
        return out
    if compression == "lz4":
        import lz4.frame

        return bytes(lz4.frame.decompress(data))
    if compression == "":
        return data
    raise ValueError(f"unknown compression {compression!r}")


def _check_chunk(rec: memoryview) -> str | None:
    """What is wrong with the chunk record ``rec`` (opcode, length, body), or None."""
    if len(rec) < 9 + _CHUNK_HEAD.size + 4:
        return "chunk record cut short"
    opcode, length = _RECORD.unpack_from(rec, 0)
    if opcode != Opcode.CHUNK or 9 + length != len(rec):
        return "no chunk record where the chunk index points"
    _start, _end, size, crc = _CHUNK_HEAD.unpack_from(rec, 9)
    at = 9 + _CHUNK_HEAD.size
    (n,) = struct.unpack_from("<I", rec, at)
    if at + 4 + n + 8 > len(rec):
        return "chunk header out of bounds"
    compression = bytes(rec[at + 4 : at + 4 + n]).decode("utf-8", "replace")
    at += 4 + n
    (records,) = struct.unpack_from("<Q", rec, at)
    if at + 8 + records != len(rec):
        return "chunk records out of bounds"
    try:
        raw = _decompressed(compression, bytes(rec[at + 8 :]), size)
    except Exception as err:  # zstd, lz4: each library its own error class
        return f"chunk does not decompress ({type(err).__name__}: {err})"
    if len(raw) != size:
        return f"chunk decompresses to {len(raw)} bytes, not {size}"
    if crc and zlib.crc32(raw) != crc:
        return "chunk CRC mismatch"
    return None


def verify_chunks(f: Path, summary: Any) -> Verified:
    """Check ``f`` against its ``summary``: every indexed chunk (see the module docstring), the
    message indexes after it against the statistics, the summary section's CRC."""
    out = Verified()
    counted: dict[int, int] = {}
    starts: list[int] = []
    ends: list[int] = []
    n = f.stat().st_size
    with open(f, "rb") as fh:
        for ci in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset):
            pos, length = ci.chunk_start_offset, ci.chunk_length
            # The chunk and the message indexes after it, in one read (a chunk at a time: a
            # 1 GB file is never held whole).
            fh.seek(pos)
            data = fh.read(length + ci.message_index_length)
            view = memoryview(data)
            at = f"{f}: chunk at offset {pos} (log time {ci.message_start_time}.."
            at += f"{ci.message_end_time})"
            why = "beyond the end of the file" if pos + length > n else _check_chunk(view[:length])
            per_channel: dict[int, int] = {}
            for cid, off in ci.message_index_offsets.items():
                off -= pos
                if off < length or off + _INDEX_HEAD.size > len(data):
                    per_channel = {}
                    break
                op, rec_len, index_cid, entries = _INDEX_HEAD.unpack_from(data, off)
                if (
                    op != Opcode.MESSAGE_INDEX
                    or index_cid != cid
                    or entries % 16
                    or entries + 6 != rec_len
                ):
                    per_channel = {}
                    break
                per_channel[cid] = entries // 16
            indexed = len(per_channel) == len(ci.message_index_offsets)
            if why is not None:
                lost = sum(per_channel.values())
                out.problems.append(
                    f"{at}: {why}" + (f": its {lost} messages not counted" if indexed else "")
                )
                if not indexed or out.lost is None:
                    out.lost = None
                else:
                    for cid, k in per_channel.items():
                        out.lost[cid] = out.lost.get(cid, 0) + k
                continue
            if not indexed:
                out.problems.append(f"{at}: its message index does not check")
                out.lost = None
                continue
            for cid, k in per_channel.items():
                counted[cid] = counted.get(cid, 0) + k
            if sum(per_channel.values()):
                starts.append(ci.message_start_time)
                ends.append(ci.message_end_time)
        if n >= 8 + _FOOTER.size:
            fh.seek(n - 8 - _FOOTER.size)
            _op, _len, summary_start, _offsets, crc = _FOOTER.unpack(fh.read(_FOOTER.size))
            if crc and 0 < summary_start < n:
                fh.seek(summary_start)
                if zlib.crc32(fh.read(n - 8 - 4 - summary_start)) != crc:
                    out.problems.append(f"{f}: summary CRC mismatch")
    if out.lost is not None:
        stats = summary.statistics.channel_message_counts
        for cid in set(stats) | set(counted) | set(out.lost):
            want = stats.get(cid, 0) - out.lost.get(cid, 0)
            if counted.get(cid, 0) != want:
                topic = getattr(summary.channels.get(cid), "topic", f"channel {cid}")
                out.problems.append(
                    f"{f}: {topic}: the chunks index {counted.get(cid, 0)} messages, the "
                    f"summary counts {stats.get(cid, 0)}"
                )
                out.lost = None
                break
    out.start_ns = min(starts) if starts else None
    out.end_ns = max(ends) if ends else None
    return out


def _from_summary(f: Path, verify: bool = True) -> FileSummary | None:
    try:
        with open(f, "rb") as fh:
            reader = make_reader(fh)
            summary = reader.get_summary()
    except (McapError, OSError, ValueError, EOFError, KeyError, TypeError):
        return None
    if summary is None or summary.statistics is None:
        return None
    st = summary.statistics
    checked = verify_chunks(f, summary) if verify else Verified()
    if checked.lost is None:
        return None  # the indexes do not say what is intact: the scan tells
    topics: dict[str, TopicSummary] = {}
    for cid, ch in summary.channels.items():
        schema = summary.schemas.get(ch.schema_id)
        t = topics.setdefault(
            ch.topic,
            TopicSummary(ch.topic, schema.name if schema else "", 0, _qos(ch.metadata)),
        )
        t.count += st.channel_message_counts.get(cid, 0) - checked.lost.get(cid, 0)
    count = st.message_count - sum(checked.lost.values())
    start, end = (
        (checked.start_ns, checked.end_ns)
        if checked.problems and verify
        else (st.message_start_time, st.message_end_time)
    )
    has = count > 0
    return FileSummary(
        f,
        f.stat().st_size,
        "summary",
        start if has else None,
        end if has else None,
        count,
        topics,
        checked.problems,
        verified=verify,
    )


def _from_scan(f: Path, meta: dict[str, Any] | None) -> FileSummary:
    sc = scan(f, channel_hint(meta, f.name))
    topics: dict[str, TopicSummary] = {}
    for cid, n in sc.channel_counts().items():
        ch = sc.channels[cid]
        schema = sc.schemas.get(ch.schema_id)
        t = topics.setdefault(
            ch.topic, TopicSummary(ch.topic, schema.name if schema else "", 0, _qos(ch.metadata))
        )
        t.count += n
    problems = sc.problems() + _count_samples(sc, topics)
    times = [m.log_time for m in sc.messages]
    return FileSummary(
        f,
        sc.size,
        "scan",
        min(times) if times else None,
        max(times) if times else None,
        len(sc.messages),
        topics,
        problems,
    )


def _count_samples(sc: Scan, topics: dict[str, TopicSummary]) -> list[str]:
    """Set the samples of each topic of R30A blocks from its scanned messages; the problem lines
    for blocks that do not decode."""
    blocks = {
        cid
        for cid, ch in sc.channels.items()
        if getattr(sc.schemas.get(ch.schema_id), "name", "") == BLOCK_TYPE
    }
    samples = dict.fromkeys((sc.channels[cid].topic for cid in blocks), 0)
    bad: dict[str, int] = {}
    for m in sc.messages:
        if m.channel_id in blocks:
            topic = sc.channels[m.channel_id].topic
            try:
                samples[topic] += len(decode(m.data))
            except BlockError:
                bad[topic] = bad.get(topic, 0) + 1
    for topic, n in samples.items():
        if topic in topics:
            topics[topic].samples = n
    return [
        f"{sc.path}: {topic}: {'a block' if n == 1 else f'{n} blocks'} undecodable (its samples "
        "not counted)"
        for topic, n in bad.items()
    ]


def _qos(metadata: dict[str, str]) -> list[dict[str, Any]]:
    try:
        return parse_profiles(metadata.get("offered_qos_profiles", ""))
    except ValueError:
        return []


def qos_text(profiles: list[dict[str, Any]]) -> str:
    """The offered QoS in short: reliability, durability, history (depth) of each publisher."""
    if not profiles:
        return "unknown"
    parts = []
    for p in profiles:
        text = f"{p.get('reliability', '?')}, {p.get('durability', '?')}"
        hist = str(p.get("history", "unknown"))  # unknown in what the graph offers (rosbag2 too)
        if hist != "unknown":
            text += f", {hist}" + (f" {p['depth']}" if hist == "keep_last" and "depth" in p else "")
        parts.append(text)
    uniq = sorted(set(parts))
    return "; ".join(uniq) + (f" ({len(profiles)} publishers)" if len(profiles) > 1 else "")


def _stamp(ns: int | None) -> str:
    if ns is None:
        return "-"
    t = dt.datetime.fromtimestamp(ns / 1e9, tz=dt.UTC)
    sec, frac = divmod(ns, 1_000_000_000)
    return f"{t.strftime('%b %d %Y %H:%M:%S')}.{frac:09d} ({sec}.{frac:09d})"


def _size(n: int) -> str:
    size = float(n)
    for unit in ("B", "KiB", "MiB", "GiB"):
        if size < 1024 or unit == "GiB":
            return f"{size:.1f} {unit}" if unit != "B" else f"{n} B"
        size /= 1024
    return f"{n} B"


def format_info(info: BagInfo) -> str:
    """The ``ros2 bag info`` table."""
    start, end = info.start_ns, info.end_ns
    duration = (end - start) / 1e9 if start is not None and end is not None else 0.0
    files = info.files
    pad = " " * 19
    lines = [
        f"Files:             {files[0].path.name}",
        *(f"{pad}{f.path.name}" for f in files[1:]),
        f"Bag size:          {_size(sum(f.size for f in files))}",
        "Storage id:        mcap",
        f"ROS Distro:        {info.distro or 'unknown'}",
        f"Duration:          {duration:.9f}s",
        f"Start:             {_stamp(start)}",
        f"End:               {_stamp(end)}",
        f"Messages:          {info.count}",
    ]
    topics = sorted(info.topics().values(), key=lambda t: t.name)
    for i, t in enumerate(topics):
        head = "Topic information: " if i == 0 else pad
        samples = f" | Samples: {t.samples}" if t.samples is not None else ""
        lines.append(
            f"{head}Topic: {t.name} | Type: {t.type} | Count: {t.count} | "
            f"Serialization Format: cdr | QoS: {qos_text(t.qos)}{samples}"
        )
    if not topics:
        lines.append("Topic information: (none)")
    for f in files:
        if f.source == "scan":
            how = "scanning it (no summary, its indexes do not check, or asked to scan)"
        elif f.verified:
            how = "its summary, every chunk verified (decompressed, size and CRC checked)"
            if f.problems:
                how += f": {len(f.problems)} problem(s), damaged chunks not counted"
        else:
            how = "its summary only (chunks not verified: --summary-only)"
        lines.append(f"Read:              {f.path.name} from {how}")
    for p in info.problems:
        lines.append(f"Problem:           {p}")
    return "\n".join(lines)
