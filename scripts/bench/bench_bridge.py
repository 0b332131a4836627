"""Benchmark: a slow Foxglove viewer never slows the twin (prints figures; not a test).

The sim node runs unpaced (own clock, time_scale 0, best-effort sensors: as fast as it can,
`bench_twin.py`) at U = 15 m/s, and its sim-to-wall ratio is read from /clock over windows of
``--seconds`` of wall time, in these conditions:
  * no subscriber on /r30a;
  * a plain best-effort ROS subscriber on /r30a, never drained: what one more reader of the
    stream costs the twin in DDS, whoever it is;
  * ``python -m rollwing_ros.bridge`` running (at its default --nice 10), no client subscribed:
    no ROS subscription, nothing to do;
  * the bridge with a fast client subscribed to /r30a (it reads every frame as it comes);
  * the bridge with a slow client subscribed to /r30a (a one-frame receive queue, one frame read
    every 0.5 s: its socket stays full and the server drops its oldest messages).
The twin's own speed drifts by tens of per cent over seconds on a shared machine, so the
conditions are interleaved: each repeat starts one twin, alternates the two bridge-less ones,
starts the bridge and cycles its three (the two clients stay connected and subscribe in their
windows only), stops it and alternates the bridge-less ones once more. Figures are medians over all
windows. The clients run in this process at niceness 10, as a Foxglove app would run beside the
twin (or on another machine). On a 2-core machine the bridge and a fast client compete with the
twin for the CPU; what the benchmark shows is that the slow client costs the twin no more than the
fast one: no back-pressure reaches the twin.

Nodes are started with rollwing_ros.ros.plumbing.launch (NodeSpec, NodeProcess); /clock is sampled with an
executor-free Inbox (rollwing_ros.ros.plumbing.inbox), so that the benchmark itself costs little.

Usage: python scripts/bench/bench_bridge.py [--seconds S] [--repeats N] [--rounds N]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import socket
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager
from pathlib import Path
from typing import Any

from rclpy.qos import QoSProfile, ReliabilityPolicy
from rollwing_msgs.msg import R30AChannel, TunnelCommand
from rosgraph_msgs.msg import Clock
from timing import Stats, figure
from websockets.sync.client import ClientConnection, connect

from rollwing_ros.ros.nodes.bridge import bridge_spec
from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
from rollwing_ros.ros.plumbing.inbox import Inbox
from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec

#: As bench_twin: a quick tunnel, one command holding it, own clock, as fast as it can.
TWIN = {
    "aero_model": "rom",
    "own_clock": True,
    "time_scale": 0.0,
    "tunnel.max_rate": 20.0,
    "tunnel.time_constant": 0.1,
    "safety.command_timeout": 0.0,
    # per-sample /r30a at any speed: the heaviest stream a viewer can ask the bridge for (one
    # message a sample). Unpaced the twin sends /r30a/block by default (r30a_stream auto), and
    # the clients on /r30a then measured nothing (0 messages taken)
    "r30a_stream": "samples",
}
NONE, PLAIN = "no subscriber", "ROS subscriber"
IDLE, FAST, SLOW = "bridge, no client", "bridge, fast client", "bridge, slow client"
SLOW_READ_PERIOD = 0.5
VIEWER_NICE = 10
MATCH = 1.0  # s for a new subscription to be made and matched before a window

Condition = Callable[[], AbstractContextManager[Any]]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def sim_seconds(clock: Inbox, timeout: float = 10.0) -> tuple[float, float]:
    """(wall time, sim time) of the next /clock message to arrive."""
    clock.take()
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        got = clock.take()
        if got:
            return time.monotonic(), got[-1].clock.sec + 1e-9 * got[-1].clock.nanosec
        time.sleep(0.001)
    raise TimeoutError("no /clock from the twin")


def ratio_over(clock: Inbox, seconds: float) -> float:
    """The twin's sim-to-wall ratio over ``seconds`` of wall time."""
    w0, s0 = sim_seconds(clock)
    time.sleep(seconds)
    w1, s1 = sim_seconds(clock)
    return (s1 - s0) / (w1 - w0)


class Viewer(threading.Thread):
    """A Foxglove client, connected throughout, subscribed to /r30a while :meth:`subscribed`;
    it reads every frame, or one per ``read_period`` s with a one-frame receive queue."""

    def __init__(self, port: int, read_period: float = 0.0):
        super().__init__(daemon=True)
        self.read_period = read_period
        self._stack = contextlib.ExitStack()
        self.ws: ClientConnection = self._stack.enter_context(
            connect(
                f"ws://127.0.0.1:{port}",
                subprotocols=["foxglove.sdk.v1"],  # type: ignore[list-item]
                max_queue=1 if read_period else 64,
                ping_interval=None,  # a stalled reader would miss its pongs
                close_timeout=1.0,
            )
        )
        self.channel = self.find_r30a()
        self.frames = 0
        self.done = threading.Event()
        self.next_id = 1

    def find_r30a(self) -> int:
        while True:
            op = json.loads(self.ws.recv(timeout=30.0))
            for ch in op.get("channels", []):
                if ch["topic"] == "/r30a":
                    return int(ch["id"])

    @contextlib.contextmanager
    def subscribed(self) -> Iterator[None]:
        sub, self.next_id = self.next_id, self.next_id + 1
        subs = [{"id": sub, "channelId": self.channel}]
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
        time.sleep(MATCH)
        try:
            yield
        finally:
            self.ws.send(json.dumps({"op": "unsubscribe", "subscriptionIds": [sub]}))

    def run(self) -> None:
        while not self.done.is_set():
            try:
                msg = self.ws.recv(timeout=0.2)
            except TimeoutError:
                continue
            except Exception:
                return  # closed
            self.frames += isinstance(msg, bytes)
            if self.read_period:
                self.done.wait(self.read_period)

    def close(self) -> None:
        self.done.set()
        self.join(10.0)
        self._stack.close()


@contextlib.contextmanager
def plain_subscriber(g: Graph) -> Iterator[None]:
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)
    inbox = Inbox(g.node, R30AChannel, "/r30a", qos, raw=True)
    time.sleep(MATCH)
    try:
        yield
    finally:
        inbox.destroy()


def wait_for_port(port: int, timeout: float = 30.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=1.0).close()
            return
        except OSError:
            time.sleep(0.1)
    raise TimeoutError(f"the bridge did not listen on {port}")


class Windows:
    """Ratios (and frames read per second by the viewer, if any) per condition."""

    def __init__(self, clock: Inbox, seconds: float):
        self.clock, self.seconds = clock, seconds
        self.ratios: dict[str, list[float]] = {}
        self.rates: dict[str, list[float]] = {}
        self.viewers: dict[str, Viewer] = {}

    def cycle(self, conditions: dict[str, Condition], rounds: int, shift: int) -> None:
        """``rounds`` rounds of one window each, the order rotated by ``shift`` every round."""
        names = list(conditions)
        for r in range(rounds):
            k = (shift + r) % len(names)
            for name in names[k:] + names[:k]:
                self.window(name, conditions[name])

    def window(self, name: str, condition: Condition) -> None:
        viewer = self.viewers.get(name)
        with condition():
            n0 = viewer.frames if viewer else 0
            self.ratios.setdefault(name, []).append(ratio_over(self.clock, self.seconds))
            if viewer:
                self.rates.setdefault(name, []).append((viewer.frames - n0) / self.seconds)


def one_repeat(repeat: int, seconds: float, rounds: int, out: Windows | None, log: Path) -> Windows:
    """One twin: bridge-less windows, the bridge's windows, bridge-less windows again."""
    domain, port = fresh_domain_id(), free_port()
    sim = NodeProcess(NodeSpec("rollwing_ros.sim_node", parameters=TWIN), domain_id=domain)
    bridge = NodeProcess(bridge_spec(port=port), domain_id=domain, log_path=str(log))
    sim.start()
    try:
        with Graph(domain) as g:
            qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
            clock = Inbox(g.node, Clock, "/clock", qos)
            sim_seconds(clock, 30.0)
            g.send("/tunnel/command", TunnelCommand(airspeed_setpoint=15.0))
            time.sleep(2.0)
            w = out or Windows(clock, seconds)
            w.clock = clock
            bare: dict[str, Condition] = {
                NONE: contextlib.nullcontext,
                PLAIN: lambda: plain_subscriber(g),
            }
            w.cycle(bare, rounds, repeat)
            bridge.start()
            wait_for_port(port)
            w.viewers = {FAST: Viewer(port), SLOW: Viewer(port, SLOW_READ_PERIOD)}
            for v in w.viewers.values():
                v.start()
            bridged: dict[str, Condition] = {
                IDLE: contextlib.nullcontext,
                FAST: w.viewers[FAST].subscribed,
                SLOW: w.viewers[SLOW].subscribed,
            }
            w.cycle(bridged, rounds + 1, repeat)
            for v in w.viewers.values():
                v.close()
            w.viewers = {}
            bridge.stop()
            w.cycle(bare, 1, repeat + 1)
            clock.destroy()
    finally:
        bridge.stop()
        sim.stop()
    summary = [line for line in bridge.log().splitlines() if "messages taken" in line]
    print(f"  twin {repeat + 1}, the bridge: " + (summary[-1].split("]: ")[-1] if summary else "?"))
    return w


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--seconds", type=float, default=3.0, help="wall time of each window")
    ap.add_argument("--repeats", type=int, default=2, help="twins started")
    ap.add_argument(
        "--rounds", type=int, default=2, help="rounds of bridge-less windows (bridge: one more)"
    )
    ap.add_argument("--log", default="/tmp/bench_bridge.log", help="the bridge's log")
    args = ap.parse_args()
    # The viewers stand for a Foxglove app, which runs at a lower priority than the twin (or on
    # another machine); so does the bridge (its --nice, default 10). /clock is still read on time.
    os.nice(VIEWER_NICE)

    w: Windows | None = None
    for r in range(args.repeats):
        w = one_repeat(r, args.seconds, args.rounds, w, Path(args.log))
    assert w is not None
    figure(
        f"twin unpaced (ROM, U = 15 m/s, best-effort sensors), sim-to-wall ratio from /clock: "
        f"{args.seconds:.0f} s windows, interleaved, {args.repeats} twins",
        blank=True,
    )
    base = Stats(w.ratios[NONE]).median
    for name, values in w.ratios.items():
        st = Stats(values)
        rate = Stats(w.rates[name]).median if name in w.rates else 0.0
        seen = f"; the viewer read {rate:.0f} frames/s" if name in w.rates else ""
        print(
            f"  {name:<19} {st.spread('x real time', '.1f')}, "
            f"{st.median / base:.2f} of no subscriber{seen}"
        )
    slow, fast = Stats(w.ratios[SLOW]).median, Stats(w.ratios[FAST]).median
    figure(f"slow viewer / fast viewer: {slow / fast:.2f} (1 or more: a slow viewer costs nothing)")


if __name__ == "__main__":
    main()
