"""What the tests that talk to the Foxglove bridge share: a free port, a poll with a timeout, and
a plain WebSocket client (the `websockets` package: a real client, not the bridge's own code)."""

from __future__ import annotations

import json
import socket
import time
from collections.abc import Callable
from typing import Any

from websockets.sync.client import connect

#: The subprotocol foxglove-sdk serves (the only one: it refuses foxglove.websocket.v1).
SUBPROTOCOL = "foxglove.sdk.v1"


def free_port() -> int:
    """A TCP port free on 127.0.0.1 now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def wait_for(predicate: Callable[[], Any], timeout: float, what: str) -> Any:
    """Poll ``predicate`` until it returns something true; fail with ``what`` after ``timeout``."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        got = predicate()
        if got:
            return got
        time.sleep(0.02)
    got = predicate()
    assert got, f"timed out after {timeout} s waiting for {what}"
    return got


def advertised_topics(port: int, wanted: set[str], timeout: float) -> set[str]:
    """Connect to the bridge on ``port`` (retrying until it listens) and collect the topics it
    advertises until ``wanted`` are among them or ``timeout`` s have passed; the topics seen."""
    deadline = time.monotonic() + timeout

    def attempt() -> Any:
        try:
            return connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL])  # type: ignore[list-item]
        except OSError:
            return None

    seen: set[str] = set()
    with wait_for(attempt, timeout, f"the bridge to listen on {port}") as ws:
        while not wanted <= seen and time.monotonic() < deadline:
            try:
                msg = ws.recv(timeout=0.5)
            except TimeoutError:
                continue
            if isinstance(msg, str) and json.loads(msg)["op"] == "advertise":
                seen |= {c["topic"] for c in json.loads(msg)["channels"]}
    return seen
