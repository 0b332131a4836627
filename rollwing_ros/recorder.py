"""Record ROS 2 topics to a rosbag2-compatible MCAP bag:
``python -m rollwing_ros.recorder --output bags/NAME [--topics /a /b ...]``.

Lossless: raw subscriptions drained without the executor, QoS matched to the publishers, losses
counted from sequence numbers; SIGINT or SIGTERM finalises the bag. Crash safe: a SIGKILL loses at
most the open chunk (--max-chunk-duration of log time), and metadata.yaml says what the closed
chunks hold. While it runs it reports what is in the bag on /diagnostics (status
``rollwing_recorder``). Exit codes: 0 stopped by SIGINT or --duration; 143 stopped by SIGTERM (the
bag finalised too); 2 an output that exists or a bad option. Flow control: it reports its progress
on the twin's R30A stream on /flow/credit, so the twin runs no faster than it records
(rollwing_ros.ros.plumbing.flow; --no-flow-control leaves that out). A bag left by a killed recorder:
``python -m rollwing_ros.bag info|reindex|recover``. See rollwing_ros.ros.nodes.recorder.
"""

from __future__ import annotations

import argparse
import sys

from rollwing_ros.ros.nodes.recorder import record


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
    ap.add_argument(
        "--max-chunk-duration",
        type=float,
        default=0.5,
        metavar="S",
        help="close a chunk (to disk, with metadata.yaml) after this many seconds of log time: "
        "the most a SIGKILL can lose (default 0.5)",
    )
    ap.add_argument(
        "--max-bag-size",
        type=int,
        default=0,
        metavar="BYTES",
        help="start the next file (_1.mcap, ...) when one reaches this size (0: no splitting)",
    )
    ap.add_argument(
        "--max-bag-duration",
        type=float,
        default=0.0,
        metavar="S",
        help="start the next file when one spans this many seconds (0: no splitting)",
    )
    ap.add_argument(
        "--fsync", action="store_true", help="ask the disk to keep every closed chunk (power loss)"
    )
    ap.add_argument(
        "--no-flow-control",
        action="store_true",
        help="do not send /flow/credit: the twin is not held to this recorder's pace (what it "
        "cannot take is then lost, and counted)",
    )
    args, ros_args = ap.parse_known_args(argv if argv is not None else sys.argv[1:])
    return record(
        args.output,
        args.topics,
        args.compression,
        args.duration,
        ros_args,
        args.max_chunk_duration,
        args.max_bag_size,
        args.max_bag_duration,
        args.fsync,
        flow_control=not args.no_flow_control,
    )


if __name__ == "__main__":
    sys.exit(main())
