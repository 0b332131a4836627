"""Every node's ROS parameters in Foxglove's Parameters panel (Capability.Parameters).

Names are as foxglove_bridge writes them: the node's fully qualified name, a dot, the parameter's
name (``/rollwing_sim.safety.command_timeout``; a node name has no dots, so the first dot splits
them). Values are read and written through each node's own rcl_interfaces services
(``list_parameters``, ``get_parameters``, ``set_parameters``), so the node's own checks apply: a
value the node refuses is not set, the client gets the unchanged value back, and a status
message (warning, id ``rollwing_bridge.parameters``) says which parameter and why, as
foxglove_bridge does.

A client that subscribes to parameters (the Parameters panel does) is sent their new values as
the nodes announce them on ``/parameter_events``, whoever changed them: the bridge reads that
topic only while some client subscribes to some parameter.

The server calls ``on_get_parameters`` and ``on_set_parameters`` on its own thread and wants the
values back: the calls are handed to the ROS thread (:class:`~.calls.RosCalls`), every node
asked at once, and waited for together for at most ``timeout`` s; a node that does not answer in
time is left out of the answer (logged), it never holds the server up longer.
"""

from __future__ import annotations

import threading
import time
from concurrent.futures import Future
from typing import Any

import foxglove
from foxglove.websocket import Parameter, ParameterType
from rcl_interfaces.msg import Parameter as RosParameter
from rcl_interfaces.msg import ParameterEvent, ParameterValue
from rcl_interfaces.msg import ParameterType as T
from rcl_interfaces.srv import GetParameters, ListParameters, SetParameters
from rclpy.node import Node

from rollwing_ros.ros.nodes.bridge.calls import RosCalls

#: Seconds a parameter request waits for the nodes (the server's poll loop waits meanwhile).
PARAMETER_TIMEOUT = 3.0

STATUS_ID = "rollwing_bridge.parameters"
#: ParameterValue field of each ROS parameter type.
FIELDS = {
    T.PARAMETER_BOOL: "bool_value",
    T.PARAMETER_INTEGER: "integer_value",
    T.PARAMETER_DOUBLE: "double_value",
    T.PARAMETER_STRING: "string_value",
    T.PARAMETER_BYTE_ARRAY: "byte_array_value",
    T.PARAMETER_BOOL_ARRAY: "bool_array_value",
    T.PARAMETER_INTEGER_ARRAY: "integer_array_value",
    T.PARAMETER_DOUBLE_ARRAY: "double_array_value",
    T.PARAMETER_STRING_ARRAY: "string_array_value",
}


class ParameterRefused(ValueError):
    """A value that cannot become the parameter's ROS type."""


def to_foxglove(name: str, value: ParameterValue) -> Parameter | None:
    """The Foxglove parameter of a ROS value (None: not set)."""
    kind = int(value.type)
    if kind not in FIELDS:
        return None
    raw = getattr(value, FIELDS[kind])
    if kind == T.PARAMETER_DOUBLE:
        return Parameter(name, value=float(raw), type=ParameterType.Float64)
    if kind == T.PARAMETER_DOUBLE_ARRAY:
        return Parameter(name, value=[float(v) for v in raw], type=ParameterType.Float64Array)
    if kind == T.PARAMETER_BYTE_ARRAY:
        return Parameter(name, value=bytes(b[0] if isinstance(b, bytes) else b for b in raw))
    if kind in (T.PARAMETER_BOOL_ARRAY, T.PARAMETER_INTEGER_ARRAY, T.PARAMETER_STRING_ARRAY):
        return Parameter(name, value=list(raw))
    return Parameter(name, value=raw)


def to_ros(kind: int, value: Any) -> ParameterValue:
    """``value`` (as a client sent it) as a ROS value of type ``kind``, the parameter's own type
    (a whole number for a double is a double; anything else that does not fit is refused)."""
    out = ParameterValue(type=kind)
    try:
        if kind == T.PARAMETER_BOOL and isinstance(value, bool):
            out.bool_value = value
        elif kind == T.PARAMETER_INTEGER and isinstance(value, int) and not isinstance(value, bool):
            out.integer_value = value
        elif kind == T.PARAMETER_DOUBLE and isinstance(value, int | float):
            if isinstance(value, bool):
                raise TypeError
            out.double_value = float(value)
        elif kind == T.PARAMETER_STRING and isinstance(value, str):
            out.string_value = value
        elif kind == T.PARAMETER_BYTE_ARRAY and isinstance(value, bytes):
            out.byte_array_value = [bytes([b]) for b in value]
        elif kind == T.PARAMETER_BOOL_ARRAY and isinstance(value, list):
            if not all(isinstance(v, bool) for v in value):
                raise TypeError
            out.bool_array_value = value
        elif kind == T.PARAMETER_INTEGER_ARRAY and isinstance(value, list):
            out.integer_array_value = [int(v) for v in value]
        elif kind == T.PARAMETER_DOUBLE_ARRAY and isinstance(value, list):
            out.double_array_value = [float(v) for v in value]
        elif kind == T.PARAMETER_STRING_ARRAY and isinstance(value, list):
            out.string_array_value = [str(v) for v in value]
        else:
            raise TypeError
    except (TypeError, ValueError, AssertionError):
        raise ParameterRefused(
            f"{value!r} is not a {FIELDS[kind].removesuffix('_value')}"
        ) from None
    return out


def split_name(name: str) -> tuple[str, str]:
    """``/node.param.sub`` -> (``/node``, ``param.sub``); ValueError when it is not of that form."""
    node, dot, param = name.partition(".")
    if not dot or not param or not node.startswith("/"):
        raise ValueError(f"{name!r} is not /node_name.parameter_name")
    return node, param


class Parameters:
    """Gets and sets the graph's parameters for the server's threads (module docstring)."""

    def __init__(self, node: Node, calls: RosCalls, timeout: float = PARAMETER_TIMEOUT) -> None:
        self.node = node
        self.calls = calls
        self.timeout = timeout
        self.log = node.get_logger()
        self.server: Any = None  # set once the server runs (for status messages)
        self.types: dict[str, int] = {}  # the ROS type of each parameter seen
        self._subscribed: set[str] = set()  # parameter names clients subscribe to
        self._lock = threading.Lock()
        self._events: Any = None  # the /parameter_events subscription, while needed

    # -- updates: /parameter_events to the subscribed clients -------------------------------
    def subscribe(self, names: list[str], on: bool) -> None:
        """Clients subscribed to (``on``) or unsubscribed from ``names`` (server thread)."""
        with self._lock:
            if on:
                self._subscribed.update(names)
            else:
                self._subscribed.difference_update(names)

    def pump(self) -> None:
        """On the ROS thread: follow /parameter_events while wanted; publish what changed."""
        with self._lock:
            wanted = set(self._subscribed)
        if not wanted:
            if self._events is not None:
                self.node.destroy_subscription(self._events)
                self._events = None
            return
        if self._events is None:
            self._events = self.node.create_subscription(
                ParameterEvent, "/parameter_events", lambda _m: None, 1000
            )
            return
        changed = []
        while True:
            got = self._events.handle.take_message(ParameterEvent, False)
            if got is None:
                break
            event = got[0]
            for p in [*event.new_parameters, *event.changed_parameters]:
                full = f"{event.node}.{p.name}"
                if full in wanted:
                    self.types[full] = int(p.value.type)
                    fox = to_foxglove(full, p.value)
                    if fox is not None:
                        changed.append(fox)
        if changed and self.server is not None:
            self.server.publish_parameter_values(changed)

    def close(self) -> None:
        if self._events is not None:
            self.node.destroy_subscription(self._events)
            self._events = None

    def nodes(self) -> list[str]:
        """The graph's nodes that serve parameters (on the ROS thread)."""
        services = {name for name, _ in self.node.get_service_names_and_types()}
        ours = self.node.get_fully_qualified_name()
        out = []
        for name, ns in self.node.get_node_names_and_namespaces():
            fqn = f"{ns.rstrip('/')}/{name}"
            if fqn != ours and f"{fqn}/get_parameters" in services:
                out.append(fqn)
        return sorted(set(out))

    def _wait(self, futures: dict[str, Future[Any]], deadline: float, what: str) -> dict[str, Any]:
        out = {}
        for key, future in futures.items():
            try:
                out[key] = future.result(timeout=max(deadline - time.monotonic(), 0.0))
            except Exception as err:
                self.log.warning(f"{what} of {key}: {str(err) or 'no answer in time'}")
        return out

    def get(self, names: list[str]) -> list[Parameter]:
        """The named parameters (every parameter of every node when ``names`` is empty)."""
        deadline = time.monotonic() + self.timeout
        wanted: dict[str, list[str]] = {}
        if names:
            for name in names:
                try:
                    node, param = split_name(name)
                except ValueError as err:
                    self.log.warning(f"parameter request refused: {err}")
                    continue
                wanted.setdefault(node, []).append(param)
        else:
            try:
                nodes = self.calls.run(self.nodes).result(timeout=self.timeout)
            except Exception as err:
                self.log.warning(f"cannot list the graph's nodes: {err}")
                return []
            # each node listed then asked, all at once: one that does not answer delays no other
            chained = {n: self._list_then_get(n) for n in nodes}
            answered = self._wait(chained, deadline, "parameters")
            wanted = {n: names_ for n, (names_, _) in answered.items()}
            return self._convert({n: r for n, (_, r) in answered.items()}, wanted)
        got = self._wait(
            {
                n: self.calls.call(
                    GetParameters,
                    f"{n}/get_parameters",
                    GetParameters.Request(names=params),
                    self.timeout,
                )
                for n, params in wanted.items()
                if params
            },
            deadline,
            "get_parameters",
        )
        return self._convert(got, wanted)

    def _list_then_get(self, node: str) -> Future[Any]:
        """(names, GetParameters response) of every parameter of ``node``."""
        out: Future[Any] = Future()
        listed = self.calls.call(
            ListParameters, f"{node}/list_parameters", ListParameters.Request(depth=0), self.timeout
        )

        def on_listed(f: Future[Any]) -> None:
            try:
                names = sorted(f.result().result.names)
            except Exception as err:
                out.set_exception(err)
                return
            got = self.calls.call(
                GetParameters,
                f"{node}/get_parameters",
                GetParameters.Request(names=names),
                self.timeout,
            )
            got.add_done_callback(
                lambda g: (
                    out.set_exception(e)
                    if (e := g.exception()) is not None
                    else out.set_result((names, g.result()))
                )
            )

        listed.add_done_callback(on_listed)
        return out

    def _convert(self, got: dict[str, Any], wanted: dict[str, list[str]]) -> list[Parameter]:
        out = []
        for node, response in got.items():
            for param, value in zip(wanted[node], response.values, strict=False):
                full = f"{node}.{param}"
                self.types[full] = int(value.type)
                p = to_foxglove(full, value)
                if p is not None:
                    out.append(p)
        return out

    def set(self, parameters: list[Parameter]) -> list[Parameter]:
        """Set each parameter through its node; the values after (a refused one unchanged)."""
        deadline = time.monotonic() + self.timeout
        by_node: dict[str, list[tuple[str, ParameterValue]]] = {}
        refusals: list[str] = []
        names = []
        for p in parameters:
            try:
                node, param = split_name(p.name)
                kind = self.types.get(p.name)
                if kind is None:
                    self.get([p.name])  # its type, from the node
                    kind = self.types.get(p.name)
                if kind is None or kind not in FIELDS:
                    raise ParameterRefused("no such parameter")
                by_node.setdefault(node, []).append((param, to_ros(kind, p.get_value())))
            except (ValueError, ParameterRefused) as err:
                refusals.append(f"{p.name}: {err}")
            names.append(p.name)
        answers = self._wait(
            {
                n: self.calls.call(
                    SetParameters,
                    f"{n}/set_parameters",
                    SetParameters.Request(
                        parameters=[RosParameter(name=k, value=v) for k, v in items]
                    ),
                    self.timeout,
                )
                for n, items in by_node.items()
            },
            deadline,
            "set_parameters",
        )
        for node, items in by_node.items():
            response = answers.get(node)
            if response is None:
                refusals.extend(f"{node}.{k}: no answer from {node}" for k, _ in items)
                continue
            for (k, _), result in zip(items, response.results, strict=False):
                if result.successful:
                    self.log.info(f"parameter {node}.{k} set for a client")
                else:
                    refusals.append(f"{node}.{k}: {result.reason or 'refused by the node'}")
        if refusals:
            text = "parameter not set: " + "; ".join(refusals)
            self.log.warning(text)
            if self.server is not None:
                self.server.publish_status(text, foxglove.StatusLevel.Warning, STATUS_ID)
        return self.get(names)
