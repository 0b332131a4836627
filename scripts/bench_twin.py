"""Benchmark of the twin over a real ROS 2 graph (prints figures; not a test).

Measures, with the sim node as a separate process in a private domain:
  * time from launching ``python -m rollwing_ros.sim_node`` to the first R30A sample (target 2 s);
  * the R30A channel at 1 kHz in real time with the ROM at U = 15 m/s: achieved rate and the
    jitter of inter-arrival times at a subscriber (percentiles);
  * the largest sim-time speed-up (own clock, as fast as possible) with the ROM and with the full
    model, at U = 15 and 25 m/s, with a subscriber on /r30a (target at least 20x);
  * in sim time as fast as possible, how long (in sim time) a tunnel command takes to reach the
    rig: from the last /clock seen when it is sent to the first /tunnel/state with the new setpoint
    (an upper bound: /clock reaches the benchmark late too; /tunnel/state comes every 0.02 s);
  * the rig alone (no ROS) in the same run, for the share of the physics.

Usage: python scripts/bench_twin.py [--seconds S] [--repeats N]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rollwing_msgs.msg import R30AChannel, TunnelCommand, TunnelState
from rosgraph_msgs.msg import Clock

from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.launcher import NodeProcess
from rollwing_ros.participant import Graph
from rollwing_ros.rig.rig import Rig
from rollwing_ros.rig.tunnel import TunnelModel
from rollwing_ros.rig.twin_config import twin_from_dict

DOMAIN = 1 + os.getpid() % 100


def stamp_s(m: R30AChannel) -> float:
    return m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec


def run_node(
    params: list[str], speed: float, seconds: float
) -> tuple[float, list[float], list[float]]:
    """Launch, command ``speed``, record arrival wall times and stamps for ``seconds`` of wall time."""
    sim = NodeProcess("rollwing_ros.sim_node", ["--ros-args", *params], domain_id=DOMAIN).start()
    t0 = time.monotonic()
    arrivals: list[float] = []
    stamps: list[float] = []
    try:
        with Graph(DOMAIN) as g:

            def on_msg(m: R30AChannel) -> None:
                arrivals.append(time.monotonic())
                stamps.append(stamp_s(m))

            qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)
            g.node.create_subscription(R30AChannel, "/r30a", on_msg, qos)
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


def command_latency(params: list[str], commands: int) -> list[float]:
    """Sim-time delay from sending each of ``commands`` setpoints to the rig taking it."""
    sim = NodeProcess("rollwing_ros.sim_node", ["--ros-args", *params], domain_id=DOMAIN).start()
    delays: list[float] = []
    try:
        with Graph(DOMAIN) as g:
            clock = g.collect(Clock, "/clock", QoSProfile(depth=10))
            state = g.collect(TunnelState, "/tunnel/state")
            g.spin_until(lambda: bool(clock) and bool(state), 20.0)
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
    args = ap.parse_args()
    fast = ["-p", "tunnel.max_rate:=20.0", "-p", "tunnel.time_constant:=0.1"]

    print("== real time, ROM, U = 15 m/s, R30A at 1 kHz")
    first, arr, st = run_node(["-p", "aero_model:=rom", *fast], 15.0, args.seconds)
    gaps = np.diff(np.array(arr)) * 1e3
    print(f"  first R30A sample {first:.2f} s after launch (target 2 s)")
    print(
        f"  achieved rate {len(arr) / args.seconds:.1f} Hz received; sample stamps span "
        f"{st[-1] - st[0]:.3f} s for {len(st)} samples"
    )
    print(
        "  inter-arrival (ms): "
        + ", ".join(f"p{q} {np.percentile(gaps, q):.3f}" for q in (1, 50, 90, 99, 99.9))
        + f", max {gaps.max():.2f}"
    )
    lag = (np.array(arr) - np.array(arr)[0]) - (np.array(st) - st[0])
    print(f"  stamp-to-arrival drift over the run: {1e3 * (lag[-1] - lag[0]):.2f} ms")

    for model in ("rom", "full"):
        for u in (15.0, 25.0):
            speeds, shares = [], []
            for _ in range(args.repeats):
                _, arr, st = run_node(
                    [
                        "-p",
                        f"aero_model:={model}",
                        "-p",
                        "own_clock:=true",
                        "-p",
                        "time_scale:=0.0",
                        *fast,
                    ],
                    u,
                    args.seconds,
                )
                speeds.append((st[-1] - st[0]) / (arr[-1] - arr[0]))
                shares.append(len(st) / (st[-1] - st[0]) / 1e3)
            print(
                f"== sim time as fast as possible, {model}, U = {u} m/s: speed-up median "
                f"{np.median(speeds):.1f}x real time (min {min(speeds):.1f}, max {max(speeds):.1f}; "
                f"target >= 20x); {np.median(shares):.2f} of the samples received"
            )

    delays = np.array(
        command_latency(
            ["-p", "aero_model:=rom", "-p", "own_clock:=true", "-p", "time_scale:=0.0", *fast], 40
        )
    )
    print(
        f"== sim time as fast as possible, rom: a tunnel command reaches the rig after "
        f"median {np.median(delays):.3f} s, p90 {np.percentile(delays, 90):.3f} s, max "
        f"{delays.max():.3f} s of sim time ({len(delays)} commands)"
    )

    cfg = load_config("experimental_rig")
    for model in ("rom", "full"):
        rig = Rig(cfg, twin_from_dict({**cfg.extra["twin"], "aero_model": model}))
        rig.set_tunnel(TunnelModel(time_constant=0.1, max_rate=20.0))
        for u in (15.0, 25.0):
            rig.set_airspeed(u)
            rig.advance(3.0)
            ts = []
            for _ in range(5):
                t0 = time.perf_counter()
                rig.advance(2.0)
                ts.append(2.0 / (time.perf_counter() - t0))
            print(
                f"== rig alone (no ROS), {model}, U = {u} m/s: median {np.median(ts):.0f}x real time "
                f"(min {min(ts):.0f}, max {max(ts):.0f})"
            )


if __name__ == "__main__":
    main()
