"""A rosbag2-compatible MCAP bag: <dir>/metadata.yaml and <dir>/<name>_0.mcap, _1.mcap, ...

What ``ros2 bag`` (rosbag2_storage_mcap, Jazzy) writes and its readers expect: MCAP profile
``ros2``; schemas ``ros2msg`` with the full dependent definitions; message encoding ``cdr``;
channel metadata ``offered_qos_profiles`` (YAML) and ``topic_type_hash``; a ``rosbag2`` metadata
record holding the serialised metadata; chunked with message indexes and a summary (statistics,
chunk index). Messages are written as the raw CDR bytes received.

Crash safety (what a SIGKILL can cost):

* A chunk is closed and pushed to the operating system once it holds ``max_chunk_duration`` s of
  log time (default 0.5 s; :meth:`BagWriter.tick` closes it on time when traffic stops too) or
  ``chunk_size`` bytes of messages. Chunks close only there (never inside the MCAP library), so a
  killed bag loses at most the open chunk.
* :attr:`TopicInfo.flushed` counts what is in closed chunks: report that, and what you report is
  in the file (``rollwing_ros.bag.salvage`` gives it back).
* ``metadata.yaml`` is rewritten atomically (write, then rename) every time a chunk closes, with
  what the closed chunks hold, so a killed bag's metadata is at most one chunk behind the truth. It
  also carries each file's channel ids (``custom_data``, ``rollwing.channels/<file>``), so that a
  message whose channel record was damaged can still be placed.
* ``fsync=True`` also asks the disk to keep each closed chunk through a power loss.

Splitting, as rosbag2 names it: ``max_bag_size`` (bytes) and ``max_bag_duration`` (s) start a
new file ``<name>_<i+1>.mcap`` when the current one has reached the limit; each file is complete
(its own schemas, channels, indexes and summary) and listed in metadata.yaml.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, BinaryIO

import yaml
from mcap.writer import CompressionType, Writer

from rollwing_ros.interfaces.definitions import full_definition

ROS_DISTRO = "jazzy"
#: The custom_data key prefix of a file's channel ids (JSON {id: topic}).
CHANNELS_KEY = "rollwing.channels/"

COMPRESSION = {
    "zstd": CompressionType.ZSTD,
    "lz4": CompressionType.LZ4,
    "none": CompressionType.NONE,
}


@dataclass
class TopicInfo:
    """A recorded topic."""

    name: str
    type: str
    qos: list[dict[str, Any]]
    type_hash: str = ""
    channel_id: int = 0
    count: int = 0
    #: Messages in closed chunks (on disk unless the machine itself fails).
    flushed: int = 0
    lost: int = 0
    last_seq: dict[str, int] = field(default_factory=dict)
    #: The most publishers seen on the topic at once. rclpy's message info carries each
    #: publisher's sequence number but not which publisher sent it, so losses can be counted only
    #: while a topic has one publisher.
    publishers: int = 1
    #: The schema text (default: the full definition of ``type``).
    definition: str = ""


@dataclass
class FileInfo:
    """One .mcap file of the bag: what its closed chunks hold."""

    path: str
    start_ns: int | None = None
    end_ns: int = 0
    count: int = 0
    flushed_count: int = 0
    flushed_start: int | None = None
    flushed_end: int = 0
    channels: dict[int, str] = field(default_factory=dict)

    def entry(self) -> dict[str, Any]:
        start = self.flushed_start or 0
        return {
            "path": self.path,
            "starting_time": {"nanoseconds_since_epoch": start},
            "duration": {"nanoseconds": max(self.flushed_end - start, 0)},
            "message_count": self.flushed_count,
        }


class BagWriter:
    """Writes one bag directory; use as a context manager or call close()."""

    def __init__(
        self,
        directory: str | Path,
        chunk_size: int = 1024 * 1024,
        compression: str = "zstd",
        max_chunk_duration: float = 0.5,
        max_bag_size: int = 0,
        max_bag_duration: float = 0.0,
        fsync: bool = False,
    ):
        if compression not in COMPRESSION:
            raise ValueError(f"compression {compression!r}: one of {', '.join(COMPRESSION)}")
        for name, v in (
            ("max_chunk_duration", max_chunk_duration),
            ("max_bag_size", max_bag_size),
            ("max_bag_duration", max_bag_duration),
        ):
            if not (v >= 0.0 and v < float("inf")):
                raise ValueError(f"{name} must be finite and >= 0 (got {v})")
        if chunk_size < 1:
            raise ValueError(f"chunk_size must be >= 1 byte (got {chunk_size})")
        self.dir = Path(directory)
        if self.dir.exists() and any(self.dir.iterdir()):
            raise FileExistsError(f"{self.dir} exists and is not empty")
        self.dir.mkdir(parents=True, exist_ok=True)
        self.name = self.dir.name
        self.chunk_size = chunk_size
        self.compression = COMPRESSION[compression]
        self.max_chunk_ns = int(max_chunk_duration * 1e9)
        self.max_bag_size = int(max_bag_size)
        self.max_bag_ns = int(max_bag_duration * 1e9)
        self.fsync = fsync
        self.topics: dict[str, TopicInfo] = {}
        self.files: list[FileInfo] = []
        self.custom: dict[str, str] = {}
        self.start_ns: int | None = None
        self.end_ns = 0
        #: Log time of the first message not yet in a closed chunk (None: all closed), and the
        #: bytes of the open chunk's messages.
        self._open_since: int | None = None
        self._open_bytes = 0
        self._closed = False
        self._f: BinaryIO
        self._w: Writer
        self._schemas: dict[str, int] = {}
        self._open_file()
        self.write_metadata()

    # ------------------------------------------------------------ files
    @property
    def file_name(self) -> str:
        """The file being written."""
        return self.files[-1].path

    def _open_file(self) -> None:
        info = FileInfo(f"{self.name}_{len(self.files)}.mcap")
        self.files.append(info)
        self._f = open(self.dir / info.path, "wb")  # noqa: SIM115 - closed in _finish_file()
        # chunks are closed here (flush), by time or size, never behind our back
        self._w = Writer(self._f, chunk_size=1 << 62, compression=self.compression)
        self._w.start(
            profile="ros2", library=f"rollwing_ros recorder (rosbag2 {ROS_DISTRO} layout)"
        )
        self._schemas = {}
        for topic in self.topics.values():
            self._register(topic)

    def _finish_file(self) -> None:
        text = yaml.safe_dump(self.metadata(), sort_keys=False)
        self._w.add_metadata("rosbag2", {"serialized_metadata": text, "ros_distro": ROS_DISTRO})
        self._w.finish()
        self._f.flush()
        if self.fsync:
            os.fsync(self._f.fileno())
        self._f.close()

    def _register(self, info: TopicInfo) -> None:
        if info.type not in self._schemas:
            self._schemas[info.type] = self._w.register_schema(
                name=info.type, encoding="ros2msg", data=info.definition.encode()
            )
        info.channel_id = self._w.register_channel(
            topic=info.name,
            message_encoding="cdr",
            schema_id=self._schemas[info.type],
            metadata={
                "offered_qos_profiles": yaml.safe_dump(info.qos, sort_keys=False).strip(),
                "topic_type_hash": info.type_hash,
            },
        )
        self.files[-1].channels[info.channel_id] = info.name

    # ------------------------------------------------------------ writing
    def add_topic(
        self,
        name: str,
        type_name: str,
        qos: list[dict[str, Any]],
        type_hash: str = "",
        definition: str | None = None,
    ) -> TopicInfo:
        """Register a topic (schema and channel); ``definition`` defaults to the full one."""
        if name in self.topics:
            return self.topics[name]
        text = definition if definition is not None else full_definition(type_name)
        info = TopicInfo(name, type_name, qos, type_hash, definition=text)
        self._register(info)
        self.topics[name] = info
        return info

    def write(
        self,
        topic: TopicInfo,
        data: bytes,
        log_time: int,
        publish_time: int,
        sequence: int | None = None,
    ) -> None:
        """One message: raw CDR bytes, reception time and source time (ns since the epoch)."""
        self.tick(log_time)
        cur = self.files[-1]
        if cur.count and (
            (self.max_bag_ns and log_time - (cur.start_ns or log_time) >= self.max_bag_ns)
            or (self.max_bag_size and self._f.tell() >= self.max_bag_size)
        ):
            self.split()
            cur = self.files[-1]
        self._w.add_message(
            channel_id=topic.channel_id,
            log_time=log_time,
            data=data,
            publish_time=publish_time,
            sequence=topic.count if sequence is None else sequence,
        )
        topic.count += 1
        cur.count += 1
        cur.start_ns = log_time if cur.start_ns is None else min(cur.start_ns, log_time)
        cur.end_ns = max(cur.end_ns, log_time)
        if self._open_since is None:
            self._open_since = log_time
        self._open_bytes += len(data) + 31
        if self._open_bytes >= self.chunk_size:
            self.flush()
        self.start_ns = log_time if self.start_ns is None else min(self.start_ns, log_time)
        self.end_ns = max(self.end_ns, log_time)

    def tick(self, now: int) -> bool:
        """Close the open chunk if it holds ``max_chunk_duration`` of log time by ``now`` (ns);
        returns whether it did."""
        if self._open_since is not None and now - self._open_since >= self.max_chunk_ns:
            self.flush()
            return True
        return False

    def flush(self) -> None:
        """Close the open chunk, push it to the operating system (and the disk, with fsync) and
        rewrite metadata.yaml with what the closed chunks hold."""
        self._w.flush()
        if self.fsync:
            os.fsync(self._f.fileno())
        for t in self.topics.values():
            t.flushed = t.count
        cur = self.files[-1]
        cur.flushed_count, cur.flushed_start, cur.flushed_end = cur.count, cur.start_ns, cur.end_ns
        self._open_since = None
        self._open_bytes = 0
        self.write_metadata()

    def split(self) -> None:
        """Finish the current file and go on in the next one (``<name>_<i+1>.mcap``)."""
        self.flush()
        self._finish_file()
        self._open_file()
        self.write_metadata()

    # ------------------------------------------------------------ metadata
    def metadata(self) -> dict[str, Any]:
        """The rosbag2_bagfile_information mapping (version 9) of what closed chunks hold."""
        starts = [f.flushed_start for f in self.files if f.flushed_start is not None]
        start = min(starts) if starts else 0
        end = max((f.flushed_end for f in self.files), default=0)
        count = sum(t.flushed for t in self.topics.values())
        custom = dict(self.custom)
        for f in self.files:
            custom[CHANNELS_KEY + f.path] = json.dumps(
                {str(k): v for k, v in f.channels.items()}, separators=(",", ":")
            )
        return {
            "rosbag2_bagfile_information": {
                "version": 9,
                "storage_identifier": "mcap",
                "duration": {"nanoseconds": max(end - start, 0)},
                "starting_time": {"nanoseconds_since_epoch": start},
                "message_count": count,
                "topics_with_message_count": [
                    {
                        "topic_metadata": {
                            "name": t.name,
                            "type": t.type,
                            "serialization_format": "cdr",
                            "offered_qos_profiles": t.qos,
                            "type_description_hash": t.type_hash,
                        },
                        "message_count": t.flushed,
                    }
                    for t in self.topics.values()
                ],
                "compression_format": "",
                "compression_mode": "",
                "relative_file_paths": [f.path for f in self.files],
                "files": [f.entry() for f in self.files],
                "custom_data": custom,
                "ros_distro": ROS_DISTRO,
            }
        }

    def write_metadata(self) -> None:
        """metadata.yaml, atomically (a reader sees the old or the new file, never half)."""
        write_metadata_file(self.dir, self.metadata(), self.fsync)

    def close(self) -> None:
        """Finish the MCAP (summary, indexes, rosbag2 metadata record) and write metadata.yaml."""
        if self._closed:
            return
        self._closed = True
        self.flush()
        self._finish_file()
        self.write_metadata()

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def write_metadata_file(directory: Path, metadata: dict[str, Any], fsync: bool = False) -> None:
    """Write ``metadata.yaml`` in ``directory`` by writing a temporary file and renaming it (a
    reader, or a bag left by a killed process, has the old or the new file, never half)."""
    # libyaml's dumper when PyYAML has it: the same text five times faster (about 6 ms for a
    # main job's metadata against 32 ms), and this runs at every closed chunk
    text = yaml.dump(metadata, Dumper=_DUMPER, sort_keys=False)
    tmp = directory / "metadata.yaml.tmp"
    with open(tmp, "w") as f:
        f.write(text)
        if fsync:
            f.flush()
            os.fsync(f.fileno())
    tmp.replace(directory / "metadata.yaml")


def now_ns() -> int:
    return time.time_ns()


__all__ = ["BagWriter", "FileInfo", "TopicInfo", "now_ns", "write_metadata_file"]
