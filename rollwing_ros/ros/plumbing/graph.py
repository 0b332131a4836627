"""A ROS 2 participant in its own context and domain (real rclpy, real DDS): the experiment uses it
to watch and steer a run, and so do the tests and the benchmarks."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, qos_profile_sensor_data

from rollwing_ros.ros.plumbing.discovery import rclpy_init
from rollwing_ros.ros.plumbing.domains import (  # (where tests and benchmarks import them)
    DEFAULT_DOMAINS,
    DOMAINS_VARIABLE,
    domain_range,
    fresh_domain_id,
)

__all__ = ["DEFAULT_DOMAINS", "DOMAINS_VARIABLE", "Graph", "domain_range", "fresh_domain_id"]


class Graph:
    """A node in a private context on ``domain_id``, with helpers to publish, collect and wait."""

    def __init__(self, domain_id: int):
        self.domain_id = domain_id
        self.context = rclpy.Context()
        rclpy_init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node(f"test_graph_{domain_id}", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._publishers: dict[str, Any] = {}
        self._clients: dict[str, Any] = {}

    def collect(
        self, msg_type: Any, topic: str, qos: QoSProfile = qos_profile_sensor_data
    ) -> list[Any]:
        out: list[Any] = []
        self.node.create_subscription(msg_type, topic, out.append, qos)
        return out

    def send(self, topic: str, msg: Any, timeout: float = 10.0) -> None:
        """Publish one command reliably, once a subscriber has matched (commands are volatile)."""
        from rollwing_ros.ros.plumbing.qos import RELIABLE

        pub = self._publishers.get(topic)
        if pub is None:
            pub = self._publishers[topic] = self.node.create_publisher(type(msg), topic, RELIABLE)
        self.spin_until(lambda: pub.get_subscription_count() > 0, timeout)
        pub.publish(msg)

    def spin_until(self, predicate: Callable[[], bool], timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if predicate():
                return True
            self.executor.spin_once(timeout_sec=0.02)
        return predicate()

    def spin_for(self, seconds: float) -> None:
        self.spin_until(lambda: False, seconds)

    def client(self, srv_type: Any, name: str) -> Any:
        """The client of service ``name`` (made once): made early, before it is needed, its
        discovery is done by the time of the call (a client made just before its call may wait
        seconds for the server to match it, its request reached and its response not)."""
        client = self._clients.get(name)
        if client is None:
            client = self._clients[name] = self.node.create_client(srv_type, name)
        return client

    def call(self, srv_type: Any, name: str, request: Any, timeout: float = 10.0) -> Any:
        client = self.client(srv_type, name)
        if not self.spin_until(client.service_is_ready, timeout):
            raise TimeoutError(f"service {name} not available")
        future = client.call_async(request)
        self.spin_until(future.done, timeout)
        return future.result()

    def parameter_client(self, node: str) -> Any:
        """The client of the node's set_parameters service (see :meth:`client`)."""
        from rcl_interfaces.srv import SetParameters

        return self.client(SetParameters, f"/{node.lstrip('/')}/set_parameters")

    def set_parameters(self, node: str, values: dict[str, Any], timeout: float = 10.0) -> list[str]:
        """Set parameters of the node named ``node`` (its set_parameters service); returns the
        reason of each refusal (empty when all were applied)."""
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter

        request = SetParameters.Request(
            parameters=[Parameter(k, value=v).to_parameter_msg() for k, v in values.items()]
        )
        res = self.call(SetParameters, self.parameter_client(node).srv_name, request, timeout)
        if res is None:
            return [f"no answer from /{node}/set_parameters"]
        return [
            f"{k}: {r.reason}" for k, r in zip(values, res.results, strict=True) if not r.successful
        ]

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        if self.context.ok():
            rclpy.shutdown(context=self.context)

    def __enter__(self) -> Graph:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
