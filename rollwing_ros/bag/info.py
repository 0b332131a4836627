"""What a bag holds, as ``ros2 bag info`` prints it: files, size, duration, start, end, message
count and per topic its type, count and offered QoS.

Each file is described from its MCAP summary (statistics and channels) when the writer finished
it, and by scanning it (rollwing_ros.bag.salvage) when not, or when asked to (``scan=True``, which
also checks every chunk). The table says which, and what the scan could not read.

For the R30A blocks (/r30a/block, rollwing_msgs/R30ABlock) a scanned file also says how many
samples its blocks hold (``Samples:``; the scan has every message in hand). A summary counts
messages only, so a file described from its summary leaves the samples unsaid rather than
reading every chunk for them.
"""

from __future__ import annotations

import datetime as dt
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mcap.exceptions import McapError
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
    source: str  # "summary" or "scan"
    start_ns: int | None
    end_ns: int | None
    count: int
    topics: dict[str, TopicSummary]
    problems: list[str] = field(default_factory=list)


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


def bag_info(path: str | Path, force_scan: bool = False) -> BagInfo:
    """Describe a bag directory or one .mcap file (raises FileNotFoundError)."""
    files = bag_files(path)
    meta = read_metadata(files[0].parent) if Path(path).is_dir() else None
    out = []
    for f in files:
        summary = None if force_scan else _from_summary(f)
        out.append(summary if summary is not None else _from_scan(f, meta))
    return BagInfo(Path(path), out, str((meta or {}).get("ros_distro", "")))


def _from_summary(f: Path) -> FileSummary | None:
    try:
        with open(f, "rb") as fh:
            reader = make_reader(fh)
            summary = reader.get_summary()
    except (McapError, OSError, ValueError, EOFError, KeyError, TypeError):
        return None
    if summary is None or summary.statistics is None:
        return None
    st = summary.statistics
    topics: dict[str, TopicSummary] = {}
    for cid, ch in summary.channels.items():
        schema = summary.schemas.get(ch.schema_id)
        t = topics.setdefault(
            ch.topic,
            TopicSummary(ch.topic, schema.name if schema else "", 0, _qos(ch.metadata)),
        )
        t.count += st.channel_message_counts.get(cid, 0)
    has = st.message_count > 0
    return FileSummary(
        f,
        f.stat().st_size,
        "summary",
        st.message_start_time if has else None,
        st.message_end_time if has else None,
        st.message_count,
        topics,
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
        how = (
            "its summary" if f.source == "summary" else "scanning it (no summary or asked to scan)"
        )
        lines.append(f"Read:              {f.path.name} from {how}")
    for p in info.problems:
        lines.append(f"Problem:           {p}")
    return "\n".join(lines)
