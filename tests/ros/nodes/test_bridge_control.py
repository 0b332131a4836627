"""Foxglove as the control room, over real processes: the twin (own clock), a bridge with
``--allow-control`` and one without, on one private domain, and real WebSocket clients. Services
(the e-stop latches the status), parameters (a refusal with the node's reason, a change applied),
commands under the viewer's claim (and refused without --allow-control, and after a stop), the
server's time from /clock, and a client that subscribes to each channel the moment it is
advertised gets data on every one (the SDK's Unknown channel ID race, tests/ros/nodes and
rollwing_ros.ros.nodes.bridge.topics). One graph for the module: the tests run in file order
(the e-stop comes after the commands it would refuse)."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import shutil
import struct
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from rclpy.serialization import deserialize_message, serialize_message
from websockets.sync.client import ClientConnection, connect
from ws_client import SUBPROTOCOL, free_port, wait_for

from rollwing_ros.ros.nodes.bridge import bridge_spec
from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec

pytestmark = pytest.mark.ros
MESSAGE_DATA, TIME, SERVICE_RESPONSE = 0x01, 0x02, 0x03  # server -> client binary opcodes
CLIENT_MESSAGE, SERVICE_REQUEST = 0x01, 0x02  # client -> server
NO_DATA = ("/tunnel/command", "/surfaces/command")  # advertised for the Publish panel


class Client:
    """A Foxglove WebSocket client (foxglove.sdk.v1): everything the server sends, recorded."""

    def __init__(self, ws: ClientConnection, eager: bool = False):
        self.ws = ws
        self.eager = eager  # subscribe to each channel the moment it is advertised
        self.info: dict[str, Any] = {}
        self.channels: dict[int, dict[str, Any]] = {}
        self.services: dict[str, dict[str, Any]] = {}
        self.subs: dict[int, int] = {}  # subscription id -> channel id
        self.data: dict[int, list[tuple[int, bytes]]] = {}  # channel id -> (log time, payload)
        self.times: list[int] = []
        self.status: list[dict[str, Any]] = []
        self.params: dict[str, list[dict[str, Any]]] = {}  # request id -> parameters
        self.responses: dict[int, bytes | str] = {}  # call id -> payload, or failure text
        self._next = 1

    def pump(self, seconds: float = 0.05) -> None:
        deadline = time.monotonic() + seconds
        while True:
            try:
                msg = self.ws.recv(timeout=max(deadline - time.monotonic(), 0.0))
            except TimeoutError:
                return
            self.take(msg)

    def take(self, msg: str | bytes) -> None:
        if isinstance(msg, bytes):
            if msg[0] == MESSAGE_DATA:
                sub, log_time = struct.unpack_from("<IQ", msg, 1)
                self.data.setdefault(self.subs[sub], []).append((log_time, msg[13:]))
            elif msg[0] == TIME:
                self.times.append(struct.unpack_from("<Q", msg, 1)[0])
            elif msg[0] == SERVICE_RESPONSE:
                _sid, call, n = struct.unpack_from("<III", msg, 1)
                self.responses[call] = msg[13 + n :]
            return
        op = json.loads(msg)
        kind = op["op"]
        if kind == "serverInfo":
            self.info = op
        elif kind == "advertise":
            for c in op["channels"]:
                self.channels[c["id"]] = c
            if self.eager:
                self.subscribe(*[c["id"] for c in op["channels"]])
        elif kind == "unadvertise":
            for cid in op["channelIds"]:
                self.channels.pop(cid, None)
        elif kind == "advertiseServices":
            self.services.update({s["name"]: s for s in op["services"]})
        elif kind == "status":
            self.status.append(op)
        elif kind == "parameterValues":
            self.params[op.get("id", "")] = op["parameters"]
        elif kind == "serviceCallFailure":
            self.responses[op["callId"]] = op["message"]

    def send(self, op: dict[str, Any]) -> None:
        self.ws.send(json.dumps(op))

    def subscribe(self, *channel_ids: int) -> None:
        subs = []
        for cid in channel_ids:
            sub, self._next = self._next, self._next + 1
            self.subs[sub] = cid
            subs.append({"id": sub, "channelId": cid})
        self.send({"op": "subscribe", "subscriptions": subs})

    def channel(self, topic: str) -> int:
        def find() -> int | None:
            self.pump()
            return next((i for i, c in self.channels.items() if c["topic"] == topic), None)

        return int(wait_for(find, 20.0, f"{topic} advertised"))

    def messages(self, topic: str, cls: Any) -> list[Any]:
        ids = [i for i, c in self.channels.items() if c["topic"] == topic]
        return [deserialize_message(p, cls) for i in ids for _, p in self.data.get(i, [])]

    def call(self, service: str, request: Any, timeout: float = 20.0) -> bytes | str:
        """Call a service as the Service Call panel does; the response payload or failure."""
        svc = wait_for(lambda: self.pump() or self.services.get(service), 20.0, service)
        call, self._next = self._next, self._next + 1
        self.ws.send(
            struct.pack("<BIII", SERVICE_REQUEST, svc["id"], call, 3)
            + b"cdr"
            + bytes(serialize_message(request))
        )
        return wait_for(lambda: self.pump() or self.responses.get(call), timeout, "an answer")  # type: ignore[no-any-return]

    def parameters(self, op: dict[str, Any]) -> list[dict[str, Any]]:
        rid = f"r{self._next}"
        self._next += 1
        self.send({**op, "id": rid})
        got = wait_for(lambda: self.pump() or rid in self.params, 20.0, f"{op['op']} answer")
        assert got
        return self.params[rid]

    def said(self, text: str) -> list[str]:
        return [s["message"] for s in self.status if text in s["message"]]


def connected(proc: NodeProcess, port: int, eager: bool = False) -> Client:
    def attempt() -> ClientConnection | None:
        assert proc.alive(), f"the bridge exited:\n{proc.log()}"
        try:
            return connect(
                f"ws://127.0.0.1:{port}",
                subprotocols=[SUBPROTOCOL],  # type: ignore[list-item]
                open_timeout=10,
                close_timeout=0.5,  # (unread data would hold a close handshake back)
            )
        except OSError:
            return None

    client = Client(wait_for(attempt, 30.0, f"the bridge on {port}"), eager)
    wait_for(lambda: client.pump() or client.info, 10.0, "serverInfo")
    return client


@dataclasses.dataclass
class Rig:
    graph: Graph
    control: NodeProcess
    control_port: int
    watch: NodeProcess
    watch_port: int
    eager: Client
    tmp: Path


@pytest.fixture(scope="module")
def rig(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Rig]:
    """Both bridges listening, an eager client connected to one, and only then the twin, so
    that the twin's topics are advertised to that client one by one as they appear."""
    tmp = tmp_path_factory.mktemp("bridge_control")
    domain = fresh_domain_id()
    cport, wport = free_port(), free_port()
    spec = bridge_spec(port=cport, allow_control=True)
    control = NodeProcess(spec, domain_id=domain, log_path=str(tmp / "control.log")).start()
    watch = NodeProcess(
        bridge_spec(port=wport), domain_id=domain, log_path=str(tmp / "watch.log")
    ).start()
    sim = NodeProcess(
        NodeSpec("rollwing_ros.sim_node", parameters={"own_clock": True, "time_scale": 4.0}),
        domain_id=domain,
        log_path=str(tmp / "sim.log"),
    )
    twin_b = NodeProcess(  # a second twin, in a namespace (as the two_twins launch file runs)
        NodeSpec("rollwing_ros.sim_node", namespace="twin_b"),
        domain_id=domain,
        log_path=str(tmp / "twin_b.log"),
    )
    try:
        eager = connected(control, cport, eager=True)
        sim.start()
        twin_b.start()
        with Graph(domain) as g:
            yield Rig(g, control, cport, watch, wport, eager, tmp)
    finally:
        twin_b.stop()
        sim.stop()
        watch.stop()
        control.stop()


def test_a_client_that_subscribes_on_the_first_advertise_gets_every_channel(rig: Rig) -> None:
    c = rig.eager

    def silent() -> list[str]:
        c.pump(0.1)
        topics = {ch["topic"]: cid for cid, ch in c.channels.items()}
        if not {"/rig/description", "/clock", "/safety/status", "/tunnel/state"} <= set(topics):
            return ["(not advertised yet)"]
        quiet = [t for t, i in topics.items() if not c.data.get(i) and not t.endswith(NO_DATA)]

        def r30a_elsewhere(t: str) -> bool:  # a twin sends /r30a or /r30a/block, not both
            ns = t.removesuffix("/block").removesuffix("/r30a")
            return t.endswith(("/r30a", "/r30a/block")) and any(
                c.data.get(topics.get(f"{ns}{s}", -1)) for s in ("/r30a", "/r30a/block")
            )

        return [t for t in quiet if not r30a_elsewhere(t)]

    assert wait_for(lambda: not silent(), 40.0, f"data on every channel: {silent()}")
    assert not c.said("Unknown channel") or "advertised again" in rig.control.log()
    c.ws.close()


def test_services_and_parameters_are_advertised(rig: Rig) -> None:
    c = connected(rig.watch, rig.watch_port)
    assert {"services", "parameters", "time"} <= set(c.info["capabilities"])
    assert "clientPublish" not in c.info["capabilities"]
    names = {"/tunnel/estop", "/tunnel/reset", "/tunnel/claim", "/sim/reset", "/sim/lock_spring"}
    wait_for(lambda: c.pump() or names <= set(c.services), 20.0, f"services {names}")
    estop = c.services["/tunnel/estop"]
    assert estop["type"] == "std_srvs/srv/Trigger"
    assert estop["request"]["schemaName"] == "std_srvs/srv/Trigger_Request"
    assert "string message" in estop["response"]["schema"]
    assert estop["request"]["encoding"] == "cdr"
    claim = c.services["/tunnel/claim"]["request"]["schema"]
    assert "uint64 first_sequence" in claim and "---" not in claim
    params = {p["name"]: p for p in c.parameters({"op": "getParameters", "parameterNames": []})}
    assert params["/rollwing_sim.tunnel.max_speed"]["value"] == 40.0
    c.ws.close()


def test_a_refused_parameter_says_why_and_an_accepted_one_is_applied(rig: Rig) -> None:
    c = connected(rig.watch, rig.watch_port)
    name = "/rollwing_sim.tunnel.max_speed"
    (after,) = c.parameters({"op": "setParameters", "parameters": [{"name": name, "value": 100}]})
    assert after["value"] == 40.0  # unchanged
    why = wait_for(lambda: c.pump() or c.said("parameter not set"), 10.0, "the refusal")
    assert name in why[0] and "40" in why[0], why
    (after,) = c.parameters({"op": "setParameters", "parameters": [{"name": name, "value": 35}]})
    assert after["value"] == 35.0
    c.send({"op": "subscribeParameterUpdates", "parameterNames": [name]})

    def updated() -> bool:  # changed by another (the node announces it on /parameter_events)
        assert rig.graph.set_parameters("rollwing_sim", {"tunnel.max_speed": 34.0}) == []
        c.pump(0.2)
        return any(p["value"] == 34.0 for p in c.params.get("", []))

    wait_for(updated, 20.0, "the update of a subscribed parameter")
    (bad,) = c.parameters({"op": "setParameters", "parameters": [{"name": name, "value": "fast"}]})
    assert bad["value"] == 34.0 and wait_for(lambda: c.pump() or c.said("'fast'"), 10.0, "why")
    c.ws.close()


def test_the_server_time_is_the_twins_clock(rig: Rig) -> None:
    from rollwing_msgs.msg import TunnelState

    c = connected(rig.watch, rig.watch_port)
    c.subscribe(c.channel("/tunnel/state"))
    wait_for(lambda: c.pump(0.1) or (len(c.times) > 20 and c.data), 20.0, "time and data")
    assert c.times == sorted(c.times) and c.times[-1] < 10**15  # sim time: s since the start
    (states,) = c.data.values()
    latest = deserialize_message(states[-1][1], TunnelState)
    stamp = latest.header.stamp.sec * 10**9 + latest.header.stamp.nanosec
    assert abs(states[-1][0] - stamp) < 2 * 10**9  # log time on the same (sim) clock
    c.ws.close()


def advertise_command(c: Client, topic: str = "/tunnel/command") -> None:
    schema = "rollwing_msgs/msg/" + ("TunnelCommand" if "tunnel" in topic else "SurfaceCommand")
    c.send(
        {
            "op": "advertise",
            "channels": [{"id": 1, "topic": topic, "encoding": "cdr", "schemaName": schema}],
        }
    )


def publish(c: Client, msg: Any) -> None:
    c.ws.send(struct.pack("<BI", CLIENT_MESSAGE, 1) + bytes(serialize_message(msg)))


def test_commands_only_with_allow_control_under_the_viewers_claim(rig: Rig) -> None:
    from rollwing_msgs.msg import SafetyStatus, TunnelCommand, TunnelState

    watcher = connected(rig.watch, rig.watch_port)
    advertise_command(watcher)
    publish(watcher, TunnelCommand(airspeed_setpoint=3.0))
    assert wait_for(lambda: watcher.pump() or watcher.said("clientPublish"), 10.0, "a refusal")
    watcher.ws.close()

    c = connected(rig.control, rig.control_port)
    assert "clientPublish" in c.info["capabilities"] and c.info["supportedEncodings"] == ["cdr"]
    c.subscribe(c.channel("/tunnel/state"), c.channel("/safety/status"))
    advertise_command(c)
    k = 0

    def taken() -> bool:
        nonlocal k
        k += 1
        if k % 10 == 1:  # a command holds for the lease: sent again, as an operator would
            publish(c, TunnelCommand(airspeed_setpoint=6.0, controller="spoof", sequence=99))
        c.pump(0.05)
        return any(s.airspeed_setpoint == 6.0 for s in c.messages("/tunnel/state", TunnelState))

    wait_for(taken, 30.0, f"the command taken\n{rig.control.log()}")
    status = c.messages("/safety/status", SafetyStatus)
    assert any(s.tunnel_owner.startswith("foxglove:") for s in status)
    assert all(s.last_rejected_controller != "spoof" for s in status)
    publish(c, TunnelCommand(airspeed_setpoint=100.0))  # above the top speed: the twin refuses
    why = wait_for(lambda: c.pump() or c.said("the twin rejected command"), 20.0, "the rejection")
    assert "foxglove:" in why[0] and "m/s" in why[0], why
    refused = connected(rig.control, rig.control_port)
    advertise_command(refused, "/safety/status")
    assert wait_for(lambda: refused.pump() or refused.said("may not publish"), 10.0, "refusal")
    refused.ws.close()
    c.ws.close()  # its claim is released


def test_a_twin_in_a_namespace_is_commanded_under_its_own_interlock(rig: Rig) -> None:
    from rollwing_msgs.msg import SafetyStatus, TunnelCommand, TunnelState

    c = connected(rig.control, rig.control_port)
    c.subscribe(c.channel("/twin_b/tunnel/state"), c.channel("/twin_b/safety/status"))
    advertise_command(c, "/twin_b/tunnel/command")
    k = 0

    def taken() -> bool:
        nonlocal k
        k += 1
        if k % 10 == 1:
            publish(c, TunnelCommand(airspeed_setpoint=5.0))
        c.pump(0.05)
        states = c.messages("/twin_b/tunnel/state", TunnelState)
        return any(s.airspeed_setpoint == 5.0 for s in states)

    wait_for(taken, 30.0, f"the command taken by twin_b\n{rig.control.log()}")
    owners = {s.tunnel_owner for s in c.messages("/twin_b/safety/status", SafetyStatus)}
    assert any(o.startswith("foxglove:") for o in owners), owners
    c.ws.close()


def test_the_estop_service_latches_and_a_command_after_it_is_refused(rig: Rig) -> None:
    from rollwing_msgs.msg import SafetyStatus, TunnelCommand
    from std_srvs.srv import Trigger

    c = connected(rig.control, rig.control_port)
    c.subscribe(c.channel("/safety/status"))
    got = c.call("/tunnel/estop", Trigger.Request())
    assert isinstance(got, bytes), got
    assert deserialize_message(got, Trigger.Response).success

    def stopped() -> bool:
        c.pump(0.1)
        return any(
            s.state == SafetyStatus.STATE_ESTOP for s in c.messages("/safety/status", SafetyStatus)
        )

    wait_for(stopped, 20.0, "the latched emergency stop")
    advertise_command(c)
    publish(c, TunnelCommand(airspeed_setpoint=4.0))
    why = wait_for(lambda: c.pump() or c.said("claim of the tunnel refused"), 20.0, "refusal")
    assert "emergency stop" in why[0].lower() or "stop" in why[0], why
    reset = wait_for(
        lambda: (
            deserialize_message(
                c.call("/tunnel/reset", Trigger.Request()), Trigger.Response
            ).success
            or time.sleep(0.5)
        ),
        30.0,
        "the reset (once the air has stopped)",
    )
    assert reset
    c.ws.close()


CLIENT_DIR = Path(__file__).resolve().parents[2] / "foxglove_client"


def node_client() -> list[str]:
    """The command that runs tests/foxglove_client/client.mjs, its packages installed first
    (``npm ci`` from the pinned lockfile, again only when the lockfile changes); skips when there
    is no node or npm, or the install fails (no registry)."""
    node, npm = shutil.which("node"), shutil.which("npm")
    if node is None or npm is None:
        pytest.skip("node and npm are needed for the @foxglove/ws-protocol client")
    lock = (CLIENT_DIR / "package-lock.json").read_bytes()
    stamp = CLIENT_DIR / "node_modules" / ".rollwing-lock-sha256"
    digest = hashlib.sha256(lock).hexdigest()
    if not stamp.exists() or stamp.read_text() != digest:
        done = subprocess.run(
            [npm, "ci", "--no-audit", "--no-fund", "--prefix", str(CLIENT_DIR)],
            capture_output=True,
            text=True,
            timeout=300,
        )
        if done.returncode != 0:
            pytest.skip(f"npm ci failed: {(done.stderr or done.stdout).strip()[-300:]}")
        stamp.write_text(digest)
    return [node, str(CLIENT_DIR / "client.mjs")]


def test_the_official_foxglove_client_library(rig: Rig) -> None:
    """@foxglove/ws-protocol's FoxgloveClient (what third-party viewers build on): the
    capabilities, services, parameters, time, a command taken and one refused, the e-stop."""
    cmd = node_client()
    urls = [f"ws://127.0.0.1:{rig.control_port}", f"ws://127.0.0.1:{rig.watch_port}"]
    done = subprocess.run([*cmd, *urls], capture_output=True, text=True, timeout=90)
    assert done.returncode == 0, f"{done.stdout}\n{done.stderr}\n{rig.control.log()[-3000:]}"
    steps = [json.loads(line)["step"] for line in done.stdout.splitlines()]
    assert steps == [
        "capabilities",
        "services",
        "parameters",
        "set parameter",
        "time",
        "command taken",
        "command refused",
        "estop latched",
    ], done.stdout


def test_a_service_that_never_answers_or_a_bad_request_is_an_error_not_a_hang(rig: Rig) -> None:
    """The test's own graph serves parameter services but never spins while it waits here: the
    call fails after the bridge's timeout, and the server answers other requests meanwhile."""
    from rcl_interfaces.srv import ListParameters
    from std_srvs.srv import Trigger

    c = connected(rig.watch, rig.watch_port)
    silent = f"/test_graph_{rig.graph.domain_id}/list_parameters"
    svc = wait_for(lambda: c.pump() or c.services.get(silent), 20.0, silent)
    request = bytes(serialize_message(ListParameters.Request()))
    c.ws.send(struct.pack("<BIII", SERVICE_REQUEST, svc["id"], 999, 3) + b"cdr" + request)
    c.subscribe(c.channel("/tunnel/state"))
    wait_for(lambda: c.pump() or c.data, 3.0, "data while the call waits")
    failure = wait_for(lambda: c.pump() or c.responses.get(999), 10.0, "the call's failure")
    assert isinstance(failure, str) and "timed out" in failure, failure
    garbage = c.call("/tunnel/claim", Trigger.Request())  # not a ClaimControl request
    assert isinstance(garbage, str) and "does not decode" in garbage, garbage
    c.ws.close()


def test_the_sdk_still_logs_the_subscriptions_it_refuses() -> None:
    """The answer to the Unknown channel ID race reads the SDK's log (bridge.topics): a server of
    this SDK version, a subscription to a channel it does not have, and the id is caught."""
    import threading

    import foxglove

    from rollwing_ros.ros.nodes.bridge.topics import RefusedSubscriptions

    refused = RefusedSubscriptions(threading.Event())
    refused.install()
    server = foxglove.start_server(port=0, context=foxglove.Context())
    try:
        with connect(f"ws://127.0.0.1:{server.port}", subprotocols=[SUBPROTOCOL]) as ws:  # type: ignore[list-item]
            ws.recv(timeout=10)  # serverInfo
            ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": 1, "channelId": 777}]}))
            assert "Unknown channel ID: 777" in str(ws.recv(timeout=10))
            assert wait_for(lambda: refused.wake.is_set(), 5.0, "the refusal in the log")
            assert refused.take() == {777}
    finally:
        server.stop()
        refused.remove()
