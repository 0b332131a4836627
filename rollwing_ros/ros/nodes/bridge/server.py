"""The bridge's server and its loop: the listener that hands the clients' requests to the ROS
thread, :class:`Bridge` (one pass of discovery, requests, calls, takes), and :func:`serve`."""

from __future__ import annotations

import os
import queue as queue_mod
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from importlib import resources
from pathlib import Path
from typing import Any, Protocol

import foxglove
import rclpy
from foxglove.websocket import (
    Capability,
    ChannelView,
    Client,
    ClientChannel,
    Parameter,
    ServerListener,
)
from rclpy._rclpy_pybind11 import RCLError
from rclpy.exceptions import NameValidationException
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from rollwing_ros.ros.nodes.bridge.calls import RosCalls
from rollwing_ros.ros.nodes.bridge.client_publish import ClientPublish, is_command_topic
from rollwing_ros.ros.nodes.bridge.clock import SimClock
from rollwing_ros.ros.nodes.bridge.parameters import Parameters
from rollwing_ros.ros.nodes.bridge.services import Services
from rollwing_ros.ros.nodes.bridge.topics import RefusedSubscriptions, Topics
from rollwing_ros.ros.plumbing.discovery import rclpy_init
from rollwing_ros.ros.plumbing.domains import choose_domain
from rollwing_ros.ros.plumbing.launch import NodeSpec
from rollwing_ros.ros.plumbing.security import check_security
from rollwing_ros.ros.plumbing.supervision import ParentWatch

NAME = "rollwing_bridge"
DEFAULT_PORT = 8765  # Foxglove's
DEFAULT_HOST = "127.0.0.1"
DEFAULT_QUEUE = 1000
#: The command runs at this niceness (a viewer yields the CPU to the twin).
DEFAULT_NICE = 10
DISCOVER_PERIOD = 0.3
REPORT_PERIOD = 5.0
#: The server's per-client queue is at least this long: its control queue (advertisements, status)
#: has the same length, and a client whose control queue fills is disconnected.
MIN_BACKLOG = 256
CONTROL_STATUS_ID = "rollwing_bridge.control"


class StopFlag(Protocol):
    """What stops :func:`serve` from outside: a threading.Event or a multiprocessing.Event."""

    def is_set(self) -> bool: ...


def layout_path() -> Path:
    """The Foxglove layout for a tunnel test shipped with the package (import it in Foxglove)."""
    return Path(str(resources.files("rollwing_ros") / "layouts" / "tunnel.json"))


def bridge_spec(
    port: int = DEFAULT_PORT,
    host: str = DEFAULT_HOST,
    topics: Sequence[str] | None = None,
    queue: int = DEFAULT_QUEUE,
    nice: int = DEFAULT_NICE,
    allow_control: bool = False,
) -> NodeSpec:
    """The bridge as a node process (rollwing_ros.ros.plumbing.launch.NodeProcess), e.g. beside a run."""
    args = ["--port", str(port), "--host", host, "--queue", str(queue), "--nice", str(nice)]
    if allow_control:
        args.append("--allow-control")
    if topics:
        args += ["--topics", *topics]
    return NodeSpec("rollwing_ros.bridge", arguments=tuple(args))


class Listener(ServerListener):
    """The server's listener (foxglove.websocket.ServerListener). It runs on the server's
    threads and must not block them long: subscriptions and client messages are queued for the
    ROS thread; parameter requests wait for it, at most the parameters' timeout."""

    def __init__(self, wake: threading.Event) -> None:
        self.wake = wake
        self.pending: queue_mod.SimpleQueue[tuple[bool, int, int]] = queue_mod.SimpleQueue()
        self.parameters: Parameters | None = None
        self.control: ClientPublish | None = None
        self.calls: RosCalls | None = None

    def on_subscribe(self, client: Client, channel: ChannelView) -> None:
        self.pending.put((True, int(client.id), int(channel.id)))
        self.wake.set()

    def on_unsubscribe(self, client: Client, channel: ChannelView) -> None:
        self.pending.put((False, int(client.id), int(channel.id)))
        self.wake.set()

    def take(self) -> list[tuple[bool, int, int]]:
        out = []
        while True:
            try:
                out.append(self.pending.get_nowait())
            except queue_mod.Empty:
                return out

    # -- client publishing (only with the capability: the SDK refuses it otherwise) -----------
    def on_client_advertise(self, client: Client, channel: ClientChannel) -> None:
        control, calls = self.control, self.calls
        if control is not None and calls is not None:
            cid, chan, topic = int(client.id), int(channel.id), channel.topic
            enc, schema = channel.encoding, channel.schema_name
            calls.run(lambda: control.advertised(cid, chan, topic, enc, schema))

    def on_client_unadvertise(self, client: Client, client_channel_id: int) -> None:
        control, calls = self.control, self.calls
        if control is not None and calls is not None:
            cid, chan = int(client.id), int(client_channel_id)
            calls.run(lambda: control.unadvertised(cid, chan))

    def on_message_data(self, client: Client, client_channel_id: int, data: bytes) -> None:
        control, calls = self.control, self.calls
        if control is not None and calls is not None:
            cid, chan, payload = int(client.id), int(client_channel_id), bytes(data)
            calls.run(lambda: control.message(cid, chan, payload))

    # -- parameters ---------------------------------------------------------------------------
    def on_get_parameters(
        self, client: Client, param_names: list[str], request_id: str | None = None
    ) -> list[Parameter]:
        return self.parameters.get(list(param_names)) if self.parameters is not None else []

    def on_set_parameters(
        self, client: Client, parameters: list[Parameter], request_id: str | None = None
    ) -> list[Parameter]:
        return self.parameters.set(list(parameters)) if self.parameters is not None else []

    def on_parameters_subscribe(self, param_names: list[str]) -> None:
        if self.parameters is not None:
            self.parameters.subscribe(list(param_names), True)
            self.wake.set()

    def on_parameters_unsubscribe(self, param_names: list[str]) -> None:
        if self.parameters is not None:
            self.parameters.subscribe(list(param_names), False)


class Bridge:
    """Serves the graph's topics, services, parameters and time on a Foxglove server, and with
    ``allow_control`` the viewers' commands. Drive it from one thread: :meth:`step` (or
    :meth:`run`), then :meth:`close`."""

    def __init__(
        self,
        node: Node,
        server: Any,
        context: foxglove.Context,
        listener: Listener,
        topics: Sequence[str] | None = None,
        queue: int = 1000,
        allow_control: bool = False,
        refused: RefusedSubscriptions | None = None,
    ):
        self.node = node
        self.server = server
        self.listener = listener
        self.wake = listener.wake
        self.refused = refused
        self.log = node.get_logger()
        self.calls = RosCalls(node, self.wake)
        self.clock = SimClock(node, server)
        self.topics = Topics(
            node,
            context,
            topics,
            queue,
            self.clock.now_ns,
            always=is_command_topic if allow_control else (lambda _name: False),
        )
        self.services = Services(node, server, self.calls)
        self.parameters = Parameters(node, self.calls)
        self.parameters.server = server
        self.control = ClientPublish(node, server, self.calls) if allow_control else None
        listener.calls, listener.parameters, listener.control = (
            self.calls,
            self.parameters,
            self.control,
        )
        self._next_discover = self._next_report = 0.0

    def discover(self) -> None:
        graph = dict(self.node.get_topic_names_and_types())
        self.clock.discover(graph)
        self.topics.discover(graph)
        self.services.discover()

    def step(self) -> None:
        """One pass: discovery when due, clients' requests, calls, the take, the report."""
        now = time.monotonic()
        if now >= self._next_discover:
            self.discover()
            self._next_discover = now + DISCOVER_PERIOD
        if self.refused is not None:
            self.topics.readvertise(self.refused.take())
        for subscribe, client, channel_id in self.listener.take():
            self.topics.request(subscribe, client, channel_id)
        self.calls.pump()
        self.parameters.pump()
        if self.control is not None:
            self.control.pump()
        ticked = self.clock.take()
        if not self.topics.drain() and not ticked:
            # (not /clock alone: idle, the server's time goes out at 20 Hz, costing the twin nothing)
            busy = self.topics.busy or self.calls.busy or bool(self.control and self.control.busy)
            self.wake.wait(0.001 if busy else 0.05)
            self.wake.clear()
        if now >= self._next_report:
            self.report()
            self._next_report = now + REPORT_PERIOD

    def run(self, stop: Callable[[], bool]) -> None:
        while not stop():
            self.step()

    def report(self) -> None:
        """Say what was lost since the last report: one log line and a status for the clients."""
        losses = self.topics.losses_since_report()
        if not losses:
            return
        text = (
            f"in the last {REPORT_PERIOD:.0f} s: {'; '.join(losses)} (dropped: a queue of "
            f"{self.topics.depth} was full; missed: lost by DDS before the bridge took them)"
        )
        self.log.warning(text)
        self.server.publish_status(text, foxglove.StatusLevel.Warning, "rollwing_bridge.losses")

    def close(self) -> None:
        """Release the viewers' claims, send what is queued, drop subscriptions and channels."""
        self.listener.calls = self.listener.parameters = self.listener.control = None
        if self.control is not None:
            self.control.close()
            deadline = time.monotonic() + 2.0  # the releases' answers (or not: the lease ends)
            while self.calls.busy and time.monotonic() < deadline:
                self.calls.pump()
                time.sleep(0.005)
        self.calls.close()
        self.parameters.close()
        self.clock.close()
        self.topics.close()
        self.log.info(self.topics.summary())


class _Signals:
    """SIGINT and SIGTERM noted, not raised: the loop stops and cleans up."""

    def __init__(self) -> None:
        self.received = 0
        signal.signal(signal.SIGINT, self._on)
        signal.signal(signal.SIGTERM, self._on)

    def _on(self, sig: int, _frame: Any) -> None:
        self.received = sig


def check_options(port: int, queue: int, nice: int = 0) -> str | None:
    """Why the options cannot be served, or None."""
    if not 0 <= port <= 65535:
        return f"--port {port}: must be 0..65535 (0: any free port)"
    if queue < 1:
        return f"--queue {queue}: must be at least 1"
    if not 0 <= nice <= 19:
        return f"--nice {nice}: must be 0..19"
    return None


def start_server(
    host: str, port: int, queue: int, allow_control: bool = False
) -> tuple[Any, foxglove.Context, Listener]:
    """The Foxglove WebSocket server on its own context (only the bridge's channels).

    Raises:
        RuntimeError: the address cannot be served (the port is in use, an unknown host).
    """
    context = foxglove.Context()
    listener = Listener(threading.Event())
    capabilities = [Capability.Services, Capability.Parameters, Capability.Time]
    if allow_control:
        capabilities.append(Capability.ClientPublish)
    server = foxglove.start_server(
        name=NAME,
        host=host,
        port=port,
        context=context,
        capabilities=capabilities,
        supported_encodings=["cdr"],
        server_listener=listener,
        message_backlog_size=max(queue, MIN_BACKLOG),
    )
    return server, context, listener


def ros_node(ros_args: Sequence[str] | None, domain_id: int | None = None) -> Node:
    """The bridge's node in a context of its own (on ``domain_id``, default ROS_DOMAIN_ID): no
    rosout, no parameter services of its own. Raises RCLError or NameValidationException for
    bad ROS arguments."""
    context = rclpy.Context()
    rclpy_init(
        args=[NAME, *(ros_args or [])],
        context=context,
        signal_handler_options=SignalHandlerOptions.NO,
        **({} if domain_id is None else {"domain_id": domain_id}),
    )
    try:
        return rclpy.create_node(
            NAME, context=context, enable_rosout=False, start_parameter_services=False
        )
    except BaseException:
        rclpy.try_shutdown(context=context)
        raise


def _error(text: str) -> int:
    print(f"{NAME}: {text}", file=sys.stderr, flush=True)
    return 2


def _stopper(
    stop_event: StopFlag | None, signals: _Signals | None, node: Node
) -> Callable[[], bool]:
    parent = ParentWatch()

    def stop() -> bool:
        if stop_event is not None and stop_event.is_set():
            return True
        if signals is not None and signals.received:
            return True
        if parent.gone():
            node.get_logger().warning(f"the supervising process (pid {parent.pid}) is gone")
            return True
        return False

    return stop


def serve(
    port: int = DEFAULT_PORT,
    host: str = DEFAULT_HOST,
    topics: Sequence[str] | None = None,
    queue: int = DEFAULT_QUEUE,
    ros_args: Sequence[str] | None = None,
    stop_event: StopFlag | None = None,
    nice: int = 0,
    allow_control: bool = False,
    domain: int | None = None,
) -> int:
    """Serve the graph on ws://host:port until SIGINT/SIGTERM or ``stop_event``; the exit code.

    With ``stop_event`` (a threading or multiprocessing Event) it installs no signal handler, so
    it may run in any thread; without one it must run in the main thread. ``nice`` lowers the
    scheduling priority of the calling thread and of every thread the bridge starts (DDS,
    WebSocket server, sender), so that on a busy machine the twin gets the CPU first and the
    bridge drops (counted) instead (the command's default is 10). ``allow_control`` offers
    clientPublish: the viewers' tunnel and surface commands, under claims (client_publish).
    ``domain`` (``--domain``) overrides ROS_DOMAIN_ID (rollwing_ros.ros.plumbing.domains).
    """
    problem = check_options(port, queue, nice)
    if problem is not None:
        return _error(problem)
    try:
        chosen = choose_domain(domain, private=False)
    except ValueError as err:
        return _error(str(err))
    if nice:
        os.nice(nice)
    refused_security = check_security(NAME)
    if refused_security is not None:
        return refused_security
    signals = _Signals() if stop_event is None else None
    try:
        server, context, listener = start_server(host, port, queue, allow_control)
    except RuntimeError as err:
        return _error(f"cannot serve on {host}:{port}: {str(err).removeprefix('FoxgloveError: ')}")
    try:
        node = ros_node(ros_args, chosen.id)
    except (RCLError, NameValidationException, ValueError) as err:
        server.stop()
        return _error(f"bad ROS arguments: {str(err).splitlines()[0]}")
    refused = RefusedSubscriptions(listener.wake)
    refused.install()
    bridge = Bridge(node, server, context, listener, topics, queue, allow_control, refused)
    control = (
        "control ON: viewers may command the tunnel and surfaces (--allow-control)"
        if allow_control
        else "control off: viewers watch, call services and set parameters (--allow-control "
        "to let them command)"
    )
    if allow_control and host not in ("127.0.0.1", "localhost", "::1"):
        node.get_logger().warning(
            f"--allow-control on {host}: anyone who reaches this port may command the tunnel "
            "(the server has no authentication)"
        )
    node.get_logger().info(
        f"serving the ROS graph of {chosen.describe()} on ws://{host}:{server.port} (Foxglove "
        f"WebSocket: {server.app_url()}); {control}; layout to import: {layout_path()}"
    )
    try:
        bridge.run(_stopper(stop_event, signals, node))
    finally:
        bridge.close()
        refused.remove()
        server.stop()
        ros_context = node.context
        node.destroy_node()
        rclpy.try_shutdown(context=ros_context)
    return 128 + signal.SIGTERM if signals is not None and signals.received == signal.SIGTERM else 0
