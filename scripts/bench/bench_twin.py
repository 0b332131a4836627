"""Benchmark of the twin over a real ROS 2 graph (prints figures; not a test).

Measures, with the sim node as a separate process in a private domain:
  * time from launching ``python -m rollwing_ros.sim_node`` to the first R30A sample (target 2 s);
  * the R30A channel at 1 kHz in real time with the ROM at U = 15 m/s: achieved rate and the
    jitter of inter-arrival times at a subscriber (percentiles);
  * the largest sim-time speed-up (own clock, as fast as possible) with the ROM and with the full
    model, at U = 15 and 25 m/s, with a subscriber on the R30A channel: as blocks (/r30a/block,
    the default faster than real time) and per sample (/r30a) for the ROM (target at least 20x);
  * in sim time as fast as possible, how long (in sim time) a tunnel command takes to reach the
    rig: from the last /clock seen when it is sent to the first /tunnel/state with the new setpoint
    (an upper bound: /clock comes at most every 10 ms of wall time, a second of sim time at 100x,
    and reaches the benchmark late too; /tunnel/state comes once a chunk);
  * the rig alone (no ROS) in the same run, for the share of the physics: in 2 s chunks and in the
    node's chunks as fast as possible (sim_node.FAST_CHUNK; the sensor emulation's cost is per
    chunk).

Nodes are started with rollwing_ros.ros.plumbing.launch (NodeSpec, NodeProcess), watched with
rollwing_ros.ros.plumbing.graph (Graph); timing with scripts/bench/timing.py.

Usage: python scripts/bench/bench_twin.py [--seconds S] [--repeats N] [--commands N]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Mapping
from typing import Any

import numpy as np
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rollwing_msgs.msg import R30ABlock, R30AChannel, TunnelCommand, TunnelState
from rosgraph_msgs.msg import Clock
from timing import Stats, figure, measure

from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.rig.rig import Rig
from rollwing_ros.rig.tunnel import TunnelModel
from rollwing_ros.rig.twin_config import twin_from_dict
from rollwing_ros.ros.nodes.sim_node import FAST_CHUNK
from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec

# A quick tunnel, so that the commanded airspeed is reached within the 2 s settling time.
# One command holds the tunnel for a whole measurement: no command lease.
FAST_TUNNEL = {"tunnel.max_rate": 20.0, "tunnel.time_constant": 0.1, "safety.command_timeout": 0.0}
# Own clock, as fast as it can (no pacing to wall time).
AS_FAST_AS_POSSIBLE = {"own_clock": True, "time_scale": 0.0}


def sim_spec(parameters: Mapping[str, Any]) -> NodeSpec:
    return NodeSpec("rollwing_ros.sim_node", parameters={**parameters, **FAST_TUNNEL})


def stamp_s(m: Any) -> float:
    return m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec


def run_node(
    parameters: Mapping[str, Any], speed: float, seconds: float
) -> tuple[float, list[float], list[float]]:
    """Launch, command ``speed``, record arrival wall times and stamps for ``seconds`` of wall time."""
    domain = fresh_domain_id()
    sim = NodeProcess(sim_spec(parameters), domain_id=domain).start()
    t0 = time.monotonic()
    arrivals: list[float] = []
    stamps: list[float] = []
    try:
        with Graph(domain) as g:

            def on_msg(m: R30AChannel) -> None:
                arrivals.append(time.monotonic())
                stamps.append(stamp_s(m))

            def on_block(m: R30ABlock) -> None:
                now = time.monotonic()
                t0 = stamp_s(m)
                for k in range(len(m.roll_rate)):
                    arrivals.append(now)
                    stamps.append(t0 + k * m.sample_period)

            qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)
            g.node.create_subscription(R30AChannel, "/r30a", on_msg, qos)
            g.node.create_subscription(R30ABlock, "/r30a/block", on_block, qos)
            g.spin_until(lambda: len(arrivals) > 0, 20.0)
            first = time.monotonic() - t0
            g.send("/tunnel/command", TunnelCommand(airspeed_setpoint=speed))
            g.spin_for(2.0)
            arrivals.clear()
            stamps.clear()
            g.spin_for(seconds)
    finally:
        sim.stop()
    return first, arrivals, stamps


def command_latency(parameters: Mapping[str, Any], commands: int) -> list[float]:
    """Sim-time delay from sending each of ``commands`` setpoints to the rig taking it."""
    domain = fresh_domain_id()
    sim = NodeProcess(sim_spec(parameters), domain_id=domain).start()
    delays: list[float] = []
    try:
        with Graph(domain) as g:
            clock = g.collect(Clock, "/clock", QoSProfile(depth=10))
            state = g.collect(TunnelState, "/tunnel/state")
            g.spin_until(lambda: bool(clock) and bool(state), 20.0)
            # a first command, not timed: the publisher's discovery takes wall seconds (hundreds
            # of seconds of sim time at this speed)
            g.send("/tunnel/command", TunnelCommand(airspeed_setpoint=9.0))
            g.spin_for(0.5)
            for k in range(commands):
                target = 10.0 + (k % 7)
                state.clear()
                t_sent = clock[-1].clock.sec + 1e-9 * clock[-1].clock.nanosec
                g.send("/tunnel/command", TunnelCommand(airspeed_setpoint=target))

                def taken(target: float = target) -> bool:
                    return any(m.airspeed_setpoint == target for m in state)

                if not g.spin_until(taken, 10.0):
                    continue
                m = next(m for m in state if m.airspeed_setpoint == target)
                delays.append(m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec - t_sent)
                g.spin_for(0.05)
    finally:
        sim.stop()
    return delays


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--repeats", type=int, default=3, help="runs of each sim-time case")
    ap.add_argument(
        "--commands", type=int, default=40, help="tunnel commands for the command latency"
    )
    args = ap.parse_args()

    figure("real time, ROM, U = 15 m/s, R30A at 1 kHz")
    first, arr, st = run_node({"aero_model": "rom"}, 15.0, args.seconds)
    gaps = Stats(list(np.diff(np.array(arr)) * 1e3))
    print(f"  first R30A sample {first:.2f} s after launch (target 2 s)")
    print(
        f"  achieved rate {len(arr) / args.seconds:.1f} Hz received; sample stamps span "
        f"{st[-1] - st[0]:.3f} s for {len(st)} samples"
    )
    print(
        "  inter-arrival (ms): "
        + ", ".join(f"p{q} {gaps.percentile(q):.3f}" for q in (1, 50, 90, 99, 99.9))
        + f", max {gaps.max:.2f}"
    )
    lag = (np.array(arr) - np.array(arr)[0]) - (np.array(st) - st[0])
    print(f"  stamp-to-arrival drift over the run: {1e3 * (lag[-1] - lag[0]):.2f} ms")

    for model, stream in (("rom", "blocks"), ("rom", "samples"), ("full", "blocks")):
        for u in (15.0, 25.0):
            speeds, shares = [], []
            for _ in range(args.repeats):
                params = {"aero_model": model, "r30a_stream": stream, **AS_FAST_AS_POSSIBLE}
                _, arr, st = run_node(params, u, args.seconds)
                speeds.append((st[-1] - st[0]) / (arr[-1] - arr[0]))
                shares.append(len(st) / (st[-1] - st[0]) / 1e3)
            speed_up = Stats(speeds).spread("x real time", ".1f", n=False, note="target >= 20x")
            figure(
                f"sim time as fast as possible, {model}, R30A {stream}, U = {u} m/s: speed-up "
                f"{speed_up}; {Stats(shares).median:.2f} of the samples received"
            )

    delays = Stats(command_latency({"aero_model": "rom", **AS_FAST_AS_POSSIBLE}, args.commands))
    figure(
        f"sim time as fast as possible, rom: a tunnel command reaches the rig after "
        f"median {delays.median:.3f} s, p90 {delays.percentile(90):.3f} s, max "
        f"{delays.max:.3f} s of sim time ({delays.n} commands)"
    )

    cfg = load_config("experimental_rig")
    for model in ("rom", "full"):
        rig = Rig(cfg, twin_from_dict({**cfg.extra["twin"], "aero_model": model}))
        rig.set_tunnel(TunnelModel(time_constant=0.1, max_rate=20.0))
        for u in (15.0, 25.0):
            rig.set_airspeed(u)
            rig.advance(3.0)
            for chunk in (2.0, FAST_CHUNK):

                def two_seconds(rig: Rig = rig, chunk: float = chunk) -> None:
                    for _ in range(round(2.0 / chunk)):
                        rig.advance(chunk)

                wall = measure(two_seconds, 5)
                speed_up = Stats([2.0 / t for t in wall.samples])
                figure(
                    f"rig alone (no ROS), {model}, U = {u} m/s, {chunk:g} s chunks: "
                    + speed_up.spread("x real time", ".0f", n=False)
                )


if __name__ == "__main__":
    main()
