"""The Foxglove bridge over a real DDS graph and a real WebSocket client (separate processes,
private domains, a free port each): what is advertised, what arrives, subscriptions on demand,
latched values, a reader that never reads, and the command's exit codes."""

from __future__ import annotations

import dataclasses
import json
import signal
import socket
import struct
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
from websockets.sync.client import ClientConnection, connect
from ws_client import SUBPROTOCOL, free_port, wait_for

from rollwing_ros.bag.reader import typestore_for
from rollwing_ros.ros.nodes.bridge import DropQueue, bridge_spec
from rollwing_ros.ros.plumbing import qos
from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec, ros_env

pytestmark = pytest.mark.ros
MESSAGE_DATA, TIME = 0x01, 0x02


class Viewer:
    """A Foxglove WebSocket client: channels as advertised, subscribe, MessageData frames."""

    def __init__(self, ws: ClientConnection):
        self.ws = ws
        self.server_info: dict[str, Any] = {}
        self.channels: dict[str, dict[str, Any]] = {}
        self.frames: list[tuple[int, int, bytes]] = []  # (subscription, log time, payload)
        self.times: list[int] = []

    def pump(self, timeout: float) -> None:
        """Read what arrives within ``timeout`` s (at least one frame if any)."""
        deadline = time.monotonic() + timeout
        while True:
            try:
                msg = self.ws.recv(timeout=max(deadline - time.monotonic(), 0.0))
            except TimeoutError:
                return
            self.take(msg)
            if time.monotonic() >= deadline:
                return

    def take(self, msg: str | bytes) -> None:
        if isinstance(msg, bytes):
            if msg[0] == TIME:  # the server's time (/clock, when the twin has its own)
                self.times.append(struct.unpack_from("<Q", msg, 1)[0])
                return
            assert msg[0] == MESSAGE_DATA, f"unexpected binary opcode {msg[0]}"
            sub, log_time = struct.unpack_from("<IQ", msg, 1)
            self.frames.append((sub, log_time, msg[13:]))
            return
        op = json.loads(msg)
        if op["op"] == "serverInfo":
            self.server_info = op
        elif op["op"] == "advertise":
            self.channels.update({c["topic"]: c for c in op["channels"]})

    def channel(self, topic: str, timeout: float = 20.0) -> dict[str, Any]:
        def advertised() -> dict[str, Any] | None:
            self.pump(0.1)
            return self.channels.get(topic)

        return wait_for(advertised, timeout, f"{topic} to be advertised")  # type: ignore[no-any-return]

    def subscribe(self, sub_id: int, topic: str) -> None:
        ch = self.channel(topic)
        subs = [{"id": sub_id, "channelId": ch["id"]}]
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    def unsubscribe(self, sub_id: int) -> None:
        self.ws.send(json.dumps({"op": "unsubscribe", "subscriptionIds": [sub_id]}))

    def payloads(self, sub_id: int) -> list[bytes]:
        return [p for s, _, p in self.frames if s == sub_id]


@contextmanager
def viewing(bridge: NodeProcess, port: int, max_queue: int | None = 16) -> Iterator[Viewer]:
    """A viewer connected once the bridge listens (fails with its log if it exits first)."""

    def attempt() -> ClientConnection | None:
        assert bridge.alive(), f"the bridge exited:\n{bridge.log()}"
        try:
            return connect(
                f"ws://127.0.0.1:{port}",
                subprotocols=[SUBPROTOCOL],  # type: ignore[list-item]
                max_queue=max_queue,
                open_timeout=10.0,
            )
        except OSError:
            return None

    with wait_for(attempt, 30.0, f"the bridge to listen on {port}") as ws:
        yield Viewer(ws)


@contextmanager
def bridged(tmp_path: Path, *args: str) -> Iterator[tuple[Graph, NodeProcess, int]]:
    """A bridge on a fresh domain and a free port, and a test graph on that domain."""
    domain, port = fresh_domain_id(), free_port()
    spec = bridge_spec(port=port)
    spec = dataclasses.replace(spec, arguments=(*spec.arguments, *args))
    proc = NodeProcess(spec, domain_id=domain, log_path=str(tmp_path / "bridge.log")).start()
    try:
        with Graph(domain) as g:
            yield g, proc, port
    finally:
        proc.stop()


def r30a(k: int) -> Any:
    from rollwing_msgs.msg import R30AChannel

    m = R30AChannel(
        output_voltage=0.001 * k,
        excitation_voltage=10.0,
        adc_code=k,
        angle=0.5 + k,
        roll_rate=-2.25 * k,
        status=k % 3,
    )
    m.header.stamp.sec, m.header.stamp.nanosec = 1000 + k, 1000 * k
    m.header.frame_id = f"r30a_{k}"
    return m


def test_r30a_is_advertised_with_its_schema_and_arrives_as_published(tmp_path: Path) -> None:
    from rclpy.serialization import deserialize_message
    from rollwing_msgs.msg import R30AChannel

    with bridged(tmp_path) as (g, proc, port), viewing(proc, port) as viewer:
        pub = g.node.create_publisher(R30AChannel, "/r30a", qos.SENSOR)
        ch = viewer.channel("/r30a")
        assert viewer.server_info["name"] == "rollwing_bridge"
        assert ch["encoding"] == "cdr"
        assert ch["schemaName"] == "rollwing_msgs/msg/R30AChannel"
        assert ch["schemaEncoding"] == "ros2msg"
        assert "float64 roll_rate" in ch["schema"] and "MSG: std_msgs/Header" in ch["schema"]
        viewer.subscribe(1, "/r30a")
        wait_for(lambda: g.node.count_subscribers("/r30a") >= 1, 20.0, "the bridge's subscription")
        sent: dict[str, Any] = {}

        def some_arrived() -> bool:
            k = len(sent) + 1
            sent[f"r30a_{k}"] = r30a(k)
            pub.publish(sent[f"r30a_{k}"])
            viewer.pump(0.05)
            return len(viewer.payloads(1)) >= 5

        wait_for(some_arrived, 30.0, "R30A messages through the bridge")
        store = typestore_for(SimpleNamespace(name=ch["schemaName"], data=ch["schema"].encode()))
        before = time.time_ns()
        for _sub, log_time, payload in viewer.frames:
            # decoded from the advertised schema alone, as a Foxglove client does
            got = store.deserialize_cdr(payload, "rollwing_msgs/msg/R30AChannel")
            want = sent[got.header.frame_id]
            assert deserialize_message(payload, R30AChannel) == want
            assert (got.adc_code, got.roll_rate, got.angle, got.output_voltage, got.status) == (
                want.adc_code,
                want.roll_rate,
                want.angle,
                want.output_voltage,
                want.status,
            )
            assert (got.header.stamp.sec, got.header.stamp.nanosec) == (
                want.header.stamp.sec,
                want.header.stamp.nanosec,
            )
            assert 0 < log_time <= before  # the reception time, wall clock


def test_no_ros_subscription_until_a_client_subscribes_and_none_after(tmp_path: Path) -> None:
    from rollwing_msgs.msg import TunnelState

    def subscribers() -> int:
        return g.node.count_subscribers("/tunnel/state")

    with bridged(tmp_path) as (g, proc, port):
        g.node.create_publisher(TunnelState, "/tunnel/state", qos.SENSOR)
        with viewing(proc, port) as viewer:
            viewer.channel("/tunnel/state")  # discovered and advertised ...
            g.spin_for(1.5)  # ... and (had it subscribed) long enough for DDS to say so
            assert subscribers() == 0
            viewer.subscribe(7, "/tunnel/state")
            wait_for(lambda: subscribers() == 1, 20.0, "a subscription")
            viewer.unsubscribe(7)
            wait_for(lambda: subscribers() == 0, 20.0, "none after the unsubscribe")
            viewer.subscribe(8, "/tunnel/state")
            wait_for(lambda: subscribers() == 1, 20.0, "a new one")
        wait_for(lambda: subscribers() == 0, 20.0, "none after the client disconnected")


def test_a_latched_value_reaches_every_client_that_subscribes_later(tmp_path: Path) -> None:
    from rclpy.serialization import deserialize_message
    from rollwing_msgs.msg import SafetyStatus

    with bridged(tmp_path) as (g, proc, port):
        pub = g.node.create_publisher(SafetyStatus, "/safety/status", qos.LATCHED)
        pub.publish(SafetyStatus(state=SafetyStatus.STATE_ESTOP, reason="latched before anyone"))
        with viewing(proc, port) as first, viewing(proc, port) as second:
            first.subscribe(1, "/safety/status")
            wait_for(lambda: first.pump(0.1) or first.payloads(1), 30.0, "the latched value")
            second.subscribe(2, "/safety/status")  # the subscription exists: sent again
            wait_for(lambda: second.pump(0.1) or second.payloads(2), 30.0, "it, to a later client")
            (sub,) = g.node.get_subscriptions_info_by_topic("/safety/status")
            assert sub.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
            assert sub.qos_profile.reliability == ReliabilityPolicy.RELIABLE
            for payload in (first.payloads(1)[0], second.payloads(2)[0]):
                got = deserialize_message(payload, SafetyStatus)
                assert (got.state, got.reason) == (
                    SafetyStatus.STATE_ESTOP,
                    "latched before anyone",
                )


def test_a_reliable_sensor_stream_is_taken_best_effort(tmp_path: Path) -> None:
    """As the experiment runs the twin (reliable sensors), the bridge asks for no repairs."""
    from rollwing_msgs.msg import WingState

    with bridged(tmp_path) as (g, proc, port), viewing(proc, port) as viewer:
        g.node.create_publisher(WingState, "/wing/state", qos.SENSOR_RELIABLE)
        viewer.subscribe(3, "/wing/state")
        subs = wait_for(
            lambda: g.node.get_subscriptions_info_by_topic("/wing/state"), 20.0, "a subscription"
        )
        assert [s.qos_profile.reliability for s in subs] == [ReliabilityPolicy.BEST_EFFORT]
        assert subs[0].qos_profile.durability == DurabilityPolicy.VOLATILE


def test_the_twin_through_the_bridge(tmp_path: Path) -> None:
    """The real sim node (reliable sensors, as the experiment runs it): R30A samples and the
    latched safety status reach a client, decoded from the advertised schemas."""
    from rollwing_msgs.msg import SafetyStatus

    sim = NodeSpec("rollwing_ros.sim_node", parameters={"reliable_sensors": True})
    with bridged(tmp_path) as (g, proc, port):
        twin = NodeProcess(sim, domain_id=g.domain_id, log_path=str(tmp_path / "sim.log"))
        with twin, viewing(proc, port) as viewer:
            viewer.subscribe(1, "/r30a")
            viewer.subscribe(2, "/safety/status")
            wait_for(
                lambda: viewer.pump(0.1) or (len(viewer.payloads(1)) > 100 and viewer.payloads(2)),
                60.0,
                f"the twin's messages\n{twin.log()}",
            )
            stores = {
                t: typestore_for(SimpleNamespace(name=c["schemaName"], data=c["schema"].encode()))
                for t, c in viewer.channels.items()
            }
            samples = [
                stores["/r30a"].deserialize_cdr(p, "rollwing_msgs/msg/R30AChannel")
                for p in viewer.payloads(1)
            ]
            stamps = [m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for m in samples]
            assert stamps == sorted(stamps) and all(-32768 <= m.adc_code < 32768 for m in samples)
            status = stores["/safety/status"].deserialize_cdr(
                viewer.payloads(2)[-1], "rollwing_msgs/msg/SafetyStatus"
            )
            assert status.state == SafetyStatus.STATE_OK and status.hard_max_speed == 40.0


def test_the_queue_between_the_threads_drops_its_oldest_and_counts() -> None:
    q = DropQueue(3)
    q.put_many([(b"a", 1), (b"b", 2)])
    q.put_many([(b"c", 3), (b"d", 4), (b"e", 5)])
    assert q.take() == [(b"c", 3), (b"d", 4), (b"e", 5)] and q.dropped == 2
    assert q.take() == []


def test_a_client_that_never_reads_blocks_neither_the_bridge_nor_other_clients(
    tmp_path: Path,
) -> None:
    from rollwing_msgs.msg import R30AChannel

    with bridged(tmp_path, "--queue", "50") as (g, proc, port):
        pub = g.node.create_publisher(R30AChannel, "/r30a", qos.SENSOR)
        with viewing(proc, port, max_queue=1) as stalled:  # it stops reading its socket at once
            stalled.subscribe(1, "/r30a")
            wait_for(lambda: g.node.count_subscribers("/r30a") >= 1, 20.0, "the subscription")
            big = r30a(0)
            big.header.frame_id = "x" * 4000  # fills the socket buffers sooner
            for _ in range(20000):
                pub.publish(big)
            with viewing(proc, port) as fresh:
                fresh.subscribe(2, "/r30a")
                k = 0

                def fresh_data() -> bool:
                    nonlocal k
                    k += 1
                    pub.publish(r30a(k))
                    fresh.pump(0.02)
                    return any(b"r30a_" in p for p in fresh.payloads(2))

                wait_for(fresh_data, 60.0, "fresh data for a second client")
                assert proc.alive(), proc.log()
        assert proc.alive(), proc.log()


def run_bridge(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "rollwing_ros.bridge", *args],
        env=ros_env(fresh_domain_id()),
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def test_help_and_bad_options_start_nothing() -> None:
    done = run_bridge("--help")
    assert done.returncode == 0 and "--port" in done.stdout and "--queue" in done.stdout
    bads = (
        ["--bogus"],
        ["--port", "seven"],
        ["--port", "70000"],
        ["--queue", "0"],
        ["--nice", "-5"],
    )
    for bad in bads:
        done = run_bridge(*bad)
        assert done.returncode == 2, (bad, done.stderr)
        assert "Traceback" not in done.stderr and done.stderr.strip(), bad


def test_a_port_in_use_is_one_line_and_exit_2() -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        done = run_bridge("--port", str(s.getsockname()[1]))
    assert done.returncode == 2, done.stderr
    assert "in use" in done.stderr and "Traceback" not in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr


@pytest.mark.parametrize(("sig", "code"), [(signal.SIGINT, 0), (signal.SIGTERM, 143)])
def test_sigint_and_sigterm_stop_it_cleanly(tmp_path: Path, sig: int, code: int) -> None:
    with bridged(tmp_path) as (_g, proc, port):
        with viewing(proc, port):
            pass
        assert proc.proc is not None
        proc.proc.send_signal(sig)
        assert proc.proc.wait(timeout=30.0) == code, proc.log()
        assert "Traceback" not in proc.log()


QUICK = """name: live_quick
up: [8.0, 12.0]
down: [6.0]
settle: {tolerance: 0.02, window: 1.0, dwell: 1.0, max_wait: 20.0, speed_tolerance: 0.05}
"""


def test_experiment_live_serves_the_run_while_it_happens(tmp_path: Path) -> None:
    """``experiment --live PORT``: a viewer connects during the run, sees the twin's R30A samples
    and the sweep's status, and the run still ends complete."""
    # each point held 300 s of sim time, so that the run lasts while the viewer connects however
    # fast the twin runs (as fast as possible it sends /r30a/block, in real time /r30a): held
    # 60 s, the run ended 4-5 s after the viewer had everything (a busy core), and once, with a
    # second test worker's load, before it (the bridge closed the viewer's connection at the
    # run's end mid-wait); held 200 s, 8.6 s after
    (tmp_path / "quick.yaml").write_text(
        QUICK.replace("dwell: 1.0, max_wait: 20.0", "dwell: 300.0, max_wait: 320.0")
    )
    port = free_port()
    cmd = [
        sys.executable,
        "-m",
        "rollwing_ros.experiment",
        "--profile",
        str(tmp_path / "quick.yaml"),
    ]
    cmd += ["--bags", str(tmp_path), "--name", "live", "--live", str(port)]
    run = subprocess.Popen(
        cmd, env=ros_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )
    try:

        def attempt() -> ClientConnection | None:
            assert run.poll() is None, f"the experiment ended:\n{run.communicate()[0]}"
            try:
                return connect(
                    f"ws://127.0.0.1:{port}",
                    subprotocols=[SUBPROTOCOL],  # type: ignore[list-item]
                    open_timeout=10.0,
                )
            except OSError:
                return None

        with wait_for(attempt, 120.0, f"the experiment's bridge on {port}") as ws:
            viewer = Viewer(ws)
            viewer.subscribe(1, "/r30a")
            viewer.subscribe(2, "/sweep/status")
            viewer.subscribe(3, "/r30a/block")
            viewer.subscribe(4, "/rig/description")  # latched: it once got nothing (issue 24)

            def all_arrived() -> bool:
                viewer.pump(0.1)
                r30a = len(viewer.payloads(1)) >= 10 or len(viewer.payloads(3)) >= 1
                return r30a and len(viewer.payloads(2)) >= 1 and len(viewer.payloads(4)) >= 1

            wait_for(all_arrived, 120.0, "R30A, sweep status and rig description, live")
            assert viewer.times  # the twin's /clock as the server's time
        store = typestore_for(
            SimpleNamespace(
                name="rollwing_msgs/msg/SweepStatus",
                data=viewer.channels["/sweep/status"]["schema"].encode(),
            )
        )
        status = store.deserialize_cdr(viewer.payloads(2)[-1], "rollwing_msgs/msg/SweepStatus")
        assert status.point_count == 3  # the profile's points: decoded from the advertised schema
        out, _ = run.communicate(timeout=600)
    finally:
        if run.poll() is None:
            run.send_signal(signal.SIGINT)
            run.communicate(timeout=60)
    assert run.returncode == 0, out
    assert f"ws://127.0.0.1:{port}" in out and "tunnel.json" in out
