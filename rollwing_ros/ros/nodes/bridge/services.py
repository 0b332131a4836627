"""The graph's ROS services as Foxglove services (Capability.Services), for the Service Call panel.

Every service of the graph is advertised as it is discovered (polled with the topics), and
removed when it is gone. As foxglove_bridge does: the service schema is named by the ROS type
(``std_srvs/srv/Trigger``), its request and response schemas ``<type>_Request`` and
``<type>_Response``, encoding ``ros2msg``, with the full definition of each part (the .srv text
split at ``---``, followed by every message it uses, rosbag2 style); the payloads are CDR.

A call arrives on one of the server's blocking threads: the request is deserialised there,
handed to the ROS thread (:class:`~.calls.RosCalls`), and the thread waits for the response
with a timeout. A service that does not answer in time, a request that does not decode, or a
service that is gone answers the client with an error (the SDK sends the exception's text as a
service call failure); nothing hangs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import foxglove
from foxglove.websocket import MessageSchema, Service, ServiceRequest, ServiceSchema
from rclpy.node import Node
from rclpy.serialization import deserialize_message, serialize_message

from rollwing_ros.interfaces.definitions import DefinitionError, definition_of, share_dirs
from rollwing_ros.interfaces.types import message_class
from rollwing_ros.ros.nodes.bridge.calls import CALL_TIMEOUT, RosCalls


def srv_text(type_name: str) -> tuple[str, str]:
    """The request and response parts of ``pkg/srv/Type``'s .srv text."""
    pkg, kind, name = type_name.split("/")
    if kind != "srv":
        raise DefinitionError(f"not a service type: {type_name}")
    for d in share_dirs():
        f = d / pkg / "srv" / f"{name}.srv"
        if f.exists():
            lines = f.read_text().splitlines()
            cut = next((i for i, line in enumerate(lines) if line.strip() == "---"), None)
            if cut is None:
                raise DefinitionError(f"{f}: no '---' between request and response")
            return "\n".join(lines[:cut]) + "\n", "\n".join(lines[cut + 1 :]) + "\n"
    raise DefinitionError(f"no definition of {type_name}")


def service_schema(type_name: str) -> ServiceSchema:
    """The Foxglove schema of a ROS service type, named as foxglove_bridge names it."""
    pkg = type_name.split("/")[0]
    request, response = srv_text(type_name)
    return ServiceSchema(
        name=type_name,
        request=MessageSchema(
            encoding="cdr",
            schema=foxglove.Schema(
                name=f"{type_name}_Request",
                encoding="ros2msg",
                data=definition_of(pkg, request).encode(),
            ),
        ),
        response=MessageSchema(
            encoding="cdr",
            schema=foxglove.Schema(
                name=f"{type_name}_Response",
                encoding="ros2msg",
                data=definition_of(pkg, response).encode(),
            ),
        ),
    )


@dataclass
class BridgedService:
    name: str
    type_name: str
    srv_type: Any


class ServiceCallError(RuntimeError):
    """A call that cannot be answered; its text goes to the client."""


class Services:
    """Advertises the graph's services on the server and forwards the clients' calls."""

    def __init__(
        self, node: Node, server: Any, calls: RosCalls, timeout: float = CALL_TIMEOUT
    ) -> None:
        self.node = node
        self.server = server
        self.calls = calls
        self.timeout = timeout
        self.log = node.get_logger()
        self.services: dict[str, BridgedService] = {}
        self.skipped: set[tuple[str, str]] = set()

    def discover(self) -> None:
        """Advertise new services, remove those gone (on the ROS thread)."""
        ours = self.node.get_fully_qualified_name() + "/"
        now = {
            name: types[0]
            for name, types in self.node.get_service_names_and_types()
            if types and not name.startswith(ours)
        }
        gone = [name for name in self.services if name not in now]
        if gone:
            self.server.remove_services(gone)
            for name in gone:
                del self.services[name]
                self.calls.forget(name)
                self.log.info(f"service {name} gone")
        added = []
        for name, type_name in sorted(now.items()):
            if name in self.services or (name, type_name) in self.skipped:
                continue
            try:
                srv_type = message_class(type_name)
                schema = service_schema(type_name)
            except (DefinitionError, ImportError, AttributeError, ValueError) as err:
                self.skipped.add((name, type_name))
                self.log.warning(f"not bridging service {name} ({type_name}): {err}")
                continue
            self.calls.client(srv_type, name)  # made now: matched by the time of a call
            self.services[name] = BridgedService(name, type_name, srv_type)
            added.append(Service(name, schema=schema, handler=self.handler(name)))
        if added:
            try:
                self.server.add_services(added)
            except Exception as err:  # (a name the server already has): say so, go on
                self.log.warning(f"cannot advertise services: {err}")
                return
            self.log.info(f"advertising services {', '.join(s.name for s in added)}")

    def handler(self, name: str) -> Any:
        """The function the server calls (on a blocking thread) for a call of ``name``."""

        def handle(request: ServiceRequest) -> bytes:
            return self.forward(name, request)

        return handle

    def forward(self, name: str, request: ServiceRequest) -> bytes:
        """Deserialise, hand to the ROS thread, wait at most ``timeout`` s, serialise."""
        svc = self.services.get(name)
        if svc is None:
            raise ServiceCallError(f"{name}: no such service on the graph (gone?)")
        if request.encoding != "cdr":
            raise ServiceCallError(f"{name}: request encoding {request.encoding!r}, not cdr")
        try:
            ros_request = deserialize_message(bytes(request.payload), svc.srv_type.Request)
        except Exception as err:
            self.log.warning(f"call of {name} from client {request.client_id} refused: {err}")
            raise ServiceCallError(
                f"{name}: the request does not decode as {svc.type_name}"
            ) from None
        future = self.calls.call(svc.srv_type, name, ros_request, self.timeout)
        try:
            response = future.result(timeout=self.timeout + 1.0)
        except TimeoutError as err:
            self.log.warning(f"call of {name} from client {request.client_id}: {err}")
            raise ServiceCallError(str(err) or f"{name}: no answer (timed out)") from None
        except Exception as err:
            self.log.warning(f"call of {name} from client {request.client_id} failed: {err}")
            raise ServiceCallError(f"{name}: {err}") from None
        self.log.info(f"called {name} for client {request.client_id}")
        return bytes(serialize_message(response))
