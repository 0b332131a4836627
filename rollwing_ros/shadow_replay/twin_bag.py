"""A twin run written as a bag in the twin's own format, openable by any ROS tool.

rollwing_ros.bag.writer.BagWriter (rosbag2 MCAP: full ros2msg schemas, offered QoS, type hashes,
metadata.yaml), one message per sample as the sim node publishes them: the R30A channel serialised
in batches with rollwing_ros.ros.plumbing.cdr_batch.R30ACdr (as SimNode.publish_chunk does), the tunnel and
wing state with rclpy's serialize_message on messages filled as SimNode.publish_state fills them,
the commands as their senders sent them (header stamp, controller, sequence), /safety/status at
the start and at every change of the interlock, and ``/rig/description`` (std_msgs/String, latched)
when the run has one. Every message's log time is its stamp; within a segment of the run messages
are written in stamp order (at one stamp: state, then the command, then the state it changed, as
the node sends them).

Writing a million R30A messages costs about as much as running the twin that made them, so
:class:`BackgroundBagSink` writes in a second process while the twin runs (the machine has two
cores): the run hands it a :class:`rollwing_ros.shadow_replay.run.Segment` every second of sim
time through a pipe, and :meth:`BackgroundBagSink.close` waits for the bag to be finished.
"""

from __future__ import annotations

import json
import multiprocessing
import traceback
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
from rclpy.serialization import serialize_message
from rollwing_msgs.msg import SafetyStatus, SurfaceCommand, TunnelCommand, TunnelState, WingState
from std_msgs.msg import String

from rollwing_ros.bag.columns import Stream
from rollwing_ros.bag.writer import BagWriter
from rollwing_ros.interfaces.definitions import share_dirs
from rollwing_ros.interfaces.qos import profile_dict
from rollwing_ros.interfaces.stamps import ns_to_time
from rollwing_ros.ros.plumbing.cdr_batch import R30ACdr
from rollwing_ros.shadow_replay import commands as ck
from rollwing_ros.shadow_replay.run import Applied, Segment, TwinRecord, stamp_ns

#: (topic, type, reliability, durability) as the twin's experiment records them.
TOPICS = (
    ("/rig/description", "std_msgs/msg/String", "reliable", "transient_local"),
    ("/safety/status", "rollwing_msgs/msg/SafetyStatus", "reliable", "transient_local"),
    ("/tunnel/state", "rollwing_msgs/msg/TunnelState", "best_effort", "volatile"),
    ("/wing/state", "rollwing_msgs/msg/WingState", "reliable", "volatile"),
    ("/tunnel/command", "rollwing_msgs/msg/TunnelCommand", "reliable", "volatile"),
    ("/surfaces/command", "rollwing_msgs/msg/SurfaceCommand", "reliable", "volatile"),
    ("/r30a", "rollwing_msgs/msg/R30AChannel", "reliable", "volatile"),
)
#: Chunks close every 1 MiB or 5 s of log time (BagWriter's live default, 0.5 s, rewrites
#: metadata.yaml ten times a second of sim time: a run written faster than real time needs no
#: such crash safety; a killed run still keeps all but its last 5 s).
CHUNK_SIZE = 1024 * 1024
CHUNK_DURATION = 5.0
#: Order of messages that share a stamp.
RANK = {"/rig/description": 0, "/safety/status": 1, "state": 2, "command": 3, "/r30a": 4}


@cache
def type_hash(type_name: str) -> str:
    """The RIHS01 type hash of an installed message type ("" if not found)."""
    pkg, _, name = type_name.split("/")
    for d in share_dirs():
        f = d / pkg / "msg" / f"{name}.json"
        if f.exists():
            try:
                for h in json.loads(f.read_text()).get("type_hashes", []):
                    if h.get("type_name") == type_name:
                        return str(h.get("hash_string", ""))
            except (OSError, ValueError):
                return ""
    return ""


def _tunnel_msgs(s: Stream) -> list[tuple[int, bytes]]:
    out = []
    u, us = s.fields["airspeed"].tolist(), s.fields["airspeed_setpoint"].tolist()
    q, rho = s.fields["dynamic_pressure"].tolist(), s.fields["air_density"].tolist()
    for i, ns in enumerate(s.stamp_ns.tolist()):
        m = TunnelState()
        m.header.stamp, m.header.frame_id = ns_to_time(ns), "tunnel"
        m.airspeed, m.airspeed_setpoint = u[i], us[i]
        m.air_density, m.dynamic_pressure = rho[i], q[i]
        out.append((ns, bytes(serialize_message(m))))
    return out


def _wing_msgs(s: Stream) -> list[tuple[int, bytes]]:
    f = {k: v.tolist() for k, v in s.fields.items()}
    out = []
    for i, ns in enumerate(s.stamp_ns.tolist()):
        w = WingState()
        w.header.stamp, w.header.frame_id = ns_to_time(ns), "wing"
        w.roll_angle, w.roll_rate = f["roll_angle"][i], f["roll_rate"][i]
        w.roll_acceleration, w.twist = f["roll_acceleration"][i], f["twist"][i]
        w.airspeed, w.eta_te, w.eta_le = f["airspeed"][i], f["eta_te"][i], f["eta_le"][i]
        w.aero_roll_moment, w.friction_moment = f["aero_roll_moment"][i], f["friction_moment"][i]
        w.twist_moment = f["twist_moment"][i]
        w.spring_locked, w.regime = bool(f["spring_locked"][i]), int(f["regime"][i])
        out.append((ns, bytes(serialize_message(w))))
    return out


def _command_msgs(applied: list[Applied], origin: float) -> dict[str, list[tuple[int, bytes]]]:
    out: dict[str, list[tuple[int, bytes]]] = {"/tunnel/command": [], "/surfaces/command": []}
    for a in applied:
        c = a.command
        if c.kind not in (ck.TUNNEL, ck.SURFACES):
            continue
        ns = int(stamp_ns(origin + (c.stamp if c.stamp is not None else c.time))[0])
        m: Any
        if c.kind == ck.TUNNEL:
            m = TunnelCommand(airspeed_setpoint=float(c.values[0]))
            topic = "/tunnel/command"
        else:
            m = SurfaceCommand(eta_te=float(c.values[0]), eta_le=float(c.values[1]))
            topic = "/surfaces/command"
        m.header.stamp = ns_to_time(ns)
        m.controller, m.sequence = c.controller, int(c.sequence)
        out[topic].append((ns, bytes(serialize_message(m))))
    return out


def _safety_msgs(
    safety: list[tuple[float, dict[str, Any]]], origin: float
) -> list[tuple[int, bytes]]:
    out = []
    for t, fields in safety:
        ns = int(stamp_ns(origin + t)[0])
        m = SafetyStatus()
        m.header.stamp, m.header.frame_id = ns_to_time(ns), "tunnel"
        for k, v in fields.items():
            setattr(m, k, v)
        out.append((ns, bytes(serialize_message(m))))
    return out


class BagSink:
    """A twin's bag, written segment by segment in this process."""

    def __init__(self, directory: str | Path, description: str | None, start_ns: int):
        self.dir = Path(directory)
        self.writer = BagWriter(self.dir, chunk_size=CHUNK_SIZE, max_chunk_duration=CHUNK_DURATION)
        self.infos = {}
        for topic, type_name, rel, dur in TOPICS:
            if topic == "/rig/description" and description is None:
                continue
            self.infos[topic] = self.writer.add_topic(
                topic, type_name, [profile_dict(rel, dur, depth=1)], type_hash(type_name)
            )
        self.cdr = R30ACdr("r30a")
        if description is not None:
            data = bytes(serialize_message(String(data=description)))
            self.writer.write(self.infos["/rig/description"], data, start_ns, start_ns)

    def write_segment(self, seg: Segment) -> None:
        """Every message of ``seg``, in stamp order."""
        per_topic: dict[str, list[tuple[int, bytes]]] = {
            "/tunnel/state": _tunnel_msgs(seg.streams["/tunnel/state"]),
            "/wing/state": _wing_msgs(seg.streams["/wing/state"]),
            "/safety/status": _safety_msgs(seg.safety, seg.origin),
            **_command_msgs(seg.applied, seg.origin),
        }
        r30a = seg.streams["/r30a"]
        f = r30a.fields
        seconds = (r30a.stamp_ns // 1_000_000_000).astype(float) + (
            r30a.stamp_ns % 1_000_000_000
        ) * 1e-9
        blob = self.cdr.serialize(
            seconds,
            f["output_voltage"],
            f["excitation_voltage"],
            f["adc_code"],
            f["angle"],
            f["roll_rate"],
            f["status"],
        )
        names = list(per_topic)
        keys, ranks, owners, index = [], [], [], []
        for j, topic in enumerate(names):
            items = per_topic[topic]
            keys.append(np.array([ns for ns, _ in items], dtype=np.int64))
            rank = RANK.get(topic, RANK["state"] if topic.endswith("/state") else RANK["command"])
            ranks.append(np.full(len(items), rank))
            owners.append(np.full(len(items), j))
            index.append(np.arange(len(items)))
        keys.append(r30a.stamp_ns)
        ranks.append(np.full(len(r30a), RANK["/r30a"]))
        owners.append(np.full(len(r30a), len(names)))
        index.append(np.arange(len(r30a)))
        k, r, o, ix = (np.concatenate(a) for a in (keys, ranks, owners, index))
        order = np.lexsort((ix, r, k))
        info_of = [self.infos[t] for t in names] + [self.infos["/r30a"]]
        size = self.cdr.size
        write = self.writer.write
        r30a_owner = len(names)
        for ns, owner, i in zip(
            k[order].tolist(), o[order].tolist(), ix[order].tolist(), strict=True
        ):
            if owner == r30a_owner:
                write(info_of[owner], blob[i * size : (i + 1) * size], ns, ns)
            else:
                write(info_of[owner], per_topic[names[owner]][i][1], ns, ns)

    def close(self) -> None:
        self.writer.close()


def _serve(conn: Any, directory: str, description: str | None, start_ns: int) -> None:
    """The writing process: segments from ``conn`` until None, then the bag closed; replies
    ("ok", "") or ("error", the traceback)."""
    try:
        sink = BagSink(directory, description, start_ns)
        while True:
            seg = conn.recv()
            if seg is None:
                break
            sink.write_segment(seg)
        sink.close()
        conn.send(("ok", ""))
    except BaseException:  # reported to the parent, which raises it there
        conn.send(("error", traceback.format_exc()))
    finally:
        conn.close()


class BackgroundBagSink:
    """A :class:`BagSink` in a second process (see the module docstring); the same methods."""

    def __init__(self, directory: str | Path, description: str | None, start_ns: int):
        methods = multiprocessing.get_all_start_methods()
        ctx: Any = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
        self.dir = Path(directory)
        if self.dir.exists() and any(self.dir.iterdir()):
            raise FileExistsError(f"{self.dir} exists and is not empty")
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(
            target=_serve, args=(child, str(self.dir), description, start_ns), daemon=True
        )
        self.proc.start()
        child.close()
        self._closed = False

    def write_segment(self, seg: Segment) -> None:
        try:
            self.conn.send(seg)
        except (BrokenPipeError, EOFError, OSError):
            self.close()
            raise

    def close(self) -> None:
        """Finish the bag and wait for it; OSError with the writer's failure if it failed."""
        if self._closed:
            return
        self._closed = True
        status, detail = "error", "the bag's writing process ended without a word"
        try:
            self.conn.send(None)
            status, detail = self.conn.recv()
        except (BrokenPipeError, EOFError, OSError):
            pass
        finally:
            self.conn.close()
            self.proc.join()
        if status != "ok":
            last = detail.strip().splitlines()[-1] if detail.strip() else detail
            raise OSError(f"writing the bag {self.dir} failed: {last}")


def write_bag(record: TwinRecord, directory: str | Path) -> Path:
    """Write ``record`` as a bag at ``directory`` (which must not exist or be empty)."""
    starts = [int(s.stamp_ns[0]) for s in record.streams.values() if len(s)]
    start = min(starts) if starts else int(stamp_ns(record.origin)[0])
    sink = BagSink(directory, record.description, start)
    sink.write_segment(Segment(record.origin, record.streams, record.applied, record.safety))
    sink.close()
    return Path(directory)
