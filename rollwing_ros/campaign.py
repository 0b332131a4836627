"""A test matrix as one campaign: several tunnel tests over ROS 2, in parallel, one summary.

``python -m rollwing_ros.campaign [--matrix paper | FILE] [--workers N] [--scheduler ADDRESS]
[--out DIR] [--domains A-B]``

Runs every tunnel test of the matrix (default: the paper's six, r = -1, 0, 1 with the flexible
and the rigid spring, Figs. 10-15) as its own experiment (python -m rollwing_ros.experiment) on
its own ROS domain (of --domains A-B, default ROLLWING_DOMAINS or 1-100), up to --workers at a
time (default: what the cores allow), or as tasks on a Dask distributed cluster with --scheduler
(each task starts its run's ROS graph on its worker).
One progress line follows the whole campaign. Writes in --out (default bags/campaign_<name>_
<date-time>): each run's bag and log, campaign.json, campaign.md (start, stop, friction-band and
reversal speeds per run beside the paper's) and fig16_flexible / fig17_rigid (.png, .svg: the
twin's points over the model's curves, as the paper's Figs. 16 and 17). A failed run is reported
with its cause and does not stop the others. Exit codes: 0 every run complete; 1 a run failed or
was incomplete; 2 bad input (a matrix that cannot be run, no scheduler).
"""

from __future__ import annotations

import argparse
import sys
import time
from datetime import datetime
from pathlib import Path

from rollwing_ros.matrix import pool
from rollwing_ros.matrix.progress import CampaignProgress
from rollwing_ros.matrix.spec import MatrixError, load_matrix
from rollwing_ros.matrix.summary import write
from rollwing_ros.ros.plumbing.domains import domain_range


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m rollwing_ros.campaign",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--matrix", default="paper", help="'paper' (default) or a matrix YAML file")
    cores = f"default {pool.default_workers()}: a run keeps about two cores busy"
    ap.add_argument("--workers", type=int, help=f"runs at a time on this machine ({cores})")
    ap.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run on the Dask distributed cluster at ADDRESS (e.g. tcp://host:8786) instead",
    )
    ap.add_argument("--out", type=Path, default=None, help="output folder")
    ap.add_argument(
        "--timeout", type=float, default=600.0, help="seconds each run may take (default 600)"
    )
    ap.add_argument("--domains", metavar="A-B", help="ROS domains of the runs (ROLLWING_DOMAINS)")
    ap.add_argument("--quiet", action="store_true", help="no progress line")
    args = ap.parse_args(argv)
    if args.workers is not None and not 1 <= args.workers <= 64:
        print(f"campaign: --workers {args.workers}: between 1 and 64", file=sys.stderr)
        return 2
    if not 1.0 <= args.timeout <= 86400.0:
        print(f"campaign: --timeout {args.timeout:g}: between 1 and 86400 s", file=sys.stderr)
        return 2
    try:
        matrix = load_matrix(args.matrix)
    except MatrixError as err:
        print(f"campaign: {err}", file=sys.stderr)
        return 2
    out = args.out or Path("bags") / (
        f"campaign_{matrix.name}_{datetime.now().strftime('%Y%m%d-%H%M%S')}"
    )
    if out.exists() and any(out.iterdir()):
        print(f"campaign: {out} exists and is not empty", file=sys.stderr)
        return 2
    workers = args.workers or pool.default_workers()
    try:
        span = domain_range(args.domains, "--domains") if args.domains else domain_range()
        runs = len(matrix.runs)
        pool.check_domains(span, runs if args.scheduler else min(workers, runs))
    except ValueError as err:
        print(f"campaign: {err}", file=sys.stderr)
        return 2
    last = [""]

    def show(progress: CampaignProgress, now: float) -> None:
        line = f"campaign {matrix.name}: {progress.text(now, workers)}"
        if not args.quiet and line != last[0]:
            print(f"\r{line[:150]:<150}", end="", flush=True)
            last[0] = line

    t0 = time.monotonic()
    try:
        if args.scheduler:
            results = pool.run_cluster(
                matrix, out.resolve(), args.scheduler, args.timeout, show, span
            )
        else:
            results = pool.run_local(matrix, out, workers, args.timeout, show, span)
    except pool.ClusterError as err:
        print(f"\ncampaign: {err}", file=sys.stderr)
        return 2
    if not args.quiet:
        print()
    paths = write(matrix.name, results, out, time.monotonic() - t0, workers)
    print(f"campaign {matrix.name}: {len(results)} runs in {time.monotonic() - t0:.1f} s")
    print(f"wrote {', '.join(str(p) for p in paths.values())}")
    bad = 0
    for r in results:
        comp = r.get("comparison") or {}
        if not r["ok"] or not comp.get("complete", True):
            bad += 1
            why = r["cause"] or "; ".join(comp.get("incomplete", [])) or "incomplete"
            print(f"campaign: run {r['name']} failed: {why} (log {r['log']})", file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
