"""ROS work asked for by the WebSocket server's threads, done on the bridge's ROS thread.

rclpy may touch the bridge's node from one thread only (the loop of :class:`~.server.Bridge`),
but service calls, parameter requests and client messages arrive on the server's threads. Those
threads hand the work over here and wait for it on a :class:`concurrent.futures.Future` with a
timeout, so a ROS service that never answers costs the caller an error, never a hung server:

- :meth:`RosCalls.run` queues a function to run on the ROS thread (creating a publisher, say);
- :meth:`RosCalls.call` queues a service request; the ROS thread sends it with the client's raw
  handle (``send_request``) and takes the response with ``take_response`` on each pass (no
  executor, like the subscriptions), failing it with :class:`TimeoutError` at its deadline.

Service clients are made once per service, as soon as discovery sees the service (see
:meth:`RosCalls.client`): a client made just before its call may wait seconds to be matched.
"""

from __future__ import annotations

import queue as queue_mod
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass
from typing import Any

from rclpy.node import Node

#: Seconds a service call may take before it fails (its future gets a TimeoutError).
CALL_TIMEOUT = 5.0


@dataclass
class Pending:
    """One request sent (``sequence`` set) or waiting for its service to be ready."""

    srv_type: Any
    name: str
    request: Any
    future: Future[Any]
    deadline: float
    sequence: int | None = None


class RosCalls:
    """Work and service calls handed from other threads to the ROS thread (module docstring)."""

    def __init__(self, node: Node, wake: threading.Event):
        self.node = node
        self.wake = wake  # set when work arrives, so the ROS loop stops waiting
        self._inbox: queue_mod.SimpleQueue[Callable[[], None]] = queue_mod.SimpleQueue()
        self._clients: dict[str, Any] = {}
        self._pending: list[Pending] = []

    # -- from any thread ----------------------------------------------------------------------
    def run(self, fn: Callable[[], Any]) -> Future[Any]:
        """Run ``fn`` on the ROS thread; its result (or exception) on the future."""
        future: Future[Any] = Future()

        def job() -> None:
            if future.set_running_or_notify_cancel():
                try:
                    future.set_result(fn())
                except Exception as err:  # handed to the waiting thread
                    future.set_exception(err)

        self._inbox.put(job)
        self.wake.set()
        return future

    def call(
        self, srv_type: Any, name: str, request: Any, timeout: float = CALL_TIMEOUT
    ) -> Future[Any]:
        """Call service ``name``; the response (or TimeoutError) on the future."""
        future: Future[Any] = Future()
        pending = Pending(srv_type, name, request, future, time.monotonic() + timeout)
        self._inbox.put(lambda: self._pending.append(pending))
        self.wake.set()
        return future

    # -- on the ROS thread --------------------------------------------------------------------
    def client(self, srv_type: Any, name: str) -> Any:
        """The client of service ``name`` (made once; a new type makes a new client)."""
        client = self._clients.get(name)
        if client is not None and client.srv_type is not srv_type:
            self.node.destroy_client(client)
            client = None
        if client is None:
            client = self._clients[name] = self.node.create_client(srv_type, name)
        return client

    def forget(self, name: str) -> None:
        """Destroy the client of a service that is gone."""
        client = self._clients.pop(name, None)
        if client is not None:
            self.node.destroy_client(client)

    @property
    def busy(self) -> bool:
        """Calls are in flight (the loop polls for their responses without waiting long)."""
        return bool(self._pending)

    def pump(self) -> None:
        """Run queued work, send ready requests, take responses, fail the overdue."""
        while True:
            try:
                job = self._inbox.get_nowait()
            except queue_mod.Empty:
                break
            job()
        if not self._pending:
            return
        now = time.monotonic()
        still: list[Pending] = []
        for p in self._pending:
            if p.future.done():
                continue
            try:
                done = self._advance(p)
            except Exception as err:  # a bad request, a destroyed client: the caller hears it
                p.future.set_exception(err)
                continue
            if done:
                continue
            if now >= p.deadline:
                state = "no answer" if p.sequence is not None else "the service is not available"
                p.future.set_exception(TimeoutError(f"{p.name}: {state} (timed out)"))
                continue
            still.append(p)
        self._pending = still

    def _advance(self, p: Pending) -> bool:
        """Send ``p`` once its service is ready, or take its response; True when answered."""
        client = self.client(p.srv_type, p.name)
        if p.sequence is None:
            if not client.service_is_ready():
                return False
            with client.handle:
                p.sequence = int(client.handle.send_request(p.request))
            return False
        while True:
            with client.handle:
                header, response = client.handle.take_response(p.srv_type.Response)
            if header is None:
                return False
            seq = int(header.request_id.sequence_number)
            for other in self._pending:  # (a response may answer another call to the service)
                if other.name == p.name and other.sequence == seq and not other.future.done():
                    other.future.set_result(response)
            if p.future.done():
                return True

    def close(self) -> None:
        for p in self._pending:
            if not p.future.done():
                p.future.set_exception(TimeoutError(f"{p.name}: the bridge is stopping"))
        self._pending.clear()
        for name in list(self._clients):
            self.forget(name)
