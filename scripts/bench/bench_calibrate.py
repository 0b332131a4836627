"""Benchmark of calibration (issue: the twin against a measured run). Prints medians; not a test.

Measures, on a bag of the main job's size (the r0_flexible profile: 115 steady points, R30A at
1 kHz, state at 50 Hz; recorded here by the twin without ROS, rollwing_ros.shadow_replay.run_twin,
unless ``--bag`` names one, for instance a bag of ``python -m rollwing_ros.experiment``):
  * reading the bag into steady points and events (rollwing_ros.calibration.measurements);
  * the fit alone (rollwing_ros.calibration.fit, five parameters), from the bag's own parameters
    and from a start 20-30 % off them;
  * the whole command, ``python -m rollwing_ros.calibrate BAG --out DIR`` in-process, figure and
    files included (target: under 10 s).

Usage: python scripts/bench/bench_calibrate.py [--bag BAG] [--repeats N]
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from timing import Timer, figure, measure

from rollwing_ros import calibrate
from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.calibration.fit import calibrate as fit
from rollwing_ros.calibration.measurements import read_run
from rollwing_ros.calibration.parameters import DEFAULT_FIT
from rollwing_ros.calibration.stick_model import StickModel, starting_point
from rollwing_ros.rig.twin_config import twin_from_dict
from rollwing_ros.shadow_replay import description_dict, plateau_commands, run_twin
from rollwing_ros.sweep.profile import load_profile

#: Sim time per point of the main job (about 900 s for 115 points).
DWELL = 7.8


def record(directory: Path) -> Path:
    cfg = load_config("experimental_rig")
    twin = twin_from_dict(cfg.extra["twin"])
    prof = load_profile("r0_flexible")
    speeds = [*prof.up, *prof.down]
    cmds = plateau_commands(speeds, DWELL, cfg.eta_te, 0.0)
    until = DWELL * len(speeds) + 2.0
    bag = directory / "main_job_like"
    with Timer() as t:
        run_twin(
            cfg,
            twin,
            cmds,
            until,
            seed=0,
            state_rate=50.0,
            origin=1.8e9,
            bag_dir=bag,
            description=description_dict(cfg, twin, 0, 1.8e9, 50.0, "experimental_rig"),
        )
    print(
        f"recorded {len(speeds)} points, {until:.0f} s of sim time in {t.seconds:.1f} s "
        f"({until / t.seconds:.0f}x real time) -> {bag}"
    )
    return bag


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--bag", type=Path, default=None)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        bag = args.bag or record(Path(tmp))
        read = measure(lambda: read_run(bag), repeats=args.repeats, warmup=0)
        run = read.result
        print(f"{len(run.points)} steady points, {len(run.events)} events")
        print(f"  read bag -> points   {read.summary()}")
        cfg = load_config("experimental_rig")
        with Timer() as t:
            model = StickModel(cfg)
        start = starting_point(model, cfg, twin_from_dict(cfg.extra["twin"]))
        print(f"  stick model build    {t.seconds * 1e3:8.1f} ms")
        f = measure(lambda: fit(model, [run], start, DEFAULT_FIT), repeats=args.repeats, warmup=0)
        print(
            f"  fit ({len(DEFAULT_FIT)} parameters)    {f.summary()}  ({f.result.nfev} evaluations)"
        )
        off = {
            **start,
            "torsional_stiffness": 1.2 * start["torsional_stiffness"],
            "friction.breakaway_moment": 0.7 * start["friction.breakaway_moment"],
            "friction.sliding_moment": 1.3 * start["friction.sliding_moment"],
            "effectiveness.trailing_edge": 0.9,
        }
        g = measure(lambda: fit(model, [run], off, DEFAULT_FIT), repeats=args.repeats, warmup=0)
        back = ", ".join(f"{n} {g.result.values[n] / start[n]:.4f}" for n in g.result.fitted)
        print(f"  fit from 20-30 % off {g.summary()}  ({g.result.nfev} evaluations)")
        print(f"    found / true: {back}; held: {', '.join(g.result.held) or '-'}")
        out = Path(tmp) / "cal"
        whole = measure(
            lambda: calibrate.main([str(bag), "--out", str(out), "--quiet"]),
            repeats=args.repeats,
            warmup=0,
        )
        print(f"  calibrate command    {whole.summary()}")
        figure(
            f"calibration of a {len(run.points)}-point bag: median {whole.median:.2f} s "
            f"(target < 10 s; fit alone {f.median:.2f} s, reading {read.median:.2f} s)"
        )


if __name__ == "__main__":
    main()
