"""The replayer: a bag published back with its original timing (``python -m rollwing_ros.replay``).

Like ``ros2 bag play``: --rate (time scale), --loop, --topics (a selection), --clock [HZ]
(publish /clock from the bag's time), --start-paused-for S (wait for subscribers). The QoS of
each topic is restored from the bag's offered_qos_profiles; messages go out as the recorded CDR
bytes. Timing follows the recorded log_time (reception time), as rosbag2 does.

A damaged, truncated or empty bag plays what is intact (rollwing_ros.bag.salvage): every file of a
split bag, every chunk but the damaged ones. A topic recorded with another definition of its type
than the installed one (other fields) is not played: its bytes would not decode. What was skipped
is said on stderr, and the exit code is then 1; never a traceback.
"""

from __future__ import annotations

import signal
import sys
import time
from typing import Any

import rclpy
from rclpy.qos import QoSProfile
from rclpy.signals import SignalHandlerOptions
from rosgraph_msgs.msg import Clock

from rollwing_ros.bag.reader import BagError, mcap_files
from rollwing_ros.bag.salvage import scan_bag
from rollwing_ros.interfaces.definitions import DefinitionError, full_definition, layout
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
    """Publish ``bag`` back (see the module docstring); returns the exit code: 0 all played, 1
    something was skipped (damaged or truncated bytes, an unknown type: each said on stderr), 2 no
    bag or a bad option."""
    if not (rate > 0.0 and rate < float("inf")):
        print("replay: --rate must be a positive number", file=sys.stderr)
        return 2
    try:
        mcap_files(bag)
    except BagError as err:
        print(f"replay: {err}", file=sys.stderr)
        return 2
    refused = check_security("replay")
    if refused is not None:
        return refused
    scans = list(scan_bag(bag))
    skipped = [line for sc in scans for line in sc.problems()]
    stop = {"flag": False}
    signal.signal(signal.SIGINT, lambda *_: stop.update(flag=True))
    signal.signal(signal.SIGTERM, lambda *_: stop.update(flag=True))
    rclpy.init(args=["replay", *(ros_args or [])], signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("rollwing_replay")
    try:
        pubs: dict[str, Any] = {}
        plan: list[tuple[int, str, bytes]] = []
        for sc in scans:
            for ch in sc.channels.values():
                if (topics and ch.topic not in topics) or ch.topic in pubs:
                    continue
                schema = sc.schemas.get(ch.schema_id)
                type_name = schema.name if schema else ""
                try:
                    cls = message_class(type_name)
                    installed = layout(full_definition(type_name))
                except (ImportError, AttributeError, ValueError, DefinitionError) as err:
                    skipped.append(f"{ch.topic}: not played, its type is unknown here ({err})")
                    pubs[ch.topic] = None
                    continue
                if schema is not None and layout(schema.data.decode(errors="replace")) != installed:
                    skipped.append(
                        f"{ch.topic}: not played, recorded with another definition of {type_name} "
                        "than the one installed (its fields differ: the bytes would not decode)"
                    )
                    pubs[ch.topic] = None
                    continue
                pubs[ch.topic] = node.create_publisher(cls, ch.topic, restored_qos(ch.metadata))
            plan += sorted(
                (m.log_time, sc.channels[m.channel_id].topic, m.data)
                for m in sc.messages
                if pubs.get(sc.channels[m.channel_id].topic) is not None
            )
        for line in skipped:
            print(f"replay: skipped: {line}", file=sys.stderr)
        if not plan:
            print(f"replay: nothing to play in {bag}", file=sys.stderr)
            return 1
        live = [p for p in pubs.values() if p is not None]
        clock_pub = node.create_publisher(Clock, "/clock", 10) if clock > 0 else None
        deadline = time.monotonic() + wait_for_subscribers
        while time.monotonic() < deadline and not all(p.get_subscription_count() for p in live):
            time.sleep(0.02)
        sent = 0
        bag0 = plan[0][0]
        while not stop["flag"]:
            wall0 = time.monotonic()
            next_clock = 0.0
            for log_time, topic, data in plan:
                if stop["flag"] or (duration > 0.0 and log_time - bag0 > duration * 1e9):
                    break
                delay = wall0 + (log_time - bag0) * 1e-9 / rate - time.monotonic()
                if delay > 0.0:
                    time.sleep(delay)
                if clock_pub is not None and time.monotonic() >= next_clock:
                    clock_pub.publish(Clock(clock=ns_to_time(log_time)))
                    next_clock = time.monotonic() + 1.0 / clock
                pubs[topic].publish(data)
                sent += 1
            if not loop:
                break
        node.get_logger().info(f"replayed {sent} messages from {bag}")
        if skipped:
            print(
                f"replay: played {sent} messages; {len(skipped)} problems (above): exit 1",
                file=sys.stderr,
            )
            return 1
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
