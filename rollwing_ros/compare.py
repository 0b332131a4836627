"""Compare recorded tunnel tests with theory and the paper:
``python -m rollwing_ros.compare BAG [BAG ...] [--out DIR]``.

From each bag's R30A channel and tunnel state (not from the sweep controller's own result) it
extracts the steady points: one per airspeed setpoint, the mean roll rate over the last
``--window`` seconds before the setpoint changed, rising or falling by the setpoint's direction.
It then computes start, stop, friction-band and reversal speeds (rollwing_ros.sweep.summary),
sets them beside the sweep result recorded in the bag and the paper's printed speeds, and draws
roll rate against U in the manner of Figs. 10-17 with the model's steady curves with and without
friction. Every column and legend says what it is: the twin (this bag), the model (steady, this
bag's parameters), the paper's experiment (the speeds it measured, with their reading error from
rollwing_ros/calibration/paper_speeds.yaml) and the paper's theory (its reversal with friction
and without). Writes comparison.png (and .svg), comparison.md and comparison.json in --out
(default: the first bag's directory); with several bags a progress line counts them and estimates
the time left. A truncated or corrupted bag is reported, and every intact chunk is used.

Every bag path is checked first: one that is no bag (rollwing_ros.analysis.inputs) is one line
naming it, exit 2, nothing written.

A sweep that is not whole (no sweep result, a failed sweep, fewer steady points than its profile
has) is said to be incomplete in the output, the table ("incomplete" lines) and the JSON
("complete": false, "incomplete": [reasons]). Exit codes: 0 every bag complete; 1 a bag
incomplete (unless --accept-partial) or with no steady points at all; 2 a bag path that is no
bag, or an output directory that cannot be written. The work is done by
rollwing_ros.analysis.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from rollwing_ros.analysis.inputs import not_a_bag
from rollwing_ros.config.yamlfile import read_mapping
from rollwing_ros.sweep.progress import Progress
from rollwing_ros.validation import paper

# (The analysis and the speeds file, about 2 s to import, once the bag paths are checked.)


def printed() -> dict[str, dict[str, Any]]:
    """The paper's printed speeds per gearing ratio, with the reading error (1 sigma, m/s) its
    experimental speeds are taken to have (the speeds file's ``uncertainty``)."""
    from rollwing_ros.calibration.speeds import PAPER_SPEEDS

    sigma = float(read_mapping(PAPER_SPEEDS, ValueError)["uncertainty"])
    return {r: {**speeds, "reading_error": sigma} for r, speeds in paper.EXPERIMENT.items()}


def analyse_all(bags: list[str], window: float, quiet: bool) -> list[dict[str, Any]]:
    """Each bag analysed, with a progress line (bags done, time left) on stderr."""
    from rollwing_ros.analysis.report import analyse

    progress = Progress(total=len(bags))
    progress.update(0, time.monotonic())
    results, speeds = [], printed()
    for i, bag in enumerate(bags):
        if not quiet and len(bags) > 1:
            print(f"compare: bag {i + 1} ({progress.text()}): {bag}", file=sys.stderr)
        results.append(analyse(bag, window, speeds))
        progress.update(i + 1, time.monotonic())
    return results


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m rollwing_ros.compare",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("bags", nargs="+")
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument(
        "--window", type=float, default=1.0, help="averaging window before each setpoint change, s"
    )
    ap.add_argument("--quiet", action="store_true", help="no progress line")
    ap.add_argument(
        "--accept-partial",
        action="store_true",
        help="exit 0 for an incomplete sweep too (it is still marked incomplete)",
    )
    args = ap.parse_args(argv)
    bad = [why for why in map(not_a_bag, args.bags) if why is not None]
    if bad:
        print(f"compare: {'; '.join(bad)}", file=sys.stderr)
        return 2
    results = analyse_all(args.bags, args.window, args.quiet)
    out = args.out or (
        Path(args.bags[0]) if Path(args.bags[0]).is_dir() else Path(args.bags[0]).parent
    )
    from rollwing_ros.analysis.report import write

    try:
        write(results, out)
    except OSError as err:
        print(f"compare: cannot write to {out}: {err.strerror or err}", file=sys.stderr)
        return 2
    for res in results:
        for prob in res["problems"]:
            print(f"compare: {prob}", file=sys.stderr)
        print(f"{res['bag']}: {len(res['points'])} steady points; extracted {res.get('extracted')}")
        for why in res["incomplete"]:
            print(f"compare: {res['bag']}: INCOMPLETE: {why}", file=sys.stderr)
    print(
        f"wrote {out / 'comparison.png'} (.svg), {out / 'comparison.md'}, {out / 'comparison.json'}"
    )
    if not any(r["points"] for r in results):
        return 1
    incomplete = [r for r in results if not r["complete"]]
    return 1 if incomplete and not args.accept_partial else 0


if __name__ == "__main__":
    sys.exit(main())
