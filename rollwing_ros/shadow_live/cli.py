"""The live shadow's command line: ``rollwing-shadow --live --measured NS [options]``
(rollwing_ros.shadow hands ``--live`` here): the options checked before ROS starts (a bad one is
one line and exit 2), then the node (rollwing_ros.shadow_live.node) on the chosen domain."""

from __future__ import annotations

import math

from rollwing_ros.shadow_live.node import NODE_NAME, ShadowNode, ShadowOptions, loop


def live_main(argv: list[str]) -> int:
    """``rollwing-shadow --live --measured NS [options]``: parse, check, run the node."""
    import argparse
    import os
    import sys

    from rollwing_ros.ros.plumbing.domains import choose_domain
    from rollwing_ros.ros.plumbing.runner import run_node
    from rollwing_ros.shadow_live.scales import ScalesError, read_sigma_rate
    from rollwing_ros.shadow_replay.params import ShadowInputError, read_params_file

    ap = argparse.ArgumentParser(
        prog="rollwing-shadow --live",
        description="The twin beside a running rig: subscribes to NS/tunnel/state, NS/wing/state "
        "and NS/r30a (or NS/r30a/block), publishes /shadow/state, /shadow/verdict, "
        "/shadow/estimate, /shadow/margins and a 'shadow: NS' status on /diagnostics.",
    )
    ap.add_argument("--live", action="store_true", required=True)
    ap.add_argument("--measured", required=True, metavar="NS", help="the rig's namespace")
    ap.add_argument("--params-file", default=None, help="the twin's parameters (calibration.yaml)")
    ap.add_argument(
        "--calibration",
        default=None,
        help="calibration.json for the discrepancy scale (default: beside --params-file)",
    )
    ap.add_argument(
        "--hold",
        type=float,
        default=0.1,
        help="wall s of silence on /tunnel/state after which R30A samples go on without it (0.1)",
    )
    ap.add_argument("--follow-spring", action="store_true", help="follow spring changes mid-run")
    ap.add_argument("--no-rigid-check", action="store_true", help="no spring-locked twin beside")
    ap.add_argument(
        "--stop-margin",
        type=float,
        default=0.0,
        help="e-stop the rig when the divergence margin falls below this, m/s (0: off)",
    )
    ap.add_argument(
        "--r30a-rate",
        type=float,
        default=None,
        help="the rig's R30A rate, Hz, to build the twin before the first sample (else from the "
        "rig's description or its stream)",
    )
    ap.add_argument("--latency-log", default=None, help="write each block's latency here (CSV)")
    ap.add_argument("--domain", type=int, default=None, help="ROS domain (ROS_DOMAIN_ID, else 0)")
    args, ros = ap.parse_known_args(argv)
    name = "rollwing-shadow"
    try:
        if not (math.isfinite(args.hold) and 0.0 <= args.hold <= 10.0):
            raise ValueError(f"--hold {args.hold}: expected 0-10 s")
        if not (math.isfinite(args.stop_margin) and 0.0 <= args.stop_margin <= 100.0):
            raise ValueError(f"--stop-margin {args.stop_margin}: expected 0-100 m/s")
        rate = args.r30a_rate
        if rate is not None and not (math.isfinite(rate) and 1.0 <= rate <= 1e6):
            raise ValueError(f"--r30a-rate {rate}: expected 1-1e6 Hz")
        if args.params_file:
            read_params_file(args.params_file)
        cal = args.calibration
        if cal is None and args.params_file:
            beside = os.path.join(os.path.dirname(args.params_file) or ".", "calibration.json")
            cal = beside if os.path.exists(beside) else None
        if cal is not None:
            read_sigma_rate(cal)
        domain = choose_domain(args.domain, private=False)
    except (ValueError, ShadowInputError, ScalesError) as err:
        print(f"{name}: {err}", file=sys.stderr)
        return 2
    os.environ["ROS_DOMAIN_ID"] = str(domain.id)
    options = ShadowOptions(
        measured=args.measured,
        params_file=args.params_file,
        calibration=cal,
        hold=args.hold,
        follow_spring=args.follow_spring,
        rigid_check=not args.no_rigid_check,
        stop_margin=args.stop_margin,
        r30a_rate=args.r30a_rate,
        latency_log=args.latency_log,
    )
    print(f"{name}: ROS domain {domain.id} ({domain.source})", file=sys.stderr, flush=True)
    return run_node(
        lambda: ShadowNode(options),
        NODE_NAME,
        [name, *ros],
        (ValueError, ShadowInputError, ScalesError),
        loop=loop,
    )
