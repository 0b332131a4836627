"""One scripted tunnel test over ROS 2, launched and recorded (the library behind
``python -m rollwing_ros.experiment``).

Starts the sim node (owning the clock, as fast as it can), the recorder and the sweep controller
as separate processes on a private ROS domain (our own launcher: the wheels have no ros2 launch),
runs the ramp profile and stops everything cleanly, leaving bags/<name>/ (metadata.yaml,
<name>_0.mcap). A progress line shows the phase, the airspeed and the roll rate. If any process
fails, the others are stopped and the failure is reported with its log.
"""

from __future__ import annotations

import dataclasses
import signal
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.qos import QoSProfile

from rollwing_ros.analysis.preload import ANALYSIS, preload
from rollwing_ros.config.params_file import read_params_file
from rollwing_ros.ros.nodes import rig_params
from rollwing_ros.ros.nodes.recorder import NODE_NAME as RECORDER
from rollwing_ros.ros.plumbing import qos
from rollwing_ros.ros.plumbing.domains import choose_domain
from rollwing_ros.ros.plumbing.graph import Graph
from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec, parse_assignments, stop_together
from rollwing_ros.ros.plumbing.launch_file import LaunchDescription, launch_dir, load_launch
from rollwing_ros.ros.plumbing.recorded import recorded_count, subscribes
from rollwing_ros.ros.plumbing.security import require_security
from rollwing_ros.ros.plumbing.supervision import supervised_env
from rollwing_ros.sweep.plan import require_runnable, rig_limits
from rollwing_ros.sweep.profile import load_profile, profile_path
from rollwing_ros.sweep.progress import Progress

#: Wall seconds the sweep may take to begin once everything is up (it starts in real time).
SWEEP_START_TIMEOUT = 60.0
#: How long the twin may take to come up, s: the first start of a fresh install compiles the numba
#: kernels (about 17 s on this machine, more when it is busy; later starts take about 2 s).
TWIN_START_TIMEOUT = 120.0


#: The experiment's graph, as a ROS 2 YAML launch file (``rollwing-launch experiment`` runs it too).
EXPERIMENT_LAUNCH = launch_dir() / "experiment.launch.yaml"
#: The launch file's node labels and what the experiment calls them (in the order they start).
ROLES = {
    "rollwing_sim": "sim node",
    "rollwing_recorder": "recorder",
    "rollwing_sweep": "sweep controller",
    "rollwing_gearing": "gearing node",
    "rollwing_bridge": "Foxglove bridge",
}


def experiment_launch(
    profile_file: Path,
    bag_dir: Path,
    r30a_rate: float,
    sim_params: Mapping[str, Any] | None = None,
    gearing: Mapping[str, Any] | None = None,
    live_port: int | None = None,
) -> LaunchDescription:
    """The experiment's launch file read with this run's arguments, and the overrides a launch
    argument cannot carry (any sim-node parameter, any gearing parameter) put on its nodes."""
    sim = dict(sim_params or {})
    config = sim.pop("config", None)
    gear = dict(gearing or {})
    mode = gear.pop("mode", None)
    arguments = {
        # a user's file by its absolute path: the child's working directory may differ
        "profile": str(profile_file.resolve()),
        "bag": str(bag_dir),
        "r30a_rate": repr(float(r30a_rate)),
        "use_gearing": "true" if gearing is not None else "false",
        "exit_when_done": "false",  # (run() stops the graph once the latched results are in)
        "live": "true" if live_port is not None else "false",
        **({"config": str(config)} if config else {}),
        **({"gearing_mode": str(mode)} if mode else {}),
        **({"live_port": str(live_port)} if live_port is not None else {}),
    }
    graph = load_launch(EXPERIMENT_LAUNCH, arguments)
    for label, extra in (("rollwing_sim", sim), ("rollwing_gearing", gear)):
        if extra and label in graph.labels():
            node = graph.node(label)
            merged = {**node.spec.parameters, **extra}
            graph.nodes[graph.nodes.index(node)] = dataclasses.replace(
                node, spec=dataclasses.replace(node.spec, parameters=merged)
            )
    return graph


def require_free_port(port: int, host: str = "127.0.0.1") -> None:
    """ValueError (one line) unless the bridge can serve on ``host:port``: checked before the run
    starts, so that a busy port leaves no partial bag."""
    import socket

    if not 1 <= port <= 65535:
        raise ValueError(f"--live {port}: a port is 1..65535")
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        try:
            s.bind((host, port))
        except OSError as err:
            raise ValueError(
                f"--live {port}: cannot serve Foxglove on {host}:{port} ({err.strerror}); "
                "choose another port with --live PORT"
            ) from None


def twin(parameters: Mapping[str, Any] | None = None) -> NodeSpec:
    """The sim node as the experiment's launch file starts it (owning the clock, starting in real
    time, its sensor streams reliable so that the recorder loses nothing), ``parameters`` on top."""
    spec = load_launch(EXPERIMENT_LAUNCH).node("rollwing_sim").spec
    return dataclasses.replace(spec, parameters={**spec.parameters, **(parameters or {})})


def recorder(bag_dir: Path) -> NodeSpec:
    """The recorder of every topic into ``bag_dir``, as the experiment's launch file starts it."""
    return load_launch(EXPERIMENT_LAUNCH, {"bag": str(bag_dir)}).node("rollwing_recorder").spec


class ExperimentFailed(RuntimeError):
    """A process of the experiment failed; the message says which and why."""


def exit_cause(code: int | None) -> str:
    """What a process's exit code says about how it ended (a signal by its name)."""
    if code is None:
        return "is still running"
    if code < 0:
        return f"was killed by {_signal_name(-code)}"
    if 128 < code < 128 + 65:
        return f"was stopped by {_signal_name(code - 128)} (exit code {code})"
    if code == 0:
        return "exited (code 0) before the run was over"
    return f"failed (exit code {code})"


def _signal_name(num: int) -> str:
    try:
        return signal.Signals(num).name
    except ValueError:
        return f"signal {num}"


def run(
    profile: str,
    bag_dir: Path,
    r30a_rate: float,
    timeout: float,
    quiet: bool = False,
    sim_params: Mapping[str, Any] | None = None,
    gearing: Mapping[str, Any] | None = None,
    live_port: int | None = None,
    domain: int | None = None,
) -> Path:
    """Run one profile; returns the bag directory.

    The graph is the launch file EXPERIMENT_LAUNCH (:func:`experiment_launch`); this function
    starts its nodes in order and watches the run. ``sim_params`` override the sim node's
    parameters; ``gearing`` (the gearing node's parameters) starts the gearing node, which then
    sets the surfaces; ``live_port`` starts the Foxglove bridge on that port
    (rollwing_ros.ros.nodes.bridge) before the run, so a viewer can watch. ``domain`` (``--domain``)
    else ROS_DOMAIN_ID else a private one (rollwing_ros.ros.plumbing.domains), printed unless
    ``quiet``.
    """
    from rollwing_msgs.msg import SweepResult, SweepStatus

    profile_file = profile_path(profile)
    prof = load_profile(profile_file)
    # the plan against the rig it will run on (its configuration and these overrides), before
    # anything starts: PlanError names the field, the value and the limit
    overrides = {"r30a.sample_rate": r30a_rate, **(sim_params or {})}
    config = (sim_params or {}).get("config")
    require_runnable(prof, rig_limits(config, overrides), source=profile)
    # SROS2 asked for: Fast DDS asked once here, before any process or bag (SecurityRefused is a
    # ValueError: one line, exit 2)
    require_security("experiment")
    if live_port is not None:
        require_free_port(live_port)
    chosen = choose_domain(domain)
    if not quiet:
        print(f"experiment: {chosen.describe()}", flush=True)
    graph = experiment_launch(profile_file, bag_dir, r30a_rate, sim_params, gearing, live_port)
    logs = bag_dir.parent / f".{bag_dir.name}_logs"
    logs.mkdir(parents=True, exist_ok=True)
    procs: dict[str, NodeProcess] = {}
    for label, role in ROLES.items():
        if label in graph.labels():
            procs[role] = NodeProcess(
                graph.node(label).spec,
                domain_id=chosen.id,
                env=supervised_env(),
                log_path=str(logs / f"{label.removeprefix('rollwing_')}.log"),
            )
    sim, rec, sweep = procs["sim node"], procs["recorder"], procs["sweep controller"]
    domain_id = chosen.id
    if live_port is not None:
        from rollwing_ros.ros.nodes.bridge import layout_path  # (foxglove: only if asked)

        live_note = f"live: Foxglove on ws://127.0.0.1:{live_port} ({layout_path()})"

    status: list[Any] = []

    def check() -> None:
        failed = [s for s in status if s.phase == "failed"]
        if failed:
            raise ExperimentFailed(f"the sweep failed: {failed[-1].reason}")
        for name, p in procs.items():
            if p.proc is not None and not p.alive():
                raise ExperimentFailed(
                    f"the {name} {exit_cause(p.proc.returncode)}:\n{p.log()[-2000:]}"
                )

    t0 = time.monotonic()
    try:
        sim.start()
        rec.start()
        if "gearing node" not in procs:
            # the sweep comes up beside them (its imports take seconds): it sends nothing
            # before the recorder has matched its topics and the rig takes commands
            sweep.start()
        # the comparison's modules while the processes start (not before: the twin would start
        # later by their import)
        preload(*ANALYSIS)
        if "Foxglove bridge" in procs:
            procs["Foxglove bridge"].start()
            if not quiet:
                print(live_note)
        with Graph(domain_id) as g:
            # the client of the twin's parameters now: its discovery runs while the others start
            g.parameter_client("rollwing_sim")
            results = g.collect(SweepResult, "/sweep/result", qos.LATCHED)
            status = g.collect(SweepStatus, "/sweep/status", qos.STATUS)
            diagnostics = g.collect(DiagnosticArray, "/diagnostics", QoSProfile(depth=50))

            def recorder_ready() -> bool:
                check()
                return recorder_subscribed(g, TWIN_TOPICS)

            if "gearing node" in procs:
                # the gearing node once the recorder listens to the twin, the sweep after it (its
                # first point is geared)
                if not g.spin_until(recorder_ready, TWIN_START_TIMEOUT):
                    raise ExperimentFailed(
                        f"the recorder did not subscribe to the twin within "
                        f"{TWIN_START_TIMEOUT:.0f} s"
                    )
                procs["gearing node"].start()

                def gearing_ready() -> bool:
                    check()
                    return g.node.count_publishers("/surfaces/command") >= 1

                if not g.spin_until(gearing_ready, 30.0):
                    raise ExperimentFailed("the gearing node did not come up within 30 s")
                sweep.start()

            # The sweep begins (its first status comes with its first point) once the rig answers
            # and the recorder listens to the twin's topics and to its own (wait_for_recorder):
            # nothing else to wait for here, where the graph is seen later still. A twin let
            # loose before would run sim seconds by the dozen while the sweep looks for the rig;
            # let loose now, it keeps real time until it takes commands (SimNode.pace_scale).
            def sweep_started() -> bool:
                check()
                return bool(status)

            if not g.spin_until(sweep_started, TWIN_START_TIMEOUT + SWEEP_START_TIMEOUT):
                raise ExperimentFailed(
                    f"the sweep did not begin within {TWIN_START_TIMEOUT + SWEEP_START_TIMEOUT:.0f}"
                    f" s: {start_stage(g)}"
                )
            set_time_scale(g, 0.0)
            preload(plotting=True)  # (for the figure after the run)
            last = ""
            progress = Progress(total=len(prof.points()))
            while not results:
                check()
                if time.monotonic() - t0 > timeout:
                    raise ExperimentFailed(f"no sweep result after {timeout:.0f} s")
                g.spin_until(lambda: bool(results), 0.5)
                if status and not quiet:
                    line = progress_line(status[-1], progress, prof.name, time.monotonic() - t0)
                    if line != last:
                        print(line, end="", flush=True)
                        last = line
            if not quiet:
                print()
            # the latched messages must be in the bag before their publishers stop
            latched = ["/sweep/result"] + (["/gearing/schedule"] if "gearing node" in procs else [])
            wait_until_recorded(g, diagnostics, latched, check, 30.0)
    finally:
        # the others at once (their stops take a few tenths of a second each), then the
        # recorder, which finalises the bag with everything they published
        stop_together([p for name, p in procs.items() if name != "recorder"])
        rec.stop()
    if rec.proc is not None and rec.proc.returncode not in (0, None):
        raise ExperimentFailed(
            f"the recorder failed (code {rec.proc.returncode}):\n{rec.log()[-2000:]}"
        )
    return bag_dir


#: The twin's topics the recorder must hold before the sweep begins.
TWIN_TOPICS = ("/r30a", "/r30a/block", "/tunnel/state")


def recorder_subscribed(g: Graph, topics: tuple[str, ...]) -> bool:
    """The recorder subscribes to each of ``topics`` (as this graph sees it)."""
    return all(subscribes(g.node, t, RECORDER) for t in topics)


def start_stage(g: Graph) -> str:
    """What the start of a run still waits for, as this graph sees it (for a timeout's message)."""
    if g.node.count_publishers("/r30a") == 0:
        return "the twin has not come up (nothing publishes /r30a)"
    if not recorder_subscribed(g, TWIN_TOPICS):
        return "the recorder has not subscribed to the twin's topics"
    if g.node.count_publishers("/sweep/status") == 0:
        return "the sweep controller has not come up (nothing publishes /sweep/status)"
    if not recorder_subscribed(g, ("/sweep/status", "/sweep/result")):
        return "the recorder has not subscribed to the sweep's topics"
    return (
        "the sweep waits for the rig (its commands, claim and spring services, and safety "
        "status): see its log"
    )


def progress_line(s: Any, progress: Progress, name: str, elapsed: float) -> str:
    """The experiment's progress line from a SweepStatus: phase, points done and the time left,
    airspeed and roll rate (paper sign)."""
    progress.update(int(s.point_index), time.monotonic())
    return (
        f"\r[{elapsed:5.1f} s] {name}: {s.phase:<9} point {s.point_index + 1:3d} "
        f"({progress.text()}) U = {s.airspeed:5.2f} m/s (set {s.airspeed_setpoint:5.2f}) "
        f"p = {-s.roll_rate:+7.3f} rad/s   "
    )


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
    refused = g.set_parameters("rollwing_sim", {"time_scale": scale})
    if refused:
        raise ExperimentFailed(f"the sim node refused time_scale: {'; '.join(refused)}")


def sim_parameters(assignments: list[str], params_file: Path | None) -> dict[str, Any]:
    """The sim node's parameters: a params file's (checked as the node checks them) under the
    NAME:=VALUE assignments; ValueError names a bad one."""
    given = {}
    if params_file is not None:
        given = read_params_file(params_file)
        rig_params.check_overrides(given, str(params_file))
    assigned = parse_assignments(assignments)
    # a mistyped name is refused here, before any process or bag (as the node would, later)
    rig_params.check_overrides(assigned, "--sim-param")
    return {**given, **assigned}


def gearing_parameters(mode: str | None, assignments: list[str]) -> dict[str, Any] | None:
    """The gearing node's parameters (``--gearing MODE``, ``--gearing-param NAME:=VALUE``), or
    None when no mode is given (no gearing node)."""
    return None if mode is None else {"mode": mode, **parse_assignments(assignments)}
