"""Serve the live ROS 2 graph to Foxglove: ``python -m rollwing_ros.bridge [--port 8765]
[--host 127.0.0.1] [--topics /a /b ...] [--queue N] [--allow-control] [--domain N]
[--ros-args ...]``.

Then, in Foxglove: Open connection -> Foxglove WebSocket -> ws://HOST:PORT, and import the layout
rollwing_ros/layouts/tunnel.json (roll rate and airspeed against time, the hysteresis loop, twist
and surfaces, diagnostics, safety and sweep status; a second tab for the live shadow: measured
against predicted roll rate, the residual and its CUSUM, the margins, the verdict and the
estimate). One channel per ROS topic (raw CDR, ros2msg
schemas), subscribed on ROS only while a client subscribes to it; best-effort QoS (latched topics
transient local), bounded queues that drop their oldest message: a slow viewer never slows the
twin. Every ROS service (Service Call panel) and every node's parameters (Parameters panel);
/clock, when the twin has its own, as the server's time. With --allow-control, tunnel and
surface commands from the Publish panel, under a claim for the viewer. Exit codes: 0 stopped by
SIGINT; 143 stopped by SIGTERM; 2 a bad option or a port in use.
See rollwing_ros.ros.nodes.bridge.
"""

from __future__ import annotations

import argparse
import sys

from rollwing_ros.ros.nodes.bridge import (
    DEFAULT_HOST,
    DEFAULT_NICE,
    DEFAULT_PORT,
    DEFAULT_QUEUE,
    serve,
)


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point; everything from ``--ros-args`` on goes to ROS."""
    argv = list(argv if argv is not None else sys.argv[1:])
    cut = argv.index("--ros-args") if "--ros-args" in argv else len(argv)
    ap = argparse.ArgumentParser(
        prog="python -m rollwing_ros.bridge",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--port", type=int, default=DEFAULT_PORT, help="default %(default)s")
    ap.add_argument(
        "--host", default=DEFAULT_HOST, help="address to listen on (default %(default)s)"
    )
    ap.add_argument(
        "--topics", nargs="+", help="topics to serve (default: all but /rosout, /parameter_events)"
    )
    ap.add_argument(
        "--queue",
        type=int,
        default=DEFAULT_QUEUE,
        metavar="N",
        help="messages kept per topic between ROS and the clients; the oldest go when it is "
        "full, counted and reported (default %(default)s)",
    )
    ap.add_argument(
        "--nice",
        type=int,
        default=DEFAULT_NICE,
        help="run at this lower priority, so that the twin gets the CPU first (default "
        "%(default)s; 0: as the twin)",
    )
    ap.add_argument(
        "--allow-control",
        action="store_true",
        help="let viewers publish tunnel and surface commands (Foxglove's Publish panel), each "
        "under a claim of its own, subject to the interlock (default: they watch, call services "
        "and set parameters only)",
    )
    ap.add_argument("--domain", type=int, help="ROS domain (default ROS_DOMAIN_ID, else 0)")
    args = ap.parse_args(argv[:cut])
    return serve(
        args.port,
        args.host,
        args.topics,
        args.queue,
        argv[cut:],
        nice=args.nice,
        allow_control=args.allow_control,
        domain=args.domain,
    )


if __name__ == "__main__":
    sys.exit(main())
