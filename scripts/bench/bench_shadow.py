"""Benchmark of shadow replay (prints figures; not a test).

Measures, without ROS (rollwing_ros.shadow_replay):
  * recording a synthetic main-job-like run with ``run_twin`` + ``plateau_commands``: the speeds
    of a shipped profile (default r0_flexible: 57 up + 58 down, 0.5 m/s steps), ``--dwell`` s of
    sim time at each (default 8 s: about 920 s in all, as the main job's 115 points), R30A at
    1 kHz, state at 100 Hz (the sim node's default), ROM aerodynamics (the rig configuration's
    default); the sim-to-wall ratio of the twin loop and of the whole recording (bag included);
  * the rig alone on the same schedule (``LockStep`` with no state samples), for the share of
    the physics;
  * shadowing that bag with ``python -m rollwing_ros.shadow`` (its ``main``): the sim-to-wall
    ratio end to end (read, twin, residuals, bag, figure, JSON), median of ``--repeats`` runs
    (target >= 30x real time), with the phases of the last run; and with ``--no-bag``;
  * the residuals of that same-parameters shadow: time-history RMS of the roll rate against the
    noise level, the steady-point residuals, the speeds side by side.

Usage: python scripts/bench/bench_shadow.py [--profile NAME] [--dwell S] [--repeats N]
       [--every K] [--keep DIR]
(``--every 4`` takes every 4th speed of the profile, for a quick smoke run.)
"""

from __future__ import annotations

import argparse
import json
import shutil
import tempfile
from pathlib import Path

from timing import Stats, Timer, figure

from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.rig.twin_config import twin_from_dict
from rollwing_ros.shadow import main as shadow_main
from rollwing_ros.shadow_replay import LockStep, description_dict, plateau_commands, run_twin
from rollwing_ros.sweep.profile import load_profile


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--profile", default="r0_flexible")
    ap.add_argument("--dwell", type=float, default=8.0, help="sim s at each speed")
    ap.add_argument("--repeats", type=int, default=3, help="shadow runs (median)")
    ap.add_argument("--every", type=int, default=1, help="take every k-th speed")
    ap.add_argument("--keep", type=Path, default=None, help="keep the bags in this directory")
    args = ap.parse_args()

    prof = load_profile(args.profile)
    speeds = [u for _, u in prof.points()][:: args.every]
    cfg = load_config("experimental_rig").with_(
        eta_te=prof.eta_te, gearing_ratio=prof.gearing_ratio, spring_locked=prof.spring_locked
    )
    twin = twin_from_dict(cfg.extra.get("twin"))
    commands = plateau_commands(speeds, args.dwell, prof.eta_te, prof.eta_le)
    until = len(speeds) * args.dwell + 2.0
    work = Path(tempfile.mkdtemp(prefix="bench_shadow_")) if args.keep is None else args.keep
    work.mkdir(parents=True, exist_ok=True)
    bag = work / "synthetic"
    shutil.rmtree(bag, ignore_errors=True)
    desc = description_dict(cfg, twin, seed=7, origin=0.0, state_rate=100.0)

    figure(
        f"synthetic run: profile {prof.name}, {len(speeds)} speeds x {args.dwell:g} s = "
        f"{until:.0f} s of sim time, R30A at {twin.r30a.sample_rate:g} Hz, state at 100 Hz, "
        f"{twin.aero_model} model"
    )
    with Timer() as t_rec:
        rec = run_twin(cfg, twin, commands, until, 7, 100.0, 0.0, bag, desc)
    r30a = len(rec.stream("/r30a"))
    print(f"  {r30a} R30A samples, {len(rec.stream('/tunnel/state'))} tunnel states")
    figure(
        f"recording: twin loop {rec.ratio:.1f}x real time ({rec.wall_seconds:.1f} s); whole "
        f"recording with the bag {until / t_rec.seconds:.1f}x ({t_rec.seconds:.1f} s)"
    )
    alone = LockStep(cfg, twin, seed=7)
    physics = alone.run(commands, [], until)
    figure(
        f"rig and interlock alone on that schedule (no state samples): {physics.ratio:.1f}x "
        f"real time ({physics.wall_seconds:.1f} s)"
    )

    ratios, walls = [], []
    result = {}
    for i in range(args.repeats):
        out = work / f"shadow_{i}"
        shutil.rmtree(out, ignore_errors=True)
        with Timer() as t:
            code = shadow_main([str(bag), "--out", str(out), "--quiet"])
        result = json.loads((out / "shadow.json").read_text())
        walls.append(t.seconds)
        ratios.append(result["timing"]["recorded_sim_seconds"] / t.seconds)
        if code not in (0, 1):
            raise SystemExit(f"shadow failed with exit code {code}")
    figure(
        f"shadow replay end to end: {Stats(ratios).spread('x real time', '.1f')} "
        f"(target >= 30x); wall {Stats(walls).spread(' s', '.1f', n=False)}"
    )
    lean = []
    for i in range(args.repeats):
        out = work / f"lean_{i}"
        shutil.rmtree(out, ignore_errors=True)
        with Timer() as t:
            shadow_main([str(bag), "--out", str(out), "--quiet", "--no-bag"])
        lean.append(result["timing"]["recorded_sim_seconds"] / t.seconds)
    figure(
        f"shadow replay without its own bag (--no-bag): {Stats(lean).spread('x real time', '.1f')}"
    )
    tm = result["timing"]
    print(
        "  phases of the last run (s): "
        + ", ".join(
            f"{k.removesuffix('_wall_seconds')} {tm[k]:.2f}"
            for k in tm
            if k.endswith("_wall_seconds") and tm[k] is not None
        )
    )
    th, sp, noise = result["time_history"], result["steady_points"], result["noise"]
    figure(
        f"same parameters and seed: roll-rate residual RMS {th['roll_rate']['rms']:.5f} rad/s "
        f"= {th['roll_rate']['rms_over_noise']:.2f} x the noise level "
        f"{noise['roll_rate_std']:.5f} rad/s; airspeed residual RMS "
        f"{th['airspeed']['rms']:.2e} m/s"
    )
    figure(
        f"steady points: {sp['paired']}/{sp['bag']} paired, max |dp| "
        f"{sp['max_abs_residual']:.5f} rad/s ({sp['max_abs_residual_sigmas']:.2f} noise levels), "
        f"RMS {sp['rms_residual']:.5f} rad/s; lock-step: setpoint changes at most "
        f"{result['lock_step']['max_offset_s']} s apart; departs: {result['verdict']['departs']}"
    )
    tr = result["true_roll_rate"]
    figure(
        f"true roll rate (/wing/state) at the steady points: max |dp| "
        f"{tr['max_abs_residual']:.5f} rad/s, agrees: {tr['agrees']}"
    )
    spd = result["speeds"]
    print("  speed (m/s)              bag       shadow")
    for key in spd["bag"]:
        print(f"  {key:24s} {spd['bag'][key]!s:>9} {spd['shadow'][key]!s:>12}")
    if args.keep is None:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
