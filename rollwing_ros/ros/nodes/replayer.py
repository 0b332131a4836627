"""The replayer: a bag published back with its original timing (``python -m rollwing_ros.replay``).

Like ``ros2 bag play``: --rate (time scale), --loop, --topics (a selection), --clock [HZ]
(publish /clock from the bag's time), --start-paused-for S (wait for subscribers). The QoS of
each topic is restored from the bag's offered_qos_profiles; messages go out as the recorded CDR
bytes. Timing follows the recorded log_time (reception time), as rosbag2 does.

With ``expand_blocks`` (``--expand-blocks``) the R30A blocks (/r30a/block, R30ABlock) go out
as what the twin publishes when it runs in real time, per-sample /r30a R30AChannel messages,
instead of as blocks, so that a consumer of the per-sample topic sees what it would see live:
from a publisher of their own (beside any recorded /r30a) with the block topic's recorded QoS and
as much history in samples as the block topic's in blocks. Each sample goes out at its own time
on the replay's timeline (:func:`sample_times`): the last sample of a block at the block's log
time, the earlier ones before it by their stamps, no slower than real time and never before the
previous block, so the samples stay in stamp order. They are serialised a batch at a time
(rollwing_ros.ros.plumbing.cdr_batch.R30ACdr, stamps kept to the nanosecond). Without it, blocks replay
as blocks.

With ``namespace`` (``--namespace NS``) every recorded topic goes out under the ROS namespace NS
(:func:`namespaced`: /r30a as /NS/r30a, /tunnel/state as /NS/tunnel/state, /r30a/block as
/NS/r30a/block, a recorded /clock as /NS/clock; the latched ones too, each with its recorded
QoS), and so do the expanded samples (/NS/r30a), so that a recorded run can play the rig's part
beside a live twin or another replay on the same domain; the replay's node is in NS too. The
/clock of ``clock`` (``--clock``) stays global, as ``ros2 bag play`` publishes it: a node with
use_sim_time reads /clock whatever its own namespace. ``topics`` takes the recorded names. A
namespace that is not a valid ROS namespace is refused (one line, exit 2) before anything is
published; "" or "/" is the recorded names. Services are not replayed: a bag holds topics only.

A damaged, truncated or empty bag plays what is intact (rollwing_ros.bag.salvage): every file of a
split bag, every chunk but the damaged ones. A topic recorded with another definition of its type
than the installed one (other fields) is not played: its bytes would not decode; nor is a block
that does not decode when blocks are expanded. What was skipped is said on stderr, and the exit
code is then 1; never a traceback.
"""

from __future__ import annotations

import signal
import sys
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
import rclpy
from numpy.typing import NDArray
from rclpy.exceptions import InvalidNamespaceException
from rclpy.qos import QoSProfile
from rclpy.signals import SignalHandlerOptions
from rclpy.validate_namespace import validate_namespace
from rollwing_msgs.msg import R30AChannel
from rosgraph_msgs.msg import Clock

from rollwing_ros.bag.r30a import BLOCK_TYPE, R30A, R30A_BLOCK, Blocks, decode_blocks
from rollwing_ros.bag.reader import BagError, mcap_files
from rollwing_ros.bag.salvage import scan_bag
from rollwing_ros.interfaces.definitions import DefinitionError, full_definition, layout
from rollwing_ros.interfaces.qos import offered, parse_profiles
from rollwing_ros.interfaces.stamps import ns_to_time
from rollwing_ros.interfaces.types import message_class
from rollwing_ros.ros.plumbing.cdr_batch import R30ACdr
from rollwing_ros.ros.plumbing.node_cli import init_ros
from rollwing_ros.ros.plumbing.qos import matching_qos
from rollwing_ros.ros.plumbing.security import check_security

#: Marks the block topic in the publishers while its blocks are gathered for expansion.
_EXPAND = object()
#: The history depth of every publisher (of the expanded samples: this many blocks' samples).
DEPTH = 1000


def namespace_problem(namespace: str) -> str | None:
    """Why ``namespace`` is not a ROS namespace to replay into (None: it is). A relative one
    (``rig_a``) is taken from the root (``/rig_a``), as a node's namespace is; "" and "/" are
    the root: the recorded names."""
    if namespace in ("", "/"):
        return None
    try:
        validate_namespace(namespace if namespace.startswith("/") else "/" + namespace)
    except InvalidNamespaceException as err:
        reason = str(err).splitlines()[0].removeprefix("Invalid namespace: ").rstrip(":")
        return f"--namespace {namespace!r} is not a ROS namespace: {reason}"
    return None


def namespaced(topic: str, namespace: str) -> str:
    """The recorded ``topic`` (absolute, as bags keep them) under ``namespace`` (valid by
    :func:`namespace_problem`): ``namespaced("/r30a/block", "rig_a") == "/rig_a/r30a/block"``;
    "" or "/" leaves it as it is."""
    ns = namespace.strip("/")
    if not ns:
        return topic
    return f"/{ns}/{topic.lstrip('/')}"


def restored_qos(metadata: dict[str, str], depth: int = DEPTH) -> QoSProfile:
    """The QoS of a recorded topic from its offered_qos_profiles (reliable/latched if all were)."""
    return matching_qos(offered(parse_profiles(metadata.get("offered_qos_profiles", ""))), depth)


def sample_times(
    log_ns: NDArray[np.int64], counts: NDArray[np.int64], stamp_ns: NDArray[np.int64]
) -> NDArray[np.int64]:
    """When each sample of blocks is played (ns, on the bag's log-time timeline).

    ``log_ns`` and ``counts``: each block's log time and sample count, the blocks in log-time
    order; ``stamp_ns``: their samples' stamps, block after block. A block's last sample goes at
    the block's log time, the twin having just acquired it; an earlier sample before that by its
    stamp's distance from the last one's, scaled by the pace of the recording between the
    previous block and this one (log time per stamp time, at most 1: a twin faster than real time
    spreads its samples over the time between its blocks, one that paused gives its samples at
    the real-time rate just before the block) and never before the previous block's log time.
    So the samples are played in stamp order, each near the time a per-sample stream would have
    brought it. The first block is taken at the pace of the second (real time if it is alone)."""
    keep = counts > 0
    log, n = log_ns[keep], counts[keep]
    if n.shape[0] == 0:
        return np.zeros(0, dtype=np.int64)
    last = stamp_ns[np.cumsum(n) - 1]
    pace = np.ones(n.shape[0])
    if n.shape[0] > 1:
        d_log = np.maximum(np.diff(log), 0).astype(np.float64)
        d_stamp = np.diff(last).astype(np.float64)
        ratio = np.minimum(d_log / np.where(d_stamp > 0, d_stamp, 1.0), 1.0)
        pace[1:] = np.where(d_stamp > 0, ratio, 0.0)
        pace[0] = pace[1]
    behind = np.maximum(np.repeat(last, n) - stamp_ns, 0).astype(np.float64)
    t = np.repeat(log, n) - np.rint(behind * np.repeat(pace, n)).astype(np.int64)
    floor = np.repeat(np.concatenate([log[:1] - (1 << 62), log[:-1]]), n)
    return np.maximum(t, floor)


@dataclass
class Expanded:
    """Blocks as per-sample R30AChannel messages, in the order of :func:`expand`'s blocks."""

    #: Per sample: when it is played (:func:`sample_times`), the place of its block in the bag,
    #: its index in the block, and its CDR bytes.
    times: NDArray[np.int64]
    places: NDArray[np.int64]
    index: NDArray[np.int64]
    datas: list[bytes]
    #: The most samples a block holds.
    largest: int
    #: The problem line for blocks that did not decode (None: none).
    problem: str | None

    def planned(self, publisher: Any) -> list[tuple[int, int, int, Any, bytes]]:
        """The samples as entries of the replay's plan, for ``publisher``."""
        n = len(self.datas)
        return list(
            zip(
                self.times.tolist(),
                self.places.tolist(),
                self.index.tolist(),
                [publisher] * n,
                self.datas,
                strict=True,
            )
        )


def expand(blocks: list[tuple[int, int, bytes]]) -> Expanded:
    """Blocks ``(log time, place in the bag, CDR bytes)`` as per-sample R30AChannel messages,
    serialised a batch at a time per frame_id with their stamps to the nanosecond."""
    blocks = sorted(blocks, key=lambda b: (b[0], b[1]))
    decoded: Blocks = decode_blocks([d for _, _, d in blocks])
    log = np.array([b[0] for b in blocks], dtype=np.int64)
    place = np.array([b[1] for b in blocks], dtype=np.int64)
    total = len(decoded)
    starts = np.cumsum(decoded.counts) - decoded.counts
    frame_of = decoded.per_sample(np.array(decoded.frame_ids, dtype=object))
    datas: list[bytes] = [b""] * total
    f = decoded.fields
    for frame in sorted({fr for fr, c in zip(decoded.frame_ids, decoded.counts, strict=True) if c}):
        cdr = R30ACdr(frame)
        sel = np.nonzero(frame_of == frame)[0]
        buf = cdr.serialize_ns(
            decoded.stamp_ns[sel],
            f["output_voltage"][sel],
            f["excitation_voltage"][sel],
            f["adc_code"][sel],
            f["angle"][sel],
            f["roll_rate"][sel],
            f["status"][sel],
        )
        size = cdr.size
        for j, i in enumerate(sel.tolist()):
            datas[i] = buf[j * size : (j + 1) * size]
    return Expanded(
        sample_times(log, decoded.counts, decoded.stamp_ns),
        decoded.per_sample(place),
        np.arange(total, dtype=np.int64) - decoded.per_sample(starts),
        datas,
        int(decoded.counts.max(initial=0)),
        decoded.problem(R30A_BLOCK),
    )


def play(
    bag: str,
    rate: float = 1.0,
    loop: bool = False,
    topics: list[str] | None = None,
    duration: float = 0.0,
    clock: float = 0.0,
    wait_for_subscribers: float = 0.0,
    ros_args: list[str] | None = None,
    expand_blocks: bool = False,
    namespace: str = "",
) -> int:
    """Publish ``bag`` back (see the module docstring); returns the exit code: 0 all played, 1
    something was skipped (damaged or truncated bytes, an unknown type, a block that does not
    decode: each said on stderr), 2 no bag or a bad option. ``expand_blocks``: /r30a/block as
    per-sample /r30a; then ``topics`` holding /r30a selects the blocks too. ``namespace``:
    every recorded topic under it (:func:`namespaced`; ``topics`` are the recorded names), the
    /clock of ``clock`` global."""
    if not (rate > 0.0 and rate < float("inf")):
        print("replay: --rate must be a positive number", file=sys.stderr)
        return 2
    bad_namespace = namespace_problem(namespace)
    if bad_namespace is not None:
        print(f"replay: {bad_namespace}", file=sys.stderr)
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
    failed = init_ros(
        "replay", ["replay", *(ros_args or [])], signal_handler_options=SignalHandlerOptions.NO
    )
    if failed is not None:
        return failed
    ns = namespace.strip("/")
    node = rclpy.create_node("rollwing_replay", namespace=f"/{ns}" if ns else None)
    try:
        selected = set(topics or ())
        if expand_blocks and R30A in selected:
            selected.add(R30A_BLOCK)
        pubs: dict[str, Any] = {}
        expanded: list[dict[str, str]] = []  # the block topic's metadata, to be expanded
        plan: list[tuple[int, int, int, Any, bytes]] = []
        blocks: list[tuple[int, int, bytes]] = []
        place = 0
        for sc in scans:
            for ch in sc.channels.values():
                if (selected and ch.topic not in selected) or ch.topic in pubs:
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
                if expand_blocks and ch.topic == R30A_BLOCK and type_name == BLOCK_TYPE:
                    expanded.append(ch.metadata)
                    pubs[ch.topic] = _EXPAND
                    continue
                pubs[ch.topic] = node.create_publisher(
                    cls, namespaced(ch.topic, namespace), restored_qos(ch.metadata)
                )
            for m in sc.messages:
                pub = pubs.get(sc.channels[m.channel_id].topic)
                if pub is _EXPAND:
                    blocks.append((m.log_time, place, m.data))
                elif pub is not None:
                    plan.append((m.log_time, place, 0, pub, m.data))
                place += 1
        if expanded:
            samples = expand(blocks)
            if samples.problem is not None:
                skipped.append(samples.problem)
            # as much history as the block topic's, in samples
            depth = DEPTH * max(samples.largest, 1)
            pub = node.create_publisher(
                R30AChannel, namespaced(R30A, namespace), restored_qos(expanded[0], depth)
            )
            pubs[R30A_BLOCK] = pub
            plan += samples.planned(pub)
        plan.sort(key=lambda p: p[:3])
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
            for log_time, _, _, pub, data in plan:
                if stop["flag"] or (duration > 0.0 and log_time - bag0 > duration * 1e9):
                    break
                delay = wall0 + (log_time - bag0) * 1e-9 / rate - time.monotonic()
                if delay > 0.0:
                    time.sleep(delay)
                if clock_pub is not None and time.monotonic() >= next_clock:
                    clock_pub.publish(Clock(clock=ns_to_time(log_time)))
                    next_clock = time.monotonic() + 1.0 / clock
                pub.publish(data)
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
