"""Manual commands to the tunnel: ``python -m rollwing_ros.command ACTION ...``.

  tunnel U [--hold S | --once]            claim the tunnel, set U m/s, hold, release
  surfaces ETA_TE ETA_LE [--hold S|--once] claim the surfaces, set them (rad), hold, release
  estop                                     emergency stop (latched)
  reset                                     reset the emergency stop (once the air has stopped)
  status                                    the safety status

A command holds only for the twin's lease, so the tool keeps sending it while it holds (by
default until Ctrl-C); when it stops, the watchdog runs the tunnel down and returns the surfaces
to neutral. An emergency stop ends the hold: the tool stops sending and exits 1 naming the stop
(after the reset, a new command starts the tunnel again). It runs on --domain N, else on
ROS_DOMAIN_ID, else on domain 0 (the experiment prints the domain it runs on). Exit 1 when the
twin refuses, with its reason; 2 for bad input (one line).
(rollwing_ros.ros.jobs.command_tool)
"""

from __future__ import annotations

import argparse
import sys

from rclpy.executors import ExternalShutdownException
from rollwing_msgs.msg import SurfaceCommand, TunnelCommand

from rollwing_ros.ros.jobs.command_tool import CommandFailed, Operator, hold_from, status_text
from rollwing_ros.ros.plumbing.domains import choose_domain
from rollwing_ros.ros.plumbing.security import check_security


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    ap = argparse.ArgumentParser(
        prog="python -m rollwing_ros.command",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--name", default="manual", help="controller name for the claim")
    ap.add_argument("--timeout", type=float, default=10.0, help="wait for the twin, s")
    ap.add_argument(
        "--domain", type=int, default=None, metavar="N", help="ROS domain (default ROS_DOMAIN_ID)"
    )
    sub = ap.add_subparsers(dest="action", required=True)
    t = sub.add_parser("tunnel", help="set the airspeed, m/s")
    t.add_argument("airspeed", type=float)
    s = sub.add_parser("surfaces", help="set the surfaces, rad")
    s.add_argument("eta_te", type=float)
    s.add_argument("eta_le", type=float)
    for p in (t, s):
        p.add_argument("--hold", type=float, default=None, help="hold this many s")
        p.add_argument("--once", action="store_true", help="send once and release")
    for name in ("estop", "reset", "status"):
        sub.add_parser(name)
    args = ap.parse_args(argv)
    refused = check_security("command")
    if refused is not None:
        return refused
    try:
        domain = choose_domain(args.domain, private=False)
    except ValueError as err:
        print(f"command: {err}", file=sys.stderr)
        return 2
    try:
        op = Operator(args.name, domain_id=domain.id, timeout=args.timeout)
    except Exception as err:  # rclpy may fail to start (e.g. SROS2 asked for, see security)
        print(f"command: {err}", file=sys.stderr)
        return 2
    try:
        if args.action == "tunnel":
            op.command(
                TunnelCommand(airspeed_setpoint=args.airspeed), hold_from(args.hold, args.once)
            )
        elif args.action == "surfaces":
            op.command(
                SurfaceCommand(eta_te=args.eta_te, eta_le=args.eta_le),
                hold_from(args.hold, args.once),
            )
        elif args.action == "estop":
            print(op.trigger("/tunnel/estop"))
        elif args.action == "reset":
            print(op.trigger("/tunnel/reset"))
        print(status_text(op.latest_status()))
    except CommandFailed as err:
        print(f"command: {err}", file=sys.stderr)
        return 1
    except (KeyboardInterrupt, ExternalShutdownException):
        print("command: interrupted; the claim lapses with its lease", file=sys.stderr)
    finally:
        op.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
