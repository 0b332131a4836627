"""The project's main job: a whole scripted tunnel test over ROS 2, recorded and compared.

``python -m rollwing_ros.experiment [--profile r0_flexible] [--name NAME] [--r30a-rate HZ]``

Starts the sim node (owning the clock, as fast as it can), the recorder and the sweep controller
as separate processes on a private ROS domain (our own launcher: the wheels have no ros2 launch),
runs the ramp profile, stops everything cleanly, and runs the comparison on the bag. Leaves
bags/<name>/ (metadata.yaml, <name>_0.mcap) with comparison.png/.md/.json. A progress line shows
the phase, the airspeed and the roll rate. If any process fails, the others are stopped and the
failure is reported with its log.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable
from datetime import datetime
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.qos import QoSProfile

from rollwing_ros import compare
from rollwing_ros.launcher import NodeProcess
from rollwing_ros.nodes import qos
from rollwing_ros.participant import Graph, fresh_domain_id
from rollwing_ros.recorder import recorded_count
from rollwing_ros.sweep.profile import ProfileError, load_profile

REPO = Path(__file__).resolve().parent.parent


class ExperimentFailed(RuntimeError):
    """A process of the experiment failed; the message says which and why."""


def run(
    profile: str,
    bag_dir: Path,
    r30a_rate: float,
    timeout: float,
    quiet: bool = False,
    sim_params: list[str] | None = None,
    gearing: list[str] | None = None,
) -> Path:
    """Run one profile; returns the bag directory."""
    from rollwing_msgs.msg import SweepResult, SweepStatus

    prof = load_profile(profile)
    domain = int(os.environ.get("ROLLWING_DOMAIN_ID", 0)) or fresh_domain_id()
    logs = bag_dir.parent / f".{bag_dir.name}_logs"
    logs.mkdir(parents=True, exist_ok=True)
    sim = NodeProcess(
        "rollwing_ros.sim_node",
        [
            "--ros-args",
            "-p",
            "own_clock:=true",
            "-p",
            "time_scale:=1.0",
            "-p",
            f"r30a.sample_rate:={r30a_rate}",
            "-p",
            "reliable_sensors:=true",
            *[a for p in sim_params or [] for a in ("-p", p)],
        ],
        domain_id=domain,
        log_path=str(logs / "sim.log"),
    )
    rec = NodeProcess(
        "rollwing_ros.recorder",
        ["--output", str(bag_dir)],
        domain_id=domain,
        log_path=str(logs / "recorder.log"),
    )
    sweep = NodeProcess(
        "rollwing_ros.sweep_node",
        ["--ros-args", "-p", f"profile:={profile}"],
        domain_id=domain,
        log_path=str(logs / "sweep.log"),
    )
    procs = {"sim node": sim, "recorder": rec, "sweep controller": sweep}
    if gearing is not None:
        procs["gearing node"] = NodeProcess(
            "rollwing_ros.gearing_node",
            ["--ros-args", *[a for p in gearing for a in ("-p", p)]],
            domain_id=domain,
            log_path=str(logs / "gearing.log"),
        )

    def check() -> None:
        for name, p in procs.items():
            if p.proc is not None and not p.alive():
                raise ExperimentFailed(
                    f"the {name} exited with code {p.proc.returncode}:\n{p.log()[-2000:]}"
                )

    t0 = time.monotonic()
    try:
        sim.start()
        rec.start()
        with Graph(domain) as g:
            results = g.collect(SweepResult, "/sweep/result", qos.LATCHED)
            status = g.collect(SweepStatus, "/sweep/status", QoSProfile(depth=50))
            diagnostics = g.collect(DiagnosticArray, "/diagnostics", QoSProfile(depth=50))

            def recorder_ready() -> bool:
                check()
                return all(g.node.count_subscribers(t) >= 1 for t in ("/r30a", "/tunnel/state"))

            if not g.spin_until(recorder_ready, 30.0):
                raise ExperimentFailed("the recorder did not subscribe to the twin within 30 s")
            if "gearing node" in procs:
                procs["gearing node"].start()

                def gearing_ready() -> bool:
                    check()
                    return g.node.count_publishers("/surfaces/command") >= 1

                if not g.spin_until(gearing_ready, 30.0):
                    raise ExperimentFailed("the gearing node did not come up within 30 s")
            sweep.start()

            def sweep_ready() -> bool:
                check()
                return g.node.count_publishers("/sweep/status") >= 1

            if not g.spin_until(sweep_ready, 30.0):
                raise ExperimentFailed("the sweep controller did not come up within 30 s")

            # the recorder (beside this graph) must be subscribed to the sweep topics before the
            # twin speeds up
            def recorder_on_sweep() -> bool:
                check()
                return all(
                    g.node.count_subscribers(t) >= 2 for t in ("/sweep/status", "/sweep/result")
                )

            if not g.spin_until(recorder_on_sweep, 30.0):
                raise ExperimentFailed(
                    "the recorder did not subscribe to the sweep topics within 30 s"
                )
            set_time_scale(g, 0.0)
            last = ""
            while not results:
                check()
                if time.monotonic() - t0 > timeout:
                    raise ExperimentFailed(f"no sweep result after {timeout:.0f} s")
                g.spin_until(lambda: bool(results), 0.5)
                if status and not quiet:
                    s = status[-1]
                    line = (
                        f"\r[{time.monotonic() - t0:5.1f} s] {prof.name}: {s.phase:<9} point "
                        f"{s.point_index + 1:3d}/{s.point_count} U = {s.airspeed:5.2f} m/s "
                        f"(set {s.airspeed_setpoint:5.2f}) p = {-s.roll_rate:+7.3f} rad/s"
                    )
                    if line != last:
                        print(line, end="", flush=True)
                        last = line
            if not quiet:
                print()
            # the latched messages must be in the bag before their publishers stop
            latched = ["/sweep/result"] + (["/gearing/schedule"] if "gearing node" in procs else [])
            wait_until_recorded(g, diagnostics, latched, check, 30.0)
    finally:
        for name in ("sweep controller", "gearing node", "sim node", "recorder"):
            if name in procs:
                procs[name].stop()
    if rec.proc is not None and rec.proc.returncode not in (0, None):
        raise ExperimentFailed(
            f"the recorder failed (code {rec.proc.returncode}):\n{rec.log()[-2000:]}"
        )
    return bag_dir


def wait_until_recorded(
    g: Graph,
    diagnostics: list[DiagnosticArray],
    topics: list[str],
    check: Callable[[], None],
    timeout: float,
) -> None:
    """Spin until the recorder's /diagnostics say each of ``topics`` has a message in the bag."""

    def recorded() -> bool:
        check()
        seen: dict[str, int] = {}
        for msg in diagnostics:
            for t in topics:
                n = recorded_count(msg, t)
                if n is not None:
                    seen[t] = max(seen.get(t, 0), n)
        return all(seen.get(t, 0) >= 1 for t in topics)

    if not g.spin_until(recorded, timeout):
        raise ExperimentFailed(
            f"the recorder did not report {', '.join(topics)} in the bag within {timeout:.0f} s"
        )


def set_time_scale(g: Graph, scale: float) -> None:
    """Let the twin run as fast as it can once everything listens (a parameter set on the sim)."""
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters

    p = Parameter(
        name="time_scale",
        value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=scale),
    )
    res = g.call(
        SetParameters, "/rollwing_sim/set_parameters", SetParameters.Request(parameters=[p])
    )
    if res is None or not res.results[0].successful:
        raise ExperimentFailed("the sim node refused time_scale")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m rollwing_ros.experiment",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument(
        "--profile",
        default="r0_flexible",
        help="ramp profile: a name in scripts/profiles or a path",
    )
    ap.add_argument("--name", default=None, help="bag name (default: <profile>_<date-time>)")
    ap.add_argument("--bags", type=Path, default=REPO / "bags", help="directory for bags")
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
    ap.add_argument("--quiet", action="store_true")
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
        gear = None if args.gearing is None else [f"mode:={args.gearing}", *args.gearing_param]
        run(args.profile, bag, args.r30a_rate, args.timeout, args.quiet, args.sim_param, gear)
    except ExperimentFailed as err:
        print(f"\nexperiment failed: {err}", file=sys.stderr)
        return 1
    print(f"bag {bag} recorded in {time.monotonic() - t0:.1f} s")
    res = compare.analyse(str(bag), 1.0)
    compare.write([res], bag)
    ex = res["extracted"]
    p = res.get("paper") or {}
    print(f"figure {bag / 'comparison.png'}; tables {bag / 'comparison.md'}")
    if "gearing" in res:
        dev = res["gearing"]["max_deviation"]
        print(
            f"adaptive gearing: the twin follows the model within {100 * dev:.2f} % at its rolling points"
        )
    print(
        f"start {ex['start_speed']} m/s (paper {p.get('start_speed')}), stop {ex['stop_speed']} m/s "
        f"(paper {p.get('stop_speed')}), friction band rising {ex['friction_band_rising']}, "
        f"falling {ex['friction_band_falling']} (paper theory {p.get('friction_band')})"
    )
    return 0 if res["points"] else 1


if __name__ == "__main__":
    sys.exit(main())
