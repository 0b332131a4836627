"""Publish a bag back with its original timing: ``python -m rollwing_ros.replay BAG [options]``.

Like ``ros2 bag play``: --rate (time scale), --loop, --topics (a selection), --clock [HZ]
(publish /clock from the bag's time), --start-paused-for S (wait for subscribers). The QoS of
each topic is restored from the bag's offered_qos_profiles; messages go out as the recorded CDR
bytes. Timing follows the recorded log_time (reception time), as rosbag2 does.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
from typing import Any

import rclpy
import yaml
from builtin_interfaces.msg import Time
from mcap.reader import make_reader
from rclpy.qos import QoSDurabilityPolicy, QoSHistoryPolicy, QoSProfile, QoSReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rosgraph_msgs.msg import Clock

from rollwing_ros.bag.reader import BagError, mcap_file
from rollwing_ros.recorder import message_class


def restored_qos(metadata: dict[str, str]) -> QoSProfile:
    """The QoS of a recorded topic from its offered_qos_profiles (reliable/latched if all were)."""
    try:
        offered = yaml.safe_load(metadata.get("offered_qos_profiles", "")) or []
    except yaml.YAMLError:
        offered = []
    reliable = bool(offered) and all(
        str(q.get("reliability")) in ("reliable", "1") for q in offered
    )
    latched = bool(offered) and all(
        str(q.get("durability")) in ("transient_local", "1") for q in offered
    )
    return QoSProfile(
        history=QoSHistoryPolicy.KEEP_LAST,
        depth=1000,
        reliability=QoSReliabilityPolicy.RELIABLE if reliable else QoSReliabilityPolicy.BEST_EFFORT,
        durability=QoSDurabilityPolicy.TRANSIENT_LOCAL if latched else QoSDurabilityPolicy.VOLATILE,
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m rollwing_ros.replay",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("bag")
    ap.add_argument("--rate", type=float, default=1.0, help="time scale (2: twice as fast)")
    ap.add_argument("--loop", action="store_true")
    ap.add_argument("--topics", nargs="*", help="only these topics")
    ap.add_argument(
        "--duration",
        type=float,
        default=0.0,
        help="play only this many seconds of the bag (0: all)",
    )
    ap.add_argument(
        "--clock",
        type=float,
        nargs="?",
        const=100.0,
        default=0.0,
        help="publish /clock at this rate (Hz) from the bag's time",
    )
    ap.add_argument(
        "--wait-for-subscribers",
        type=float,
        default=0.0,
        help="before playing, wait up to this many seconds for a subscriber on each topic",
    )
    args, ros_args = ap.parse_known_args(argv if argv is not None else sys.argv[1:])
    if not args.rate > 0.0:
        print("replay: --rate must be positive", file=sys.stderr)
        return 2
    try:
        path = mcap_file(args.bag)
    except BagError as err:
        print(f"replay: {err}", file=sys.stderr)
        return 2
    stop = {"flag": False}
    signal.signal(signal.SIGINT, lambda *_: stop.update(flag=True))
    signal.signal(signal.SIGTERM, lambda *_: stop.update(flag=True))
    rclpy.init(args=["replay", *ros_args], signal_handler_options=SignalHandlerOptions.NO)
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
                if args.topics and ch.topic not in args.topics:
                    continue
                schema = summary.schemas[ch.schema_id]
                pubs[cid] = node.create_publisher(
                    message_class(schema.name), ch.topic, restored_qos(ch.metadata)
                )
            clock_pub = node.create_publisher(Clock, "/clock", 10) if args.clock > 0 else None
            deadline = time.monotonic() + args.wait_for_subscribers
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
                    if args.duration > 0.0 and message.log_time - bag0 > args.duration * 1e9:
                        break
                    target = wall0 + (message.log_time - bag0) * 1e-9 / args.rate
                    delay = target - time.monotonic()
                    if delay > 0.0:
                        time.sleep(delay)
                    if clock_pub is not None and time.monotonic() >= next_clock:
                        t = message.log_time
                        clock_pub.publish(Clock(clock=Time(sec=t // 10**9, nanosec=t % 10**9)))
                        next_clock = time.monotonic() + 1.0 / args.clock
                    pub.publish(message.data)
                    sent += 1
                if not args.loop:
                    break
            node.get_logger().info(f"replayed {sent} messages from {path}")
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
