"""Benchmark of the live shadow (prints figures; not a test).

1. **The alarm's design against simulation.** Page's two-sided CUSUM (k 0.5) on N(0, 1) blocks:
   the simulated mean run length of one side at small decision intervals h beside Siegmund's
   approximation, which gives the designed false-alarm rate at the shadow's h = 12
   (rollwing_ros.shadow_live.cusum; the run length at h = 12, ~1e6 blocks, is too long to simulate).
2. **False alarms on the nominal twin.** ``--runs`` main-job-like runs of the nominal twin
   (rollwing_ros.shadow_replay.run_twin, the profile's speeds, ``--dwell`` s each, R30A at 1 kHz,
   state at 100 Hz), each with its own noise seed, each shadowed by the live shadow's core
   (rollwing_ros.shadow_live.core.ShadowCore: what the node runs, fed in 0.1 s chunks in stamp
   order) with the nominal twin: alarms, hours of sim time, the largest CUSUM statistic and the
   spread of the normalised residual; two processes.
3. **Detection.** The fault bags of bags/faults through the same core: the cause named, the
   alarm time against the change (the nominal twin's first roll for the parameters the rig had
   from the start, read from bags/reference/ref_r0_flexible; the fault's time for the others).
4. **Live, over ROS.** The main job (``python -m rollwing_ros.experiment``, recorded here),
   replayed into /rig at 20 times real time (sim time per wall time) and shadowed by
   ``rollwing-shadow --live --measured rig`` (no alarm over the whole run), then at 50 times with
   its R30A blocks (1 kHz) for the latency: from the DDS source time of the message that brought
   a block's last sample to the publication of its residual, as the node counts it (its
   /diagnostics), p50 and p99, against the 20 ms target, with the spring-locked twin beside
   (the default) and without it (--no-rigid-check, half the work); and the twin itself live in
   real time (the sim node under /rig, time_scale 1) for the same latency in real time.

Usage: python scripts/bench/bench_shadow_live.py [--runs N] [--dwell S] [--every K] [--no-live]
       [--only-live]
"""

from __future__ import annotations

import argparse
import math
import multiprocessing
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests"))


def one_null_run(job: tuple[int, float, int]) -> dict[str, Any]:
    """One nominal run with noise seed ``seed``, shadowed by the nominal twin's core."""
    seed, dwell, every = job
    from rollwing_ros.shadow_replay import plateau_commands, run_twin
    from rollwing_ros.shadow_replay.params import setup
    from rollwing_ros.sweep.profile import load_profile

    prof = load_profile("r0_flexible")
    speeds = [u for _, u in prof.points()][::every]
    ts = setup(None, {"r30a.sample_rate": 1000.0})
    commands = plateau_commands(speeds, dwell, prof.eta_te, prof.eta_le)
    until = len(speeds) * dwell + 30.0
    rec = run_twin(ts.cfg, ts.twin, commands, until, seed, 100.0, 0.0)
    from rollwing_ros.shadow_live.offline import feed_streams, nominal_core

    core = nominal_core(1000.0)
    t0 = time.perf_counter()
    blocks = feed_streams(core, rec.streams)
    wall = time.perf_counter() - t0
    z = np.array([b.z for b in blocks])
    return {
        "seed": seed,
        "sim": until,
        "alarm": core.verdict.level > 0,
        "cause": core.verdict.cause,
        "max_cusum": core.max_cusum,
        "z_std": float(np.std(z)),
        "z_max": float(np.max(np.abs(z))),
        "ratio": until / wall,
    }


def section_design() -> None:
    from rollwing_ros.shadow_live import cusum

    print("1. The CUSUM on N(0, 1) blocks (k = 0.5): mean run length of one side")
    print("   h    simulated   Siegmund   ratio")
    rng = np.random.default_rng(5)
    for h in (2.0, 3.0, 4.0, 5.0):
        streams = 2000
        s = np.zeros(streams)
        n = np.zeros(streams, dtype=np.int64)
        alive = np.ones(streams, dtype=bool)
        steps = 0
        while alive.any() and steps < 200000:
            z = rng.standard_normal(streams)
            s = np.where(alive, np.maximum(0.0, s + z - 0.5), s)
            n += alive
            alive &= s <= h
            steps += 1
        sim, th = float(np.mean(n)), cusum.arl_one_sided(0.5, h)
        print(f"   {h:<4g} {sim:10.1f} {th:10.1f}   {sim / th:.3f}")
    block = 0.25
    print(
        f"   at the shadow's h = {cusum.THRESHOLD:g}: ARL0 two-sided "
        f"{cusum.arl_two_sided(cusum.REFERENCE, cusum.THRESHOLD):.3g} blocks of {block} s -> "
        f"designed false-alarm rate {cusum.false_alarm_rate(block):.4f} per hour; "
        f"a 5-scale departure is found in {cusum.detection_blocks(5.0):.1f} blocks "
        f"({block * cusum.detection_blocks(5.0):.2f} s of sim time)"
    )


def section_null(runs: int, dwell: float, every: int) -> None:
    from rollwing_ros.shadow_live import cusum

    print(
        f"\n2. False alarms: {runs} nominal runs (r0_flexible speeds, {dwell:g} s each, R30A 1 kHz)"
    )
    t0 = time.perf_counter()
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(2) as pool:
        res = pool.map(one_null_run, [(s, dwell, every) for s in range(1, runs + 1)])
    hours = sum(r["sim"] for r in res) / 3600.0
    alarms = sum(r["alarm"] for r in res)
    upper = -math.log(0.05) / hours  # 95 % upper bound on a Poisson rate with 0 events
    print(f"   {hours:.2f} h of sim time in {time.perf_counter() - t0:.0f} s; alarms {alarms}")
    print(
        f"   measured rate {alarms / hours:.3f} per hour"
        + (f" (0 alarms: below {upper:.2f} per hour at 95 %)" if alarms == 0 else "")
        + f"; designed {cusum.false_alarm_rate(0.25):.4f} per hour"
    )
    print(
        f"   largest CUSUM statistic: median {statistics.median(r['max_cusum'] for r in res):.2f}, "
        f"max {max(r['max_cusum'] for r in res):.2f} (threshold {cusum.THRESHOLD:g})"
    )
    print(
        f"   normalised residual: std median {statistics.median(r['z_std'] for r in res):.3f}, "
        f"|z| max {max(r['z_max'] for r in res):.2f} (N(0, 1) under the calibration's scale)"
    )
    print(f"   core sim-to-wall ratio: median {statistics.median(r['ratio'] for r in res):.0f}x")


def section_detection() -> None:
    from rollwing_ros.bag.columns import read_recording
    from rollwing_ros.shadow_live.core import BLOCK
    from rollwing_ros.shadow_live.offline import CHUNK, TOPICS, feed_streams, nominal_core

    print(f"\n3. Detection on bags/faults (R30A 100 Hz), the core in {CHUNK:g} s chunks")
    print("   bag            change at   alarm at   delay    cause named at   delay   cause")
    for name, change in (
        ("breakaway130", None),
        ("te080", None),
        ("lock150", 150.0),
        ("stuck250", 250.0),
    ):
        rec = read_recording(ROOT / "bags" / "faults" / name)
        streams = {t: rec.stream(t) for t in TOPICS}
        core = nominal_core(100.0)
        blocks = feed_streams(core, streams, (change or 0.0) + 300.0)
        # a parameter the rig had from the start shows when the nominal twin first rolls
        rolls = next(b for b in blocks if b.regime == 1).time - BLOCK
        at = change if change is not None else rolls
        v = core.verdict
        named = next((b.time for b in blocks if b.verdict.cause == v.cause), math.nan)
        print(
            f"   {name:<14} {at:8.2f} s {v.alarm_time:8.2f} s {v.alarm_time - at:6.2f} s   "
            f"{named:8.2f} s {named - at:7.2f} s   {v.cause} "
            f"({'ERROR' if v.level == 2 else v.level})"
        )


def live(bag: Path, speedup: float, tmp: Path, extra: tuple[str, ...] = ()) -> dict[str, Any]:
    """The live test's run (tests/shadow_live/test_live_shadow.py): replay and shadow."""
    sys.path.insert(0, str(ROOT / "tests" / "shadow_live"))
    from test_live_shadow import shadow_run  # type: ignore[import-not-found]

    return shadow_run(bag, speedup, tmp, 1000.0, extra)  # type: ignore[no-any-return]


def real_time(tmp: Path, seconds: float) -> dict[str, str]:
    """The sim node under /rig in real time beside the shadow: the shadow's /diagnostics."""
    from diagnostic_msgs.msg import DiagnosticArray

    from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
    from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec

    domain = fresh_domain_id()
    sim = NodeProcess(
        NodeSpec("rollwing_ros.sim_node", namespace="rig"),
        domain_id=domain,
        log_path=str(tmp / "rt_sim.log"),
    )
    shadow = NodeProcess(
        NodeSpec("rollwing_ros.shadow", arguments=("--live", "--measured", "rig", "--r30a-rate",
                                                   "1000")),
        domain_id=domain, log_path=str(tmp / "rt_shadow.log"),
    )  # fmt: skip
    with Graph(domain) as g:
        diags = g.collect(DiagnosticArray, "/diagnostics", 10)
        sim.start()
        shadow.start()
        try:
            g.spin_for(seconds)
            shadow.interrupt()
            sim.interrupt()
            g.spin_until(lambda: not (shadow.alive() or sim.alive()), 10.0)
        finally:
            shadow.stop(interrupted=True)
            sim.stop(interrupted=True)
    st = [s for d in diags for s in d.status if s.name == "shadow: /rig"]
    return {kv.key: kv.value for kv in st[-1].values} if st else {}


def section_live(tmp: Path) -> None:
    import subprocess

    print("\n4. Live over ROS")
    bag_dir = tmp / "bags"
    cmd = [
        sys.executable,
        "-m",
        "rollwing_ros.experiment",
        "--bags",
        str(bag_dir),
        "--name",
        "main",
    ]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, cwd=ROOT)
    bag = bag_dir / "main"
    print(f"   the main job recorded in {time.perf_counter() - t0:.1f} s")
    for speedup, extra in ((20.0, ()), (50.0, ()), (50.0, ("--no-rigid-check",))):
        got = live(bag, speedup, tmp, extra)
        v = got["values"]
        levels = [x.level for x in got["verdicts"]]
        print(
            f"   main job at {speedup:g}x{' ' + ' '.join(extra) if extra else ''}: "
            f"{v.get('samples')} samples in {v.get('blocks')} blocks, "
            f"alarms {sum(1 for x in levels if x > 0)} (verdict "
            f"{max(levels) if levels else 'none'}), latency p50 {v.get('latency_p50_ms')} ms, "
            f"p99 {v.get('latency_p99_ms')} ms, max {v.get('latency_max_ms')} ms"
        )
    v = real_time(tmp, 30.0)
    print(
        f"   the twin live in real time (sim node under /rig, R30A 1 kHz per sample), 30 s: "
        f"{v.get('samples')} samples, latency p50 {v.get('latency_p50_ms')} ms, p99 "
        f"{v.get('latency_p99_ms')} ms, max {v.get('latency_max_ms')} ms; verdict cause "
        f"'{v.get('cause')}'"
    )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--dwell", type=float, default=8.0)
    ap.add_argument("--every", type=int, default=1, help="every k-th speed (a quick run)")
    ap.add_argument("--no-live", action="store_true", help="leave out section 4 (ROS)")
    ap.add_argument("--only-live", action="store_true", help="section 4 only")
    args = ap.parse_args()
    if not args.only_live:
        section_design()
        section_null(args.runs, args.dwell, args.every)
        section_detection()
    if not args.no_live:
        with tempfile.TemporaryDirectory() as tmp:
            section_live(Path(tmp))
    return 0


if __name__ == "__main__":
    sys.exit(main())
