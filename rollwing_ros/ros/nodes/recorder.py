"""The recorder: ROS 2 topics to a rosbag2-compatible MCAP bag (``python -m rollwing_ros.recorder``).

Lossless by design: subscriptions are raw (CDR bytes, no deserialise/serialise round trip) and are
drained with take_message in a tight loop instead of executor callbacks. Topics are discovered as
they appear; each is subscribed with QoS compatible with its publishers (reliable if they all are,
transient local if they all are, so latched results are kept). log_time is the reception time,
publish_time the source timestamp; publication sequence numbers count what was published but not
received ("lost", in metadata.yaml's custom_data; "n/a" on a topic with more than one publisher,
since rclpy does not say which publisher a sequence number is from). SIGINT or SIGTERM finalises
the bag. It reports its progress on the twin's R30A stream (/r30a, /r30a/block) on /flow/credit
(rollwing_ros.ros.plumbing.flow), so that the twin runs no faster than it records.

Crash safe (rollwing_ros.bag.writer): a chunk is closed and pushed to the operating system at
least every ``max_chunk_duration`` s (default 0.5 s), and metadata.yaml is rewritten atomically as
each closes, so a SIGKILL loses at most the open chunk. Splitting: ``max_bag_size`` (bytes) and
``max_bag_duration`` (s), as rosbag2 names them.

While it runs it reports on /diagnostics (diagnostic_msgs/DiagnosticArray, after every closed
chunk and at least twice a second) a status named ``rollwing_recorder`` whose values are the bag
path and, per topic, ``received <topic>`` (messages in closed chunks: what it reports is in the
file), ``pending <topic>`` (received, in the open chunk) and ``lost <topic>``: so a test script can
confirm that a message is in the bag before it stops the publisher (the experiment does this for
the latched sweep result).

Exit codes: 0 when stopped by SIGINT or its duration; 128 + 15 when stopped by SIGTERM (the bag is
finalised either way: the code tells its supervisor that someone else stopped it); 2 for an
output that exists or a bad option.
"""

from __future__ import annotations

import signal
import sys
import time
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.signals import SignalHandlerOptions

from rollwing_ros.bag.writer import BagWriter, now_ns
from rollwing_ros.interfaces.definitions import DefinitionError
from rollwing_ros.interfaces.qos import offered
from rollwing_ros.interfaces.types import message_class
from rollwing_ros.ros.plumbing.flow import R30A_TOPICS, CreditSender
from rollwing_ros.ros.plumbing.inbox import take_all
from rollwing_ros.ros.plumbing.node_cli import init_ros
from rollwing_ros.ros.plumbing.qos import matching_qos, offered_profiles
from rollwing_ros.ros.plumbing.security import check_security
from rollwing_ros.ros.plumbing.supervision import ParentWatch

#: The recorder's node name (what a node's wait_for_recorder names).
NODE_NAME = "rollwing_recorder"
#: The metadata.yaml custom_data key of the ROS domain the bag was recorded on.
DOMAIN_KEY = "rollwing.ros_domain_id"
#: Not recorded unless asked for: ROS housekeeping, and flow-control credits (rollwing_ros.ros.plumbing.flow).
EXCLUDED = {"/parameter_events", "/rosout", "/flow/credit"}


class Recorder:
    """Discovers topics, drains raw subscriptions, writes the bag."""

    def __init__(
        self,
        node: Any,
        writer: BagWriter,
        topics: list[str] | None,
        credit: CreditSender | None = None,
    ):
        self.node = node
        self.credit = credit
        self.writer = writer
        self.wanted = set(topics) if topics else None
        # (subscription, msg class, topic info, whether it is the twin's R30A stream: flow control)
        self.subs: list[tuple[Any, Any, Any, bool]] = []
        self.skipped: set[str] = set()
        self.received = 0

    def discover(self) -> None:
        for info in self.writer.topics.values():
            info.publishers = max(info.publishers, self.node.count_publishers(info.name))
        for name, types in self.node.get_topic_names_and_types():
            if name in self.writer.topics or name in self.skipped:
                continue
            if self.wanted is not None and name not in self.wanted:
                continue
            if self.wanted is None and name in EXCLUDED:
                continue
            pubs = self.node.get_publishers_info_by_topic(name)
            if not pubs:
                continue
            type_name = types[0]
            profiles = offered_profiles(pubs)
            try:
                cls = message_class(type_name)
                info = self.writer.add_topic(
                    name, type_name, profiles, str(pubs[0].topic_type_hash)
                )
                info.publishers = len(pubs)
            except (DefinitionError, ImportError, AttributeError, ValueError) as err:
                self.skipped.add(name)
                self.node.get_logger().warning(f"not recording {name} ({type_name}): {err}")
                continue
            qos = matching_qos(offered(profiles), depth=5000)
            sub = self.node.create_subscription(cls, name, lambda _m: None, qos, raw=True)
            self.subs.append((sub, cls, info, name in R30A_TOPICS))
            self.node.get_logger().info(f"recording {name} [{type_name}]")

    def drain(self) -> int:
        n = 0
        for sub, cls, info, r30a in self.subs:
            for data, meta in take_all(sub, cls, True):
                if r30a and self.credit is not None:
                    self.credit.took_bytes(info.name, data)
                self.writer.write(info, data, now_ns(), int(meta.get("source_timestamp", 0)))
                seq = int(meta.get("publication_sequence_number", 0))
                gid = str(meta.get("publisher_gid", ""))
                last = info.last_seq.get(gid)
                if last is not None and seq > last + 1:
                    info.lost += seq - last - 1
                info.last_seq[gid] = seq
                n += 1
        self.received += n
        if self.credit is not None:
            self.credit.send()
        return n

    def status(self) -> DiagnosticArray:
        """What is in the bag so far, per topic (see the module docstring)."""
        values = [KeyValue(key="bag", value=str(self.writer.dir))]
        for info in self.writer.topics.values():
            values.append(KeyValue(key=f"received {info.name}", value=str(info.flushed)))
            values.append(
                KeyValue(key=f"pending {info.name}", value=str(info.count - info.flushed))
            )
            values.append(KeyValue(key=f"lost {info.name}", value=lost_text(info)))
        lost = counted_losses(self.writer.topics.values())
        st = DiagnosticStatus(
            level=DiagnosticStatus.WARN if lost else DiagnosticStatus.OK,
            name="rollwing_recorder",
            message=(
                f"{sum(t.flushed for t in self.writer.topics.values())} messages on "
                f"{len(self.writer.topics)} topics in the bag, {lost} lost"
            ),
            hardware_id=str(self.writer.dir),
            values=values,
        )
        msg = DiagnosticArray(status=[st])
        msg.header.stamp = self.node.get_clock().now().to_msg()
        return msg


def lost_text(info: Any) -> str:
    """What was published on the topic but not received: a count, or why it cannot be counted."""
    if info.publishers > 1:
        return f"n/a ({info.publishers} publishers)"
    return str(info.lost)


def counted_losses(infos: Any) -> int:
    """The losses over every topic where they can be counted (one publisher)."""
    return sum(t.lost for t in infos if t.publishers <= 1)


#: When its supervisor is gone the recorder goes on until the topics fall quiet for LINGER_QUIET s
#: (the twin running its tunnel down, rollwing_ros.ros.nodes.sim_node) or LINGER s have passed.
LINGER = 1.6
LINGER_QUIET = 0.25


def record(
    output: str,
    topics: list[str] | None = None,
    compression: str = "zstd",
    duration: float = 0.0,
    ros_args: list[str] | None = None,
    max_chunk_duration: float = 0.5,
    max_bag_size: int = 0,
    max_bag_duration: float = 0.0,
    fsync: bool = False,
    flow_control: bool = True,
) -> int:
    """Record until SIGINT/SIGTERM (or ``duration`` s); the bag is finalised either way.
    Returns the exit code (see the module docstring)."""
    stop = {"flag": False, "signal": 0}

    def on_signal(sig: int, _frame: Any) -> None:
        stop["flag"] = True
        stop["signal"] = sig

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    refused = check_security(NODE_NAME)
    if refused is not None:
        return refused
    failed = init_ros(
        NODE_NAME, ["recorder", *(ros_args or [])], signal_handler_options=SignalHandlerOptions.NO
    )
    if failed is not None:
        return failed
    node = rclpy.create_node(NODE_NAME)
    try:
        writer = BagWriter(
            output,
            compression=compression,
            max_chunk_duration=max_chunk_duration,
            max_bag_size=max_bag_size,
            max_bag_duration=max_bag_duration,
            fsync=fsync,
        )
    except (FileExistsError, ValueError) as err:
        print(f"rollwing_recorder: {err}", file=sys.stderr)
        node.destroy_node()
        rclpy.try_shutdown()
        return 2
    # the domain the bag was recorded on (rollwing_ros.ros.plumbing.domains), in its metadata
    writer.custom[DOMAIN_KEY] = str(node.context.get_domain_id())
    node.get_logger().info(f"recording {writer.dir} on ROS domain {node.context.get_domain_id()}")
    credit = CreditSender(node) if flow_control else None
    rec = Recorder(node, writer, topics, credit)
    pub_status = node.create_publisher(DiagnosticArray, "diagnostics", 10)
    t_end = time.monotonic() + duration if duration > 0 else float("inf")
    next_discover = next_status = 0.0
    parent = ParentWatch()
    linger_end = last_message = 0.0
    try:
        while not stop["flag"] and time.monotonic() < t_end:
            now = time.monotonic()
            if now >= next_discover:
                rec.discover()
                next_discover = now + 0.2
            got = rec.drain()
            if got:
                last_message = now
            else:
                time.sleep(0.0005)
            if not linger_end and parent.gone():
                # The experiment is gone: record the twin's run-down, then finalise the bag.
                node.get_logger().warning(f"the supervising process (pid {parent.pid}) is gone")
                linger_end, last_message = now + LINGER, now
            if linger_end and (now > linger_end or now - last_message > LINGER_QUIET):
                break
            # a chunk closes on time even when the topics fall quiet; the status follows each one
            if writer.tick(now_ns()) or now >= next_status:
                pub_status.publish(rec.status())
                next_status = now + 0.5
        rec.drain()
        if credit is not None:
            credit.final()
    finally:
        for info in writer.topics.values():
            writer.custom[f"rollwing.received{info.name}"] = str(info.count)
            writer.custom[f"rollwing.lost{info.name}"] = lost_text(info)
        writer.close()
        lost = counted_losses(writer.topics.values())
        node.get_logger().info(
            f"bag {writer.dir}: {sum(t.count for t in writer.topics.values())} messages on "
            f"{len(writer.topics)} topics, {lost} lost"
        )
        if stop["signal"]:
            name = signal.Signals(stop["signal"]).name
            node.get_logger().info(f"stopped by {name}: the bag is finalised")
        node.destroy_node()
        rclpy.try_shutdown()
    return 128 + signal.SIGTERM if stop["signal"] == signal.SIGTERM else 0
