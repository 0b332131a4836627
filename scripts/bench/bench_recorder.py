"""Benchmark of recording (prints figures; not a test).

  * end to end over ROS 2: the twin as fast as it can into the recorder, held to the recorder's
    pace by its credit (rollwing_ros.ros.plumbing.flow, no tuned rate), with the R30A channel per sample
    (/r30a) and as blocks (/r30a/block); R30A samples and messages per second recorded, the sim
    time per wall time, how long the twin waited for the recorder, and how many samples were lost
    (gaps in the sample stamps: none, by design);
  * optionally (--caps) the old way for comparison: per-sample /r30a paced to max_reliable_rate
    without credit (the recorder's --no-flow-control), where a cap too high for the machine loses;
  * the writer alone, in the same run: the same R30A messages written by our BagWriter (raw CDR
    bytes) and through mcap_ros2's Writer (which serialises each message), as a ratio.

Nodes are started with rollwing_ros.ros.plumbing.launch (NodeProcess, the experiment's NodeSpecs), steered with
rollwing_ros.ros.plumbing.graph (Graph); timing with scripts/bench/timing.py.

Usage: python scripts/bench/bench_recorder.py [--seconds S] [--caps B ...] [--messages N]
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

from rollwing_ros.bag.r30a import r30a_roll_rates
from rollwing_ros.bag.reader import read_bag
from rollwing_ros.bag.writer import BagWriter
from rollwing_ros.interfaces.definitions import full_definition
from rollwing_ros.interfaces.qos import profile_dict
from rollwing_ros.ros.jobs.experiment import recorder, twin
from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec


def end_to_end(seconds: float, tmp: Path, stream: str, cap: float = 0.0) -> None:
    """The twin (R30A ``stream``) into the recorder for ``seconds`` of wall time; with ``cap`` > 0,
    per-sample R30A paced to max_reliable_rate and no credit from the recorder."""
    domain = fresh_domain_id()
    bag = tmp / f"e2e_{stream}_{cap:.0f}"
    params = {"r30a_stream": stream, "safety.command_timeout": 0.0, "max_reliable_rate": cap}
    sim = NodeProcess(twin(params), domain_id=domain).start()
    spec = recorder(bag)
    if cap > 0.0:
        spec = NodeSpec(spec.module, arguments=(*spec.arguments, "--no-flow-control"))
    rec = NodeProcess(spec, domain_id=domain).start()
    diags: list = []
    try:
        with Graph(domain) as g:
            from diagnostic_msgs.msg import DiagnosticArray

            g.node.create_subscription(
                DiagnosticArray,
                "/diagnostics",
                lambda m: diags.extend(
                    {kv.key: kv.value for kv in st.values}
                    for st in m.status
                    if st.name.startswith("rollwing_sim")
                ),
                10,
            )
            topic = "/r30a" if stream == "samples" else "/r30a/block"
            g.spin_until(lambda: g.node.count_subscribers(topic) >= 1, 20.0)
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
    data = read_bag(bag, ["/r30a", "/r30a/block"])
    st, _ = r30a_roll_rates(data)
    logs = [t for t, _ in data.topic(topic)]
    gaps = int(np.sum(np.round(np.diff(st) * 1e3).astype(int) - 1))
    total = sum(len(v) for v in read_bag(bag).messages.values())
    wall = (logs[-1] - logs[0]) * 1e-9
    waited = float(diags[-1].get("flow_wait_s", "nan")) if diags else float("nan")
    how = f"paced to {cap:.0f}/s, no credit" if cap > 0.0 else "credit"
    figure(
        f"end to end, {stream}, {how}: {len(st)} R30A samples ({len(logs)} {topic} messages, "
        f"{total} on all topics) in {wall:.2f} s of wall time: {len(st) / wall:.0f} samples/s = "
        f"{(st[-1] - st[0]) / wall:.1f}x real time, {total / wall:.0f} messages/s; the twin waited "
        f"{waited:.2f} s for the recorder; lost (stamp gaps): {gaps}"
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

    def write_ours(log_spacing_ns: int = 1_000_000) -> None:
        with BagWriter(tmp / f"ours{next(runs)}") as w:
            info = w.add_topic(
                "/r30a", "rollwing_msgs/msg/R30AChannel", [profile_dict("best_effort", "volatile")]
            )
            for i, data in enumerate(raw):
                w.write(info, data, i * log_spacing_ns, i * 1_000_000)

    # log times a millisecond apart (a recorder taking the 1 kHz stream in real time): BagWriter
    # closes a chunk and rewrites metadata.yaml every 0.5 s of log time (max_chunk_duration:
    # crash safety), which this run compresses into the writer's own time; 10 us apart (as fast
    # as possible: about the main job's message rate), the closes are as few as in a recording
    ours = measure(write_ours, repeats).median
    dense = measure(lambda: write_ours(10_000), repeats).median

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
        f"writers, {n} R30A messages: BagWriter (raw CDR) median {ours:.3f} s = {n / ours:.0f} msg/s "
        f"with log times 1 ms apart, {dense:.3f} s = {n / dense:.0f} msg/s 10 us apart; "
        f"mcap_ros2 Writer (serialising) median {theirs:.3f} s = {n / theirs:.0f} msg/s; ratio "
        f"{theirs / ours:.1f}x (1 ms), {theirs / dense:.1f}x (10 us)"
    )


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--seconds", type=float, default=8.0, help="wall seconds of each run")
    ap.add_argument(
        "--caps",
        type=float,
        nargs="*",
        default=[],
        help="also run per-sample R30A paced to these max_reliable_rate values without credit "
        "(the old way), R30A messages per wall second",
    )
    ap.add_argument("--messages", type=int, default=100_000, help="messages for the writers")
    ap.add_argument("--repeats", type=int, default=3, help="timed runs of each writer")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        for stream in ("samples", "blocks"):
            end_to_end(args.seconds, Path(d), stream)
        for cap in args.caps:
            end_to_end(args.seconds, Path(d), "samples", cap)
        writers(args.messages, Path(d), args.repeats)


if __name__ == "__main__":
    main()
