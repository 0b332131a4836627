"""A rosbag2-compatible MCAP bag: <dir>/metadata.yaml and <dir>/<name>_0.mcap.

What ``ros2 bag`` (rosbag2_storage_mcap, Jazzy) writes and its readers expect: MCAP profile
``ros2``; schemas ``ros2msg`` with the full dependent definitions; message encoding ``cdr``;
channel metadata ``offered_qos_profiles`` (YAML) and ``topic_type_hash``; a ``rosbag2`` metadata
record holding the serialised metadata; chunked with message indexes and a summary (statistics,
chunk index). Messages are written as the raw CDR bytes received. Chunks are small and flushed as
they fill, so a bag cut off by SIGKILL keeps every completed chunk readable.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from mcap.writer import CompressionType, Writer

from rollwing_ros.interfaces.definitions import full_definition

ROS_DISTRO = "jazzy"


@dataclass
class TopicInfo:
    """A recorded topic."""

    name: str
    type: str
    qos: list[dict[str, Any]]
    type_hash: str = ""
    channel_id: int = 0
    count: int = 0
    lost: int = 0
    last_seq: dict[str, int] = field(default_factory=dict)
    #: The most publishers seen on the topic at once. rclpy's message info carries each
    #: publisher's sequence number but not which publisher sent it, so losses can be counted only
    #: while a topic has one publisher.
    publishers: int = 1


class BagWriter:
    """Writes one bag directory; use as a context manager or call close()."""

    def __init__(
        self, directory: str | Path, chunk_size: int = 256 * 1024, compression: str = "zstd"
    ):
        self.dir = Path(directory)
        if self.dir.exists() and any(self.dir.iterdir()):
            raise FileExistsError(f"{self.dir} exists and is not empty")
        self.dir.mkdir(parents=True, exist_ok=True)
        self.name = self.dir.name
        self.file_name = f"{self.name}_0.mcap"
        self._f = open(self.dir / self.file_name, "wb")  # noqa: SIM115 - closed in close()
        comp = {
            "zstd": CompressionType.ZSTD,
            "lz4": CompressionType.LZ4,
            "none": CompressionType.NONE,
        }[compression]
        self._w = Writer(self._f, chunk_size=chunk_size, compression=comp)
        self._w.start(
            profile="ros2", library=f"rollwing_ros recorder (rosbag2 {ROS_DISTRO} layout)"
        )
        self.topics: dict[str, TopicInfo] = {}
        self._schemas: dict[str, int] = {}
        self.start_ns: int | None = None
        self.end_ns = 0
        self.custom: dict[str, str] = {}
        self._closed = False
        self.write_metadata()

    def add_topic(
        self, name: str, type_name: str, qos: list[dict[str, Any]], type_hash: str = ""
    ) -> TopicInfo:
        """Register a topic (schema and channel)."""
        if name in self.topics:
            return self.topics[name]
        if type_name not in self._schemas:
            self._schemas[type_name] = self._w.register_schema(
                name=type_name, encoding="ros2msg", data=full_definition(type_name).encode()
            )
        ch = self._w.register_channel(
            topic=name,
            message_encoding="cdr",
            schema_id=self._schemas[type_name],
            metadata={
                "offered_qos_profiles": yaml.safe_dump(qos, sort_keys=False).strip(),
                "topic_type_hash": type_hash,
            },
        )
        info = TopicInfo(name, type_name, qos, type_hash, ch)
        self.topics[name] = info
        return info

    def write(self, topic: TopicInfo, data: bytes, log_time: int, publish_time: int) -> None:
        """One message: raw CDR bytes, reception time and source time (ns since the epoch)."""
        self._w.add_message(
            channel_id=topic.channel_id,
            log_time=log_time,
            data=data,
            publish_time=publish_time,
            sequence=topic.count,
        )
        topic.count += 1
        self.start_ns = log_time if self.start_ns is None else min(self.start_ns, log_time)
        self.end_ns = max(self.end_ns, log_time)

    def flush(self) -> None:
        """Push completed chunks to the disk."""
        self._f.flush()

    def metadata(self) -> dict[str, Any]:
        """The rosbag2_bagfile_information mapping (version 9)."""
        start = self.start_ns or 0
        duration = max(self.end_ns - start, 0)
        count = sum(t.count for t in self.topics.values())
        return {
            "rosbag2_bagfile_information": {
                "version": 9,
                "storage_identifier": "mcap",
                "duration": {"nanoseconds": duration},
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
                        "message_count": t.count,
                    }
                    for t in self.topics.values()
                ],
                "compression_format": "",
                "compression_mode": "",
                "relative_file_paths": [self.file_name],
                "files": [
                    {
                        "path": self.file_name,
                        "starting_time": {"nanoseconds_since_epoch": start},
                        "duration": {"nanoseconds": duration},
                        "message_count": count,
                    }
                ],
                "custom_data": dict(self.custom),
                "ros_distro": ROS_DISTRO,
            }
        }

    def write_metadata(self) -> None:
        text = yaml.safe_dump(self.metadata(), sort_keys=False)
        tmp = self.dir / "metadata.yaml.tmp"
        tmp.write_text(text)
        tmp.replace(self.dir / "metadata.yaml")

    def close(self) -> None:
        """Finish the MCAP (summary, indexes, rosbag2 metadata record) and write metadata.yaml."""
        if self._closed:
            return
        self._closed = True
        text = yaml.safe_dump(self.metadata(), sort_keys=False)
        self._w.add_metadata("rosbag2", {"serialized_metadata": text, "ros_distro": ROS_DISTRO})
        self._w.finish()
        self._f.close()
        self.write_metadata()

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def now_ns() -> int:
    return time.time_ns()


__all__ = ["BagWriter", "TopicInfo", "now_ns"]
