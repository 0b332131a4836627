"""Bag tools: ``python -m rollwing_ros.bag info|reindex|recover ...``, after ``ros2 bag`` and the
mcap CLI (neither is in the ROS 2 wheels).

  info BAG [--scan | --summary-only] [--json]
                               what the bag holds: ros2 bag info's table (files, size, duration,
                               start, end, messages, topics with type, count and QoS), from each
                               file's summary with every chunk verified (decompressed, size and
                               CRC checked: a damaged chunk is a problem, exit 1), or by scanning
                               a file without one (--scan: always); --summary-only: the summary
                               alone, nothing verified (and the table says so)
  reindex BAG                  rebuild BAG/metadata.yaml from its .mcap files (ros2 bag reindex)
  recover IN OUT               write the new bag OUT from every intact chunk and message of IN (a
                               bag directory or a .mcap file), skipping only damaged bytes

Exit codes: 0 all read; 1 something could not be read (each problem is printed; what was intact
was still used); 2 a usage error, no such bag, or an output that exists. The tools are
rollwing_ros.bag.info and rollwing_ros.bag.recover.
"""

from __future__ import annotations

import argparse
import json
import sys

from rollwing_ros.bag.info import bag_info, format_info
from rollwing_ros.bag.recover import recover, reindex


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m rollwing_ros.bag",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = ap.add_subparsers(dest="tool", required=True)
    p_info = sub.add_parser("info", help="what a bag holds (ros2 bag info)")
    p_info.add_argument("bag")
    how = p_info.add_mutually_exclusive_group()
    how.add_argument("--scan", action="store_true", help="scan every file, summary or not")
    how.add_argument(
        "--summary-only",
        action="store_true",
        help="read each file's summary alone, without verifying its chunks (fast, unchecked)",
    )
    p_info.add_argument("--json", action="store_true", help="print JSON instead of the table")
    p_re = sub.add_parser("reindex", help="rebuild metadata.yaml from the .mcap files")
    p_re.add_argument("bag")
    p_rec = sub.add_parser("recover", help="a valid bag from every intact chunk of a damaged one")
    p_rec.add_argument("source")
    p_rec.add_argument("output")
    args = ap.parse_args(argv)
    try:
        if args.tool == "info":
            info = bag_info(args.bag, args.scan, args.summary_only)
            print(json.dumps(info.as_dict(), indent=2) if args.json else format_info(info))
            return 1 if info.problems else 0
        if args.tool == "reindex":
            done = reindex(args.bag)
            print(done.line(f"reindexed {args.bag}/metadata.yaml"))
        else:
            done = recover(args.source, args.output)
            print(done.line(f"recovered {args.output} from {args.source}"))
    except (FileNotFoundError, FileExistsError, NotADirectoryError) as err:
        print(f"rollwing_ros.bag {args.tool}: {err}", file=sys.stderr)
        return 2
    for line in done.skipped:
        print(f"  skipped: {line}", file=sys.stderr)
    return 1 if done.skipped else 0


if __name__ == "__main__":
    sys.exit(main())
