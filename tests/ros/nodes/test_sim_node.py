"""The sim node over a real DDS graph: separate process, private domain, localhost discovery."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest
from rclpy.qos import QoSProfile
from rollwing_msgs.srv import ClaimControl
from std_msgs.msg import String
from std_srvs.srv import Trigger

from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.aeroelastic.steady import SteadyAeroelastic
from rollwing_ros.interfaces.rig_description import RigDescription
from rollwing_ros.interfaces.stamps import header_seconds, to_seconds
from rollwing_ros.rig.rig import calibrated_friction
from rollwing_ros.rig.twin_config import twin_from_dict
from rollwing_ros.ros.plumbing import qos
from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec

pytestmark = pytest.mark.ros

FAST = {"tunnel.max_rate": 10.0, "tunnel.time_constant": 0.2}
#: Sim time as fast as possible, the R30A per sample (tests/ros/plumbing/test_flow.py has the blocks).
SIM_TIME = {"own_clock": True, "time_scale": 0.0, "r30a_stream": "samples"}
#: These tests hold a setpoint with one command: no command lease (tests/ros/nodes/test_safety.py has
#: the watchdog).
NO_WATCHDOG = {"safety.command_timeout": 0.0}

#: Wall s from launch to the first R30A sample a subscriber gets. Its source: the twin's start
#: measured by scripts/bench/bench_twin.py, 1.24 s on the idle machine and 2.91 s on a loaded day
#: (docs/benchmarks/bench_twin.txt), i.e. up to 2.35 times slower under load; allowed 3 times
#: the idle figure (3.7 s), plus discovery of the twin by this test's participant (0.34 s at most
#: with the project's profile, rollwing_ros.ros.plumbing.discovery). A twin that waited for its duplicate
#: check's 6 s cap (DUPLICATE_WAIT) before publishing, or rebuilt its kernels (17 s), fails it.
FIRST_SAMPLE_BOUND = 3.0 * 1.24 + 0.34 + 0.44  # 4.5 s
#: The least sim-time speed-up at time_scale 0 with the per-sample stream. Source: the twin runs
#: 77-120 times real time in the main job (README) with blocks; per sample each message costs
#: about 50 us of the twin's CPU (rollwing_ros.ros.nodes.sim_node, FAST_CHUNK), 1000 per sim second,
#: so about 20 times real time on a whole core, and at least a third of that on a loaded 2-core
#: machine shared by three suites and this test's own subscriber. A twin kept at real time (the
#: fault: pace_scale stuck at 1) measures at most (20 s + one 0.25 s chunk) / 20 s = 1.0125.
MIN_SPEEDUP = 3.0
#: The reliable stream's budget (max_reliable_rate, R30A messages per wall second) and what its
#: mechanism lets through by construction. After each chunk sim_node.run sleeps until the
#: messages published since its count began match BUDGET x the wall time since (sim_node._pace);
#: a twin found behind that starts the count again from now rather than catching up (slack 0).
#: So each chunk starts no earlier than the one before allows, and between any two points of the
#: loop at most BUDGET x the wall time between them + one chunk go out. The test reads those
#: points from the twin itself: each /diagnostics carries its count ("r30a_published") at its own
#: clock ("wall_clock_s"), taken between a chunk and the pacing. A chunk at time_scale 0 is
#: FAST_CHUNK = 0.25 s of sim time, which Rig.advance passes by less than one aerodynamic step (at
#: most one sample period): at most 251 samples, a message each. The old check counted at a
#: subscriber over 3 s, which also counts the backlog it had at the window's start; its derived
#: 8 % (2,167/s) was exceeded once: 2,186/s, 558 messages over BUDGET x 3 s, one chunk and about
#: 300 more, the size of the burst the twin made when its real-time start ended (see STALL).
BUDGET = 2000.0
CHUNK_MESSAGES = 251
#: Wall s the twin is stopped (SIGSTOP) mid-run, as a loaded machine may stall it. The fault this
#: finds: a twin that made up a lag of less than a second with a burst (slack 1 s, as the
#: time_scale pacing has, where sim time should keep up with the wall) sends (STALL - a chunk's
#: 0.125 s of sleep) x BUDGET >= 750 messages over BUDGET x wall time after the stall, and when
#: its real-time start ends (SimNode.pace_scale 1 -> 0: the count it goes on with is at real
#: time, half the budget) half that start's length x BUDGET, a few hundred.
STALL = 0.5


def start_sim(
    tmp_path: Path, domain: int, params: dict | None = None, params_file: str | None = None
) -> NodeProcess:
    return NodeProcess(
        NodeSpec(
            "rollwing_ros.sim_node",
            parameters={**NO_WATCHDOG, **(params or {})},
            params_file=params_file,
        ),
        domain_id=domain,
        log_path=str(tmp_path / f"sim_{domain}.log"),
    ).start()


def msgs():
    from rollwing_msgs.msg import R30AChannel, SurfaceCommand, TunnelCommand, TunnelState, WingState

    return R30AChannel, SurfaceCommand, TunnelCommand, TunnelState, WingState


def command(g: Graph, topic: str, msg) -> None:
    g.send(topic, msg)


sim_time = header_seconds


def expected_roll_rate(u: float) -> float:
    """The aeroelastic model's steady roll rate (rad/s, REP 103) with the twin's sliding friction."""
    cfg = load_config("experimental_rig")
    twin = twin_from_dict(cfg.extra["twin"])
    steady = SteadyAeroelastic(cfg.build_lattice(), cfg.elastic_axis)
    sliding = calibrated_friction(steady, cfg, twin).sliding
    # The paper's roll equation is for one wing: its M_d is half the total friction.
    s = steady.solve(cfg.lam(u), cfg.eta_te, 0.0, sliding / (2 * cfg.dynamic_pressure_scale(u)))
    return -float(s.p_bar[0]) * u / cfg.chord


def test_publishes_within_its_start_bound_and_takes_commands(tmp_path: Path) -> None:
    R30AChannel, _, TunnelCommand, TunnelState, _ = msgs()
    domain = fresh_domain_id()
    t0 = time.monotonic()
    sim = start_sim(tmp_path, domain)
    try:
        with Graph(domain) as g:
            r30a = g.collect(R30AChannel, "/r30a")
            tunnel = g.collect(TunnelState, "/tunnel/state")
            assert g.spin_until(lambda: len(r30a) > 0, 10.0), sim.log()
            first = time.monotonic() - t0
            # (the 2 s target is bench_twin's idle figure; this bound allows a loaded machine)
            assert first < FIRST_SAMPLE_BOUND, f"first R30A sample {first:.2f} s after launch"
            command(g, "/tunnel/command", TunnelCommand(airspeed_setpoint=5.0))
            assert g.spin_until(lambda: tunnel and tunnel[-1].airspeed > 0.5, 10.0)
            assert tunnel[-1].airspeed_setpoint == 5.0
            assert r30a[-1].header.frame_id == "r30a"
            # The state at the sim time the command took effect, before the rig moved on: the
            # first state with the new setpoint still has the old airspeed (0).
            applied = next(m for m in tunnel if m.airspeed_setpoint == 5.0)
            assert applied.airspeed == 0.0
            # What the twin is, latched (a later subscriber gets it too)
            desc = g.collect(String, "/rig/description", qos.LATCHED)
            assert g.spin_until(lambda: desc, 10.0)
            d = RigDescription.from_yaml(desc[0].data)
            assert (d.config, d.seed) == ("experimental_rig", 0)
            assert d.parameters["safety.command_timeout"] == 0.0
            assert d.parameters["torsional_stiffness"] == pytest.approx(0.032 * 9.80665)
            # every stamp is origin + k / rate (the subscriber may have missed the first ones)
            period = 1.0 / d.parameters["r30a.sample_rate"]
            k = np.array([(sim_time(m) - d.origin) / period for m in r30a[:50]])
            assert np.all(k >= 0.5) and np.max(np.abs(k - np.round(k))) < 0.01, k[:5]
    finally:
        sim.stop()
    print(f"\nfirst R30A sample {first:.2f} s after launch")


def test_keeps_real_time_until_it_takes_commands(tmp_path: Path) -> None:
    """At time_scale 0 the twin keeps real time while it looks for an older twin (it takes no
    commands yet: SimNode.pace_scale), so that a controller's first commands take effect near the
    start of sim time (its claim would lapse otherwise), then runs as fast as it can."""
    import re

    from rosgraph_msgs.msg import Clock

    from rollwing_ros.ros.nodes.sim_node import DUPLICATE_CHECK

    domain = fresh_domain_id()
    sim = start_sim(tmp_path, domain, SIM_TIME)
    try:
        with Graph(domain) as g:
            clock = g.collect(Clock, "/clock", QoSProfile(depth=100))
            assert g.spin_until(lambda: "taking commands" in sim.log(), 30.0), sim.log()
            taken = re.search(r"taking commands from sim time ([\d.]+) s", sim.log())
            assert taken is not None, sim.log()
            # the search counts from the node's creation, so it ends within DUPLICATE_CHECK s of
            # wall time of the loop's start: as many of sim time at most in real time
            assert float(taken.group(1)) <= DUPLICATE_CHECK + 0.1, sim.log()
            assert g.spin_until(lambda: clock and to_seconds(clock[-1].clock) > 30.0, 10.0)
    finally:
        sim.stop()


def test_steady_roll_rate_stick_slip_and_sim_time(tmp_path: Path) -> None:
    R30AChannel, _, TunnelCommand, TunnelState, WingState = msgs()
    from rosgraph_msgs.msg import Clock

    domain = fresh_domain_id()
    sim = start_sim(tmp_path, domain, {**SIM_TIME, **FAST})
    try:
        with Graph(domain) as g:
            r30a = g.collect(R30AChannel, "/r30a")
            wing = g.collect(WingState, "/wing/state")
            tunnel = g.collect(TunnelState, "/tunnel/state")
            clock = g.collect(Clock, "/clock", 10)
            assert g.spin_until(lambda: len(r30a) > 0 and len(clock) > 0, 10.0), sim.log()
            # Stuck below the breakaway speed (10.3 m/s at r = 0) ...
            command(g, "/tunnel/command", TunnelCommand(airspeed_setpoint=9.0))
            t_cmd = sim_time(r30a[-1])
            assert g.spin_until(lambda: sim_time(r30a[-1]) > t_cmd + 8.0, 30.0)
            assert wing[-1].regime == WingState.REGIME_STUCK
            assert abs(wing[-1].roll_rate) == 0.0
            assert max(abs(m.roll_rate) for m in r30a[-500:]) < 0.05
            # ... rolling above it; measure the speed-up of sim time over wall time meanwhile.
            command(g, "/tunnel/command", TunnelCommand(airspeed_setpoint=15.0))
            w0 = time.monotonic()

            def applied() -> list:
                return [m for m in tunnel if m.airspeed_setpoint == 15.0]

            # the sim time at which the twin applied it (our own samples may lag behind the twin)
            assert g.spin_until(lambda: bool(applied()), 30.0)
            t_cmd = sim_time(applied()[0])
            assert g.spin_until(lambda: sim_time(r30a[-1]) > t_cmd + 20.0, 60.0)
            speedup = (sim_time(r30a[-1]) - t_cmd) / (time.monotonic() - w0)
            assert wing[-1].regime == WingState.REGIME_ROLLING
            tail = [m for m in r30a if sim_time(m) > t_cmd + 16.0]
            measured = float(np.mean([m.roll_rate for m in tail]))
            expected = expected_roll_rate(15.0)
            assert measured == pytest.approx(expected, rel=0.01)
            # /clock drives the stamps: sim time from zero (not the wall epoch), monotonic, 1 kHz.
            stamps = np.array([sim_time(m) for m in r30a])
            assert stamps[-1] < 1e4 < time.time()
            assert np.all(np.diff(stamps) > 0)
            # (best-effort sensor QoS: a busy subscriber may drop samples, never reorder them)
            assert np.min(np.diff(stamps)) == pytest.approx(1e-3, abs=2e-9)
            # The last /clock received may lag the last R30A sample when the subscriber is busy
            # (two streams, one executor), so what holds under load is that /clock carries the
            # same sim time: monotonic, and within the span of the stamps received.
            c = np.array([to_seconds(m.clock) for m in clock])
            assert np.all(np.diff(c) >= 0.0)
            assert stamps[0] - 0.5 < c[-1] < stamps[-1] + 0.5
    finally:
        sim.stop()
    print(
        f"\nsim-time speed-up {speedup:.1f}x; roll rate {measured:.4f} vs model {expected:.4f} rad/s"
    )
    # Speed is measured by scripts/bench/bench_twin.py (docs/benchmarks/bench_twin.txt); this
    # bound (MIN_SPEEDUP) is what a loaded machine still gives and real-time pacing cannot.
    assert speedup > MIN_SPEEDUP


def test_bad_commands_rejected_counted_and_twin_keeps_publishing(tmp_path: Path) -> None:
    R30AChannel, SurfaceCommand, TunnelCommand, _, WingState = msgs()
    from diagnostic_msgs.msg import DiagnosticArray
    from rcl_interfaces.msg import Parameter as ParamMsg
    from rcl_interfaces.msg import ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters

    domain = fresh_domain_id()
    sim = start_sim(tmp_path, domain, {**SIM_TIME, "diagnostics_rate": 5.0})
    try:
        with Graph(domain) as g:
            r30a = g.collect(R30AChannel, "/r30a")
            wing = g.collect(WingState, "/wing/state")
            diag = g.collect(DiagnosticArray, "/diagnostics", 10)
            assert g.spin_until(lambda: len(wing) > 0, 10.0), sim.log()
            for v in (math.nan, -1.0, 1000.0, math.inf):
                command(g, "/tunnel/command", TunnelCommand(airspeed_setpoint=v))
            for te, le in ((math.nan, 0.0), (0.0, 1.0), (-0.5, 0.0)):
                command(g, "/surfaces/command", SurfaceCommand(eta_te=te, eta_le=le))
            command(g, "/surfaces/command", SurfaceCommand(eta_te=0.1, eta_le=-0.05))
            bad = ParamMsg(
                name="time_scale",
                value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=-2.0),
            )
            res = g.call(
                SetParameters,
                "/rollwing_sim/set_parameters",
                SetParameters.Request(parameters=[bad]),
            )
            assert not res.results[0].successful  # outside the declared range: rclpy refuses it
            bad = ParamMsg(
                name="friction.sliding_moment",
                value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=0.5),
            )
            res = g.call(
                SetParameters,
                "/rollwing_sim/set_parameters",
                SetParameters.Request(parameters=[bad]),
            )
            assert not res.results[0].successful and "sliding <= breakaway" in res.results[0].reason

            def counts() -> dict[str, str]:
                return {kv.key: kv.value for kv in diag[-1].status[0].values} if diag else {}

            assert g.spin_until(
                lambda: (
                    counts().get("rejected_tunnel") == "4"
                    and counts().get("rejected_surfaces") == "3"
                    and counts().get("rejected_parameters") == "2"  # rclpy's refusal counted too
                ),
                20.0,
            ), counts()
            n = len(r30a)
            assert g.spin_until(lambda: len(r30a) > n + 100, 10.0)
            assert all(math.isfinite(m.roll_rate) for m in r30a)
            assert g.spin_until(lambda: wing[-1].eta_te == pytest.approx(0.1), 10.0)
            assert wing[-1].eta_le == pytest.approx(-0.05)
            assert diag[-1].status[0].level == diag[-1].status[0].WARN
            log = sim.log()
    finally:
        sim.stop()
    assert "rejected tunnel command: airspeed setpoint nan is not finite" in log
    assert "beyond the +-20.0 deg limit" in log


def test_divergence_trips_the_emergency_stop_and_is_reported_not_streamed(tmp_path: Path) -> None:
    _, _, TunnelCommand, _, WingState = msgs()
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

    cfg = load_config("experimental_rig")
    steady = SteadyAeroelastic(cfg.build_lattice(), cfg.elastic_axis)
    # A spring so soft that the held wing diverges at 10 m/s (lambda_D is non-dimensional).
    k = cfg.dynamic_pressure_scale(10.0) / steady.divergence_lambda(rolling=False)
    domain = fresh_domain_id()
    sim = start_sim(
        tmp_path,
        domain,
        {
            **SIM_TIME,
            **FAST,
            "torsional_stiffness": k,
            "friction.breakaway_moment": 1.0,
            "friction.sliding_moment": 0.5,
            "diagnostics_rate": 5.0,
            "safety.trip_twist": 1.5,  # let the divergence trip, not the twist before it
        },
    )
    try:
        with Graph(domain) as g:
            wing = g.collect(WingState, "/wing/state")
            diag = g.collect(DiagnosticArray, "/diagnostics", 10)
            assert g.spin_until(lambda: len(wing) > 0, 10.0), sim.log()
            command(g, "/tunnel/command", TunnelCommand(airspeed_setpoint=12.0))
            assert g.spin_until(lambda: wing[-1].regime == WingState.REGIME_DIVERGED, 30.0)
            assert g.spin_until(
                lambda: diag and diag[-1].status[0].level == DiagnosticStatus.ERROR, 10.0
            )
            assert all(math.isfinite(w.twist) and math.isfinite(w.roll_rate) for w in wing)
            held = [w.twist for w in wing if w.regime == WingState.REGIME_DIVERGED]
            assert len(held) >= 1 and max(held) == min(held)  # state held, not integrated onwards
            # The divergence tripped the emergency stop: the fan runs down by itself ...
            assert "torsional divergence" in diag[-1].status[0].message
            assert g.spin_until(lambda: wing[-1].airspeed < 0.5, 30.0)
            assert wing[-1].regime != WingState.REGIME_DIVERGED
            # ... and stays stopped, commands refused with the reason, until it is reset.
            command(g, "/tunnel/command", TunnelCommand(airspeed_setpoint=5.0))
            g.spin_for(1.0)
            assert wing[-1].airspeed < 0.5
            assert g.call(Trigger, "/tunnel/reset", Trigger.Request()).success
            # the reset restarts nothing (issue 26): an unclaimed command is refused, and only a
            # controller that claims after the reset is obeyed
            command(g, "/tunnel/command", TunnelCommand(airspeed_setpoint=5.0))
            g.spin_for(1.0)
            assert wing[-1].airspeed < 0.5
            claim = ClaimControl.Request(controller="operator", tunnel=True, lease=60.0)
            assert g.call(ClaimControl, "/tunnel/claim", claim).success
            command(
                g, "/tunnel/command", TunnelCommand(airspeed_setpoint=5.0, controller="operator")
            )
            assert g.spin_until(lambda: wing[-1].airspeed > 4.0, 30.0)
            log = sim.log()
    finally:
        sim.stop()
    assert "EMERGENCY STOP: trip: torsional divergence at U" in log
    assert "rejected tunnel command: emergency stop" in log
    assert "has not claimed the tunnel since the emergency stop was reset" in log


def test_services_reset_and_lock_spring_and_params_file(tmp_path: Path) -> None:
    R30AChannel, _, TunnelCommand, _, WingState = msgs()
    from std_srvs.srv import SetBool

    # the params file as python -m rollwing_ros.calibrate writes it, taken as it is
    from rollwing_ros.calibration.output import params_yaml

    calibrated = {
        "torsional_stiffness": 0.27,
        "friction.breakaway_moment": 0.0055,
        "friction.sliding_moment": 0.002,
        "effectiveness.trailing_edge": 0.9,
        "effectiveness.leading_edge": 1.2,
        "elastic_axis": 0.26,
    }
    params = tmp_path / "calibration.yaml"
    params.write_text(params_yaml(calibrated, "experimental_rig", "calibrated"))
    domain = fresh_domain_id()
    rates = {"r30a.sample_rate": 500.0, "state_rate": 50.0}
    sim = start_sim(tmp_path, domain, {**SIM_TIME, **FAST, **rates}, params_file=str(params))
    try:
        with Graph(domain) as g:
            r30a = g.collect(R30AChannel, "/r30a")
            wing = g.collect(WingState, "/wing/state")
            desc = g.collect(String, "/rig/description", qos.LATCHED)
            # a new configuration: the twin computes its modal basis first (seconds)
            assert g.spin_until(lambda: len(r30a) > 50 and desc, 60.0), sim.log()
            got = RigDescription.from_yaml(desc[0].data).parameters
            assert {k: got[k] for k in calibrated} == calibrated
            stamps = np.array([sim_time(m) for m in r30a[-40:]])
            assert np.min(np.diff(stamps)) == pytest.approx(2e-3, abs=2e-9)
            command(g, "/tunnel/command", TunnelCommand(airspeed_setpoint=15.0))
            assert g.spin_until(lambda: wing and wing[-1].twist < -0.005, 30.0)
            assert g.call(SetBool, "/sim/lock_spring", SetBool.Request(data=True)).success
            assert g.spin_until(lambda: wing[-1].spring_locked and wing[-1].twist == 0.0, 10.0)
            assert g.call(Trigger, "/sim/reset", Trigger.Request()).success
            assert g.spin_until(
                lambda: wing[-1].airspeed == 0.0 and wing[-1].roll_rate == 0.0, 10.0
            )
    finally:
        sim.stop()


def test_reliable_streams_are_paced_to_max_reliable_rate(tmp_path: Path) -> None:
    """As fast as possible with reliable sensors, the R30A stream stays within its budget over
    every window between two of the twin's /diagnostics (10 a second, over about 4 s, a stall of
    STALL s in the middle), to within one chunk (CHUNK_MESSAGES), so that a reader can take every
    message (the recorder's lossless test runs at the default). A twin that ignored the budget,
    or made up for a stall or its real-time start with a burst, sends thousands over."""
    import signal

    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.qos import ReliabilityPolicy

    R30AChannel, *_ = msgs()
    from rollwing_ros.ros.plumbing.qos import SENSOR_RELIABLE

    domain = fresh_domain_id()
    sim = start_sim(
        tmp_path,
        domain,
        {
            **SIM_TIME,
            "reliable_sensors": True,
            "max_reliable_rate": BUDGET,
            "diagnostics_rate": 10.0,
        },
    )
    counts: list[tuple[float, int]] = []  # (the twin's wall clock, R30A messages published)

    def count(arr: DiagnosticArray) -> None:
        kv = {v.key: v.value for v in arr.status[0].values}
        if kv["taking_commands"] == "true":  # as fast as possible (before: real time)
            counts.append((float(kv["wall_clock_s"]), int(kv["r30a_published"])))

    try:
        with Graph(domain) as g:
            got = g.collect(R30AChannel, "/r30a", SENSOR_RELIABLE)
            g.node.create_subscription(DiagnosticArray, "/diagnostics", count, 10)
            assert g.spin_until(lambda: len(got) > 0 and counts, 20.0), sim.log()
            # reliable_sensors makes every sensor stream reliable, /tunnel/state included
            for topic in ("/r30a", "/r30a/block", "/tunnel/state", "/wing/state"):
                offered = g.node.get_publishers_info_by_topic(topic)
                assert offered and all(
                    p.qos_profile.reliability == ReliabilityPolicy.RELIABLE for p in offered
                ), topic
            g.spin_for(2.0)
            assert sim.proc is not None
            sim.proc.send_signal(signal.SIGSTOP)
            try:
                time.sleep(STALL)
            finally:
                sim.proc.send_signal(signal.SIGCONT)
            g.spin_for(2.0)
    finally:
        sim.stop()
    wall = np.array([w for w, _ in counts])
    sent = np.array([n for _, n in counts], dtype=float)
    # every pair of statuses i < j: published between them minus BUDGET x the wall time between
    over = (sent[None, :] - sent[:, None]) - BUDGET * (wall[None, :] - wall[:, None])
    worst = float(np.max(over[np.triu_indices(len(counts), k=1)]))
    rate = (sent[-1] - sent[0]) / (wall[-1] - wall[0])
    print(
        f"\nreliable R30A stream: {rate:.0f} messages/s over {wall[-1] - wall[0]:.1f} s (budget "
        f"{BUDGET:g}); most over budget x wall time between two statuses: {worst:.0f} messages "
        f"(bound {CHUNK_MESSAGES})"
    )
    assert len(counts) >= 20, counts  # 10 a second for over 4 s
    assert worst <= CHUNK_MESSAGES, worst
    # and moving: a twin held far under its budget would not test it (and the subscriber has it)
    assert rate > 0.5 * BUDGET and len(got) > BUDGET


def test_interrupted_while_building_stops_without_a_traceback(tmp_path: Path) -> None:
    """SIGINT as soon as the node is on the graph: the twin is most likely still building its
    rig (about a second before its first topic) and says so in one line instead of a
    KeyboardInterrupt traceback; if discovery was slower than the build, it stops cleanly from
    its loop. Either way no traceback (a supervisor that gives up on a start stops its nodes so).
    tests/ros/plumbing/test_runner.py has the start-up path itself, without the race."""
    domain = fresh_domain_id()
    sim = start_sim(tmp_path, domain)
    with Graph(domain) as g:
        assert g.spin_until(lambda: "rollwing_sim" in g.node.get_node_names(), 60.0)
        sim.interrupt()
        code = sim.stop(10.0, interrupted=True)
    log = sim.log()
    assert "Traceback" not in log, log
    assert code in (0, 130), log
    if code == 130:
        assert "rollwing_sim: interrupted while starting" in log, log
