"""Benchmark of recording (prints figures; not a test).

  * end to end over ROS 2: the twin as fast as it can, with reliable sensor streams paced to
    max_reliable_rate (15,000 to 50,000 R30A messages per wall second, one run each), into the
    recorder; messages/s recorded and how many were lost (gaps in the sample stamps). The largest
    budget with none lost is the recorder's lossless throughput on this machine;
  * the writer alone, in the same run: the same R30A messages written by our BagWriter (raw CDR
    bytes) and through mcap_ros2's Writer (which serialises each message), as a ratio.

Nodes are started with rollwing_ros.ros.launch (NodeProcess, the experiment's NodeSpecs), steered with
rollwing_ros.ros.graph (Graph); timing with scripts/bench/timing.py.

Usage: python scripts/bench/bench_recorder.py [--seconds S] [--budgets B ...] [--messages N]
       [--repeats N]
"""

from __future__ import annotations

import argparse
import itertools
import tempfile
from pathlib import Path

import numpy as np
from rclpy.serialization import serialize_message
from rollwing_msgs.msg import R30AChannel, TunnelCommand
from timing import figure, measure

from rollwing_ros.bag.reader import read_bag
from rollwing_ros.bag.writer import BagWriter
from rollwing_ros.interfaces.definitions import full_definition
from rollwing_ros.interfaces.qos import profile_dict
from rollwing_ros.ros.experiment import recorder, twin
from rollwing_ros.ros.graph import Graph, fresh_domain_id
from rollwing_ros.ros.launch import NodeProcess

BUDGETS = (15000.0, 25000.0, 35000.0, 50000.0)  # max_reliable_rate, R30A messages per wall second


def end_to_end(seconds: float, tmp: Path, budget: float) -> None:
    domain = fresh_domain_id()
    bag = tmp / f"e2e_{budget:.0f}"
    sim = NodeProcess(
        twin({"max_reliable_rate": float(budget), "safety.command_timeout": 0.0}), domain_id=domain
    ).start()
    rec = NodeProcess(recorder(bag), domain_id=domain).start()
    try:
        with Graph(domain) as g:
            g.spin_until(lambda: g.node.count_subscribers("/r30a") >= 1, 20.0)
            g.send("/tunnel/command", TunnelCommand(airspeed_setpoint=15.0))
            # As fast as it can, now that the recorder listens.
            refused = g.set_parameters("rollwing_sim", {"time_scale": 0.0})
            if refused:
                raise SystemExit(f"the sim node refused time_scale: {'; '.join(refused)}")
            g.spin_for(seconds)
        sim.stop()
    finally:
        sim.stop()
        rec.stop()
    data = read_bag(bag, ["/r30a"])
    st = np.array(
        [m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for _, m in data.topic("/r30a")]
    )
    logt = np.array([t for t, _ in data.topic("/r30a")]) * 1e-9
    gaps = int(np.sum(np.round(np.diff(st) * 1e3).astype(int) - 1))
    total = sum(len(v) for v in read_bag(bag).messages.values())
    wall = logt[-1] - logt[0]
    figure(
        f"end to end, budget {budget:.0f}/s: {len(st)} R30A samples ({total} messages on all topics) in {wall:.2f} s of wall time: "
        f"{len(st) / wall:.0f} R30A/s, {total / wall:.0f} messages/s; lost (stamp gaps): {gaps}"
    )


def writers(n: int, tmp: Path, repeats: int) -> None:
    msgs = []
    for i in range(n):
        m = R30AChannel()
        m.header.stamp.sec, m.header.stamp.nanosec = i // 1000, (i % 1000) * 1_000_000
        m.header.frame_id = "r30a"
        m.output_voltage, m.excitation_voltage, m.adc_code = 0.1 * np.sin(i * 1e-3), 3.0, i % 30000
        m.angle, m.roll_rate, m.status = i * 1e-3, 6.4, 1
        msgs.append(m)
    raw = [serialize_message(m) for m in msgs]
    runs = itertools.count()

    def write_ours() -> None:
        with BagWriter(tmp / f"ours{next(runs)}") as w:
            info = w.add_topic(
                "/r30a", "rollwing_msgs/msg/R30AChannel", [profile_dict("best_effort", "volatile")]
            )
            for i, data in enumerate(raw):
                w.write(info, data, i * 1_000_000, i * 1_000_000)

    ours = measure(write_ours, repeats).median

    from mcap_ros2.writer import Writer as Ros2Writer

    dicts = [
        {
            "header": {
                "stamp": {"sec": m.header.stamp.sec, "nanosec": m.header.stamp.nanosec},
                "frame_id": "r30a",
            },
            "output_voltage": m.output_voltage,
            "excitation_voltage": m.excitation_voltage,
            "adc_code": m.adc_code,
            "angle": m.angle,
            "roll_rate": m.roll_rate,
            "status": m.status,
        }
        for m in msgs
    ]

    def write_theirs() -> None:
        with open(tmp / f"theirs{next(runs)}.mcap", "wb") as f:
            w2 = Ros2Writer(f)
            schema = w2.register_msgdef(
                "rollwing_msgs/msg/R30AChannel", full_definition("rollwing_msgs/msg/R30AChannel")
            )
            for i, d in enumerate(dicts):
                w2.write_message(
                    "/r30a", schema, d, log_time=i * 1_000_000, publish_time=i * 1_000_000
                )
            w2.finish()

    theirs = measure(write_theirs, repeats).median
    figure(
        f"writers, {n} R30A messages: BagWriter (raw CDR) median {ours:.3f} s = {n / ours:.0f} msg/s; "
        f"mcap_ros2 Writer (serialising) median {theirs:.3f} s = {n / theirs:.0f} msg/s; ratio {theirs / ours:.1f}x"
    )


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--seconds", type=float, default=8.0, help="wall seconds of each run")
    ap.add_argument(
        "--budgets",
        type=float,
        nargs="+",
        default=list(BUDGETS),
        help="max_reliable_rate of each end-to-end run, R30A messages per wall second",
    )
    ap.add_argument("--messages", type=int, default=100_000, help="messages for the writers")
    ap.add_argument("--repeats", type=int, default=3, help="timed runs of each writer")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        for budget in args.budgets:
            end_to_end(args.seconds, Path(d), budget)
        writers(args.messages, Path(d), args.repeats)


if __name__ == "__main__":
    main()
