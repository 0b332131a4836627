"""Benchmark of calibration's uncertainty (issue 23, item 2: "uncertainty that holds"): the
coverage of the posterior's 95 % intervals over twin runs of known, random parameters. Prints
figures; not a test.

Each case (rollwing_ros.shadow_replay.coverage): the twin records one sweep (up 4-30 m/s, down
29-3 m/s in 2 m/s steps; the ROM, the R30A at 200 Hz with its noise, a quick tunnel) under
parameters drawn about the experimental rig's nominal values (stiffness x U(0.8, 1.2),
breakaway x U(0.8, 1.3), sliding x U(0.6, 1.0), trailing-edge factor U(0.7, 1.0), leading-edge
factor U(0.6, 1.0), r = +1 or -1); calibrate_with_posterior fits FORMS["breakaway_sliding"]
from the nominal values; each fitted parameter's truth is inside or outside its 95 % interval,
or the parameter was held. The cases run over a process pool (--workers, default 2: the
machine's cores). Target: 90-99 % overall coverage; the whole study under 10 minutes.

``--rate-weight REL,ABS`` replaces measurements.py's roll-rate weights (1 % of the rate or
0.02 rad/s, whichever is larger) by max(REL |p|, ABS) rad/s in the study: a probe of what the
stated weights do to the intervals, not calibrate's behaviour.

Usage: python scripts/bench/bench_coverage.py [--runs N] [--seed S] [--workers W] [--steps N]
       [--rate-weight REL,ABS] [--json FILE]
"""

from __future__ import annotations

import os

# One BLAS / numba thread per process: the pool's workers are the parallelism.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402 (after the thread variables, before numpy)
import dataclasses  # noqa: E402
import json  # noqa: E402
import logging  # noqa: E402
import shlex  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

from timing import figure  # noqa: E402

from rollwing_ros.shadow_replay import coverage  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
TARGET = (0.90, 0.99)
WALL_TARGET = 600.0


def weight(text: str) -> tuple[float, float]:
    try:
        rel, floor = (float(x) for x in text.split(","))
    except ValueError as err:
        raise argparse.ArgumentTypeError(f"expected REL,ABS (got {text!r})") from err
    if not (rel >= 0.0 and floor > 0.0):
        raise argparse.ArgumentTypeError(f"REL >= 0 and ABS > 0 (got {text!r})")
    return rel, floor


def code_state() -> str:
    """HEAD and the calibration files changed since (the study measures the tree as it is)."""
    try:
        head = subprocess.run(
            ["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        changed = subprocess.run(
            ["git", "-C", str(REPO), "status", "--porcelain", "--", "rollwing_ros/calibration"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.split("\n")
    except (OSError, subprocess.CalledProcessError):
        return "code: not a git checkout"
    files = [line[3:] for line in changed if line.strip()]
    return f"code: HEAD {head}" + (f", changed since: {', '.join(files)}" if files else "")


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--runs", type=int, default=40, help="cases (twin runs), at least 1")
    ap.add_argument("--seed", type=int, default=2026, help="seed of the draws")
    ap.add_argument("--workers", type=int, default=2, help="processes (1: in this one)")
    ap.add_argument("--steps", type=int, default=600, help="MCMC steps per walker")
    ap.add_argument("--rate-weight", type=weight, default=None, metavar="REL,ABS")
    ap.add_argument("--json", type=Path, default=None, help="also write every case's result here")
    args = ap.parse_args()
    if args.runs < 1:
        ap.error("--runs must be at least 1")
    # emcee warns of every chain shorter than 50 autocorrelation times; the report gives them
    logging.getLogger("emcee").setLevel(logging.ERROR)
    print("$ .venv/bin/python " + shlex.join(["scripts/bench/bench_coverage.py", *sys.argv[1:]]))
    print(code_state())
    load0 = os.getloadavg()
    print(
        f"machine: {os.cpu_count()} cores; load average at the start {load0[0]:.2f} "
        f"(1 min), {load0[1]:.2f} (5 min)"
    )
    done = [0]

    def progress(r: coverage.CaseResult) -> None:
        done[0] += 1
        flags = "".join(j.status[0] for j in r.judged)
        print(
            f"  [{done[0]}/{args.runs}] case {r.case.index} {flags} {r.seconds:.1f} s {r.error}",
            file=sys.stderr,
            flush=True,
        )

    study = coverage.run_study(
        args.runs,
        seed=args.seed,
        workers=args.workers,
        steps=args.steps,
        progress=progress,
        rate_weight=args.rate_weight,
    )
    if args.json is not None:
        args.json.write_text(json.dumps(dataclasses.asdict(study), indent=1, default=str))
    print()
    for line in coverage.report(study):
        print(line)
    load1 = os.getloadavg()
    print(f"load average at the end {load1[0]:.2f} (1 min), {load1[1]:.2f} (5 min)")
    _, total = coverage.summarise(study.results)
    lo, hi = total.range95
    verdict = "inside" if TARGET[0] <= total.coverage <= TARGET[1] else "OUTSIDE"
    print()
    figure(
        f"coverage of 95 % intervals: {100 * total.coverage:.1f} % overall ({total.inside} of "
        f"{total.judged}; CP 95 % range {100 * lo:.1f}-{100 * hi:.1f} %), {verdict} the target "
        f"{100 * TARGET[0]:.0f}-{100 * TARGET[1]:.0f} %"
    )
    figure(
        f"wall time {study.wall_seconds:.1f} s for {args.runs} runs on {study.workers} "
        f"worker(s) (target < {WALL_TARGET:.0f} s)"
    )


if __name__ == "__main__":
    main()
