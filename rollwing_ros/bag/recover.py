"""Mending bags: ``reindex`` rebuilds metadata.yaml from the .mcap files (like ``ros2 bag
reindex``); ``recover`` writes a new, valid and indexed bag from every intact chunk and message of
a damaged one (like ``mcap recover``).

Both read with the salvaging scanner (rollwing_ros.bag.salvage), so a file cut off by SIGKILL or
with damaged bytes gives back everything but the bytes it cannot read, and each says what it
skipped.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rollwing_ros.bag.salvage import Scan, read_metadata, scan_bag
from rollwing_ros.bag.writer import CHANNELS_KEY, ROS_DISTRO, BagWriter, write_metadata_file
from rollwing_ros.interfaces.qos import parse_profiles


@dataclass
class Mended:
    """What a reindex or a recovery read and wrote."""

    files: int = 0
    messages: int = 0
    chunks: int = 0
    skipped: list[str] = field(default_factory=list)

    def line(self, what: str) -> str:
        text = (
            f"{what}: {self.messages} messages from {self.chunks} intact chunks of "
            f"{self.files} file{'s' if self.files != 1 else ''}"
        )
        if self.skipped:
            text += f"; skipped: {'; '.join(self.skipped)}"
        return text


def _scans(path: Path) -> tuple[list[Scan], dict[str, Any] | None]:
    """The scan of every file of the bag, and its metadata.yaml as it was."""
    meta = read_metadata(path) if path.is_dir() else None
    return list(scan_bag(path, meta)), meta


def _topic(sc: Scan, cid: int) -> tuple[str, str, list[dict[str, Any]], str, str]:
    """(name, type, offered QoS, type hash, definition) of a channel of a scanned file."""
    ch = sc.channels[cid]
    schema = sc.schemas.get(ch.schema_id)
    return (
        ch.topic,
        schema.name if schema else "",
        parse_profiles(ch.metadata.get("offered_qos_profiles", "")),
        ch.metadata.get("topic_type_hash", ""),
        schema.data.decode(errors="replace") if schema else "",
    )


def reindex(bag: str | Path) -> Mended:
    """Rewrite ``bag``/metadata.yaml from its .mcap files; keeps the old custom_data."""
    path = Path(bag)
    if not path.is_dir():
        raise NotADirectoryError(f"{path}: reindex takes a bag directory")
    scans, old = _scans(path)
    done = Mended(files=len(scans))
    topics: dict[str, dict[str, Any]] = {}
    files: list[dict[str, Any]] = []
    custom = {
        k: v for k, v in ((old or {}).get("custom_data") or {}).items() if k.startswith("rollwing.")
    }
    custom = {k: v for k, v in custom.items() if not k.startswith(CHANNELS_KEY)}
    for sc in scans:
        counts = sc.channel_counts()
        for cid in sc.channels:
            name, type_name, qos, type_hash, _ = _topic(sc, cid)
            t = topics.setdefault(
                name,
                {
                    "topic_metadata": {
                        "name": name,
                        "type": type_name,
                        "serialization_format": "cdr",
                        "offered_qos_profiles": qos,
                        "type_description_hash": type_hash,
                    },
                    "message_count": 0,
                },
            )
            t["message_count"] += counts.get(cid, 0)
        times = [m.log_time for m in sc.messages]
        start = min(times) if times else 0
        files.append(
            {
                "path": sc.path.name,
                "starting_time": {"nanoseconds_since_epoch": start},
                "duration": {"nanoseconds": (max(times) - start) if times else 0},
                "message_count": len(sc.messages),
            }
        )
        custom[CHANNELS_KEY + sc.path.name] = json.dumps(
            {str(k): c.topic for k, c in sc.channels.items()}, separators=(",", ":")
        )
        done.messages += len(sc.messages)
        done.chunks += sc.chunks
        done.skipped += sc.problems()
    starts = [f["starting_time"]["nanoseconds_since_epoch"] for f in files if f["message_count"]]
    ends = [
        f["starting_time"]["nanoseconds_since_epoch"] + f["duration"]["nanoseconds"]
        for f in files
        if f["message_count"]
    ]
    start = min(starts) if starts else 0
    meta = {
        "rosbag2_bagfile_information": {
            "version": 9,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": (max(ends) - start) if ends else 0},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": done.messages,
            "topics_with_message_count": list(topics.values()),
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [f["path"] for f in files],
            "files": files,
            "custom_data": custom,
            "ros_distro": (old or {}).get("ros_distro", ROS_DISTRO),
        }
    }
    write_metadata_file(path, meta)
    return done


def recover(source: str | Path, output: str | Path) -> Mended:
    """Write the bag directory ``output`` from every intact message of ``source`` (a bag
    directory or one .mcap file); raises FileExistsError if ``output`` is not empty."""
    src = Path(source)
    scans, old = _scans(src)
    done = Mended(files=len(scans))
    with BagWriter(output) as w:
        for k, v in ((old or {}).get("custom_data") or {}).items():
            if k.startswith("rollwing.") and not k.startswith(CHANNELS_KEY):
                w.custom[k] = str(v)
        for sc in scans:
            topics = {}
            for cid in sc.channels:
                name, type_name, qos, type_hash, definition = _topic(sc, cid)
                topics[cid] = w.add_topic(name, type_name, qos, type_hash, definition)
            for m in sorted(sc.messages, key=lambda m: m.log_time):
                w.write(topics[m.channel_id], m.data, m.log_time, m.publish_time, m.sequence)
            done.messages += len(sc.messages)
            done.chunks += sc.chunks
            done.skipped += sc.problems()
        w.custom["rollwing.recovered_from"] = str(src)
        w.custom["rollwing.recovered_skipped"] = "; ".join(done.skipped) or "nothing"
    return done
