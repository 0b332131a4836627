"""Record ROS 2 topics to a rosbag2-compatible MCAP bag:
``python -m rollwing_ros.recorder --output bags/NAME [--topics /a /b ...]``.

Lossless: raw subscriptions drained without the executor, QoS matched to the publishers, losses
counted from sequence numbers; SIGINT or SIGTERM finalises the bag. While it runs it reports what
is in the bag on /diagnostics (status ``rollwing_recorder``). See rollwing_ros.ros.recorder.
"""

from __future__ import annotations

import argparse
import sys

from rollwing_ros.ros.recorder import record


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point; arguments it does not know go to ROS (``--ros-args ...``)."""
    ap = argparse.ArgumentParser(
        prog="python -m rollwing_ros.recorder",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--output", "-o", required=True, help="bag directory to create")
    ap.add_argument(
        "--topics", nargs="*", help="topics to record (default: all but /rosout, /parameter_events)"
    )
    ap.add_argument("--compression", default="zstd", choices=("zstd", "lz4", "none"))
    ap.add_argument(
        "--duration",
        type=float,
        default=0.0,
        help="stop after this many seconds (0: until signalled)",
    )
    args, ros_args = ap.parse_known_args(argv if argv is not None else sys.argv[1:])
    return record(args.output, args.topics, args.compression, args.duration, ros_args)


if __name__ == "__main__":
    sys.exit(main())
