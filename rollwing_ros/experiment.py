"""The project's main job: a whole scripted tunnel test over ROS 2, recorded and compared.

``python -m rollwing_ros.experiment [--profile r0_flexible] [--name NAME] [--r30a-rate HZ]``

Starts the graph of rollwing_ros/launch/experiment.launch.yaml: the sim node (owning the clock, as
fast as it can), the recorder and the sweep controller as separate processes on one ROS domain
(--domain, else ROS_DOMAIN_ID, else a private one; printed at start), runs the ramp profile,
stops everything cleanly, and runs the comparison on the bag (rollwing_ros.analysis).
Leaves bags/<name>/ (metadata.yaml, <name>_0.mcap) with comparison.png/.md/.json. A progress line
shows phase, airspeed and roll rate. A process that fails stops the others, reported with its log.
"""

from __future__ import annotations

import argparse
import sys
import time
from datetime import datetime
from pathlib import Path

from rollwing_ros.ros.jobs import experiment as job
from rollwing_ros.sweep.profile import ProfileError, load_profile, shipped_profiles


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m rollwing_ros.experiment",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument(
        "--profile",
        default="r0_flexible",
        help=f"ramp profile: a shipped one by name ({', '.join(shipped_profiles())}) or the path "
        "of your own YAML file",
    )
    ap.add_argument("--name", default=None, help="bag name (default: <profile>_<date-time>)")
    ap.add_argument(
        "--bags", type=Path, default=Path("bags"), help="directory for bags (default: ./bags)"
    )
    ap.add_argument("--r30a-rate", type=float, default=1000.0, help="R30A sample rate, Hz")
    ap.add_argument("--timeout", type=float, default=600.0, help="give up after this many seconds")
    ap.add_argument(
        "--sim-param",
        action="append",
        default=[],
        metavar="NAME:=VALUE",
        help="a parameter for the sim node (repeatable), e.g. state_rate:=20.0",
    )
    ap.add_argument(
        "--params-file",
        type=Path,
        help="a ROS 2 params file for the sim node (such as calibrate's calibration.yaml); "
        "--sim-param values override it",
    )
    ap.add_argument(
        "--gearing",
        default=None,
        choices=("max_roll", "least_deflection"),
        help="start the adaptive gearing node with this mode (use a profile with command_surfaces: false)",
    )
    ap.add_argument(
        "--gearing-param",
        action="append",
        default=[],
        metavar="NAME:=VALUE",
        help="a parameter for the gearing node (repeatable)",
    )
    ap.add_argument(
        "--live",
        nargs="?",
        type=int,
        const=8765,
        default=None,
        metavar="PORT",
        help="serve the run to Foxglove while it happens (the bridge, ws://127.0.0.1:PORT; "
        "default port 8765)",
    )
    ap.add_argument("--domain", type=int, help="ROS domain (else ROS_DOMAIN_ID, else private)")
    ap.add_argument("--quiet", action="store_true")  # (no progress line, no domain line)
    args = ap.parse_args(argv)
    try:
        prof = load_profile(args.profile)
    except ProfileError as err:
        print(f"experiment: {err}", file=sys.stderr)
        return 2
    name = args.name or f"{prof.name}_{datetime.now().strftime('%Y%m%d-%H%M%S')}"
    bag = args.bags / name
    t0 = time.monotonic()
    try:
        sim_params = job.sim_parameters(args.sim_param, args.params_file)
        gear = job.gearing_parameters(args.gearing, args.gearing_param)
        a, sim = args, sim_params
        job.run(a.profile, bag, a.r30a_rate, a.timeout, a.quiet, sim, gear, a.live, a.domain)
    except ValueError as err:
        print(f"experiment: {err}", file=sys.stderr)
        return 2
    except job.ExperimentFailed as err:
        print(f"\nexperiment failed: {err}", file=sys.stderr)
        return 1
    print(f"bag {bag} recorded in {time.monotonic() - t0:.1f} s", flush=True)  # (campaign: next)
    from rollwing_ros.analysis.report import analyse, headline, write  # (preloaded meanwhile)
    from rollwing_ros.validation import paper

    res = analyse(str(bag), 1.0, paper.EXPERIMENT)
    write([res], bag)
    print(f"figure {bag / 'comparison.png'} (.svg); tables {bag / 'comparison.md'}")
    print(headline(res))
    for why in res["incomplete"]:
        print(f"experiment: the sweep is INCOMPLETE: {why}", file=sys.stderr)
    return 0 if res["points"] and res["complete"] else 1


if __name__ == "__main__":
    sys.exit(main())
