"""Bags for the calibration tests: a reference bag's messages, some topics left out, and a
/rig/description added, written with the project's writer (raw CDR, full schemas)."""

from __future__ import annotations

from pathlib import Path

from mcap.reader import make_reader
from rclpy.serialization import serialize_message
from std_msgs.msg import String

from rollwing_ros.bag.writer import BagWriter
from rollwing_ros.interfaces.qos import profile_dict
from rollwing_ros.interfaces.rig_description import RigDescription

REF = Path(__file__).resolve().parents[2] / "bags" / "reference"


def copy_bag(
    src: Path,
    dst: Path,
    leave_out: tuple[str, ...] = (),
    description: RigDescription | None = None,
    seconds: float | None = None,
) -> Path:
    """``src`` (a bag directory) into ``dst`` without the ``leave_out`` topics, with
    ``description`` on /rig/description at the start; only its first ``seconds`` of log time
    if given."""
    mcap = next(src.glob("*.mcap"))
    with BagWriter(dst) as w, mcap.open("rb") as f:
        infos = {}
        first = None
        for schema, channel, message in make_reader(f).iter_messages(log_time_order=True):
            if first is None:
                first = message.log_time
                if description is not None:
                    d = w.add_topic(
                        "/rig/description",
                        "std_msgs/msg/String",
                        [profile_dict("reliable", "transient_local")],
                    )
                    data = serialize_message(String(data=description.to_yaml()))
                    w.write(d, data, first, first)
            if channel.topic in leave_out:
                continue
            if seconds is not None and message.log_time - first > seconds * 1e9:
                break
            if channel.topic not in infos:
                infos[channel.topic] = w.add_topic(
                    channel.topic,
                    schema.name,
                    [profile_dict("reliable", "volatile")],
                    definition=schema.data.decode(),
                )
            w.write(infos[channel.topic], message.data, message.log_time, message.publish_time)
    return dst
