"""The replayer: a bag published back with its original timing (``python -m rollwing_ros.replay``).

Like ``ros2 bag play``: --rate (time scale), --loop, --topics (a selection), --clock [HZ]
(publish /clock from the bag's time), --start-paused-for S (wait for subscribers). The QoS of
each topic is restored from the bag's offered_qos_profiles; messages go out as the recorded CDR
bytes. Timing follows the recorded log_time (reception time), as rosbag2 does.
"""

from __future__ import annotations

import signal
import sys
import time
from typing import Any

import rclpy
from mcap.reader import make_reader
from rclpy.qos import QoSProfile
from rclpy.signals import SignalHandlerOptions
from rosgraph_msgs.msg import Clock

from rollwing_ros.bag.reader import BagError, mcap_file
from rollwing_ros.interfaces.qos import offered, parse_profiles
from rollwing_ros.interfaces.stamps import ns_to_time
from rollwing_ros.interfaces.types import message_class
from rollwing_ros.ros.qos import matching_qos
from rollwing_ros.ros.security import check_security


def restored_qos(metadata: dict[str, str]) -> QoSProfile:
    """The QoS of a recorded topic from its offered_qos_profiles (reliable/latched if all were)."""
    return matching_qos(offered(parse_profiles(metadata.get("offered_qos_profiles", ""))), 1000)


def play(
    bag: str,
    rate: float = 1.0,
    loop: bool = False,
    topics: list[str] | None = None,
    duration: float = 0.0,
    clock: float = 0.0,
    wait_for_subscribers: float = 0.0,
    ros_args: list[str] | None = None,
) -> int:
    """Publish ``bag`` back (see the module docstring); returns the exit code."""
    if not rate > 0.0:
        print("replay: --rate must be positive", file=sys.stderr)
        return 2
    try:
        path = mcap_file(bag)
    except BagError as err:
        print(f"replay: {err}", file=sys.stderr)
        return 2
    refused = check_security("replay")
    if refused is not None:
        return refused
    stop = {"flag": False}
    signal.signal(signal.SIGINT, lambda *_: stop.update(flag=True))
    signal.signal(signal.SIGTERM, lambda *_: stop.update(flag=True))
    rclpy.init(args=["replay", *(ros_args or [])], signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("rollwing_replay")
    try:
        with open(path, "rb") as f:
            reader = make_reader(f)
            summary = reader.get_summary()
            if summary is None:
                print(f"replay: {path}: no summary (truncated bag?); cannot seek", file=sys.stderr)
                return 2
            pubs: dict[int, Any] = {}
            for cid, ch in summary.channels.items():
                if topics and ch.topic not in topics:
                    continue
                schema = summary.schemas[ch.schema_id]
                pubs[cid] = node.create_publisher(
                    message_class(schema.name), ch.topic, restored_qos(ch.metadata)
                )
            clock_pub = node.create_publisher(Clock, "/clock", 10) if clock > 0 else None
            deadline = time.monotonic() + wait_for_subscribers
            while time.monotonic() < deadline and not all(
                p.get_subscription_count() for p in pubs.values()
            ):
                time.sleep(0.02)
            sent = 0
            while not stop["flag"]:
                wall0 = None
                bag0 = 0
                next_clock = 0.0
                for _schema, channel, message in reader.iter_messages(log_time_order=True):
                    if stop["flag"]:
                        break
                    pub = pubs.get(channel.id)
                    if pub is None:
                        continue
                    if wall0 is None:
                        wall0, bag0 = time.monotonic(), message.log_time
                    if duration > 0.0 and message.log_time - bag0 > duration * 1e9:
                        break
                    target = wall0 + (message.log_time - bag0) * 1e-9 / rate
                    delay = target - time.monotonic()
                    if delay > 0.0:
                        time.sleep(delay)
                    if clock_pub is not None and time.monotonic() >= next_clock:
                        clock_pub.publish(Clock(clock=ns_to_time(message.log_time)))
                        next_clock = time.monotonic() + 1.0 / clock
                    pub.publish(message.data)
                    sent += 1
                if not loop:
                    break
            node.get_logger().info(f"replayed {sent} messages from {path}")
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
