"""The tunnel protects itself, over a real ROS 2 graph (separate processes, private domains):
watchdog, emergency stop, claims, one twin to a domain, every command accounted for, parameters
that tell the truth, supervision, and SROS2 said honestly."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rollwing_msgs.msg import SafetyStatus, TunnelCommand, TunnelState
from rollwing_msgs.srv import ClaimControl

from rollwing_ros.interfaces.stamps import header_seconds
from rollwing_ros.ros.jobs.command_tool import KEEPALIVE
from rollwing_ros.ros.nodes.recorder import LINGER
from rollwing_ros.ros.plumbing import qos
from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec, ros_env
from rollwing_ros.ros.plumbing.supervision import supervised_processes

pytestmark = pytest.mark.ros

#: A quick tunnel (10 m/s^2, 0.2 s lag) in real time: faults play out in seconds.
QUICK_TUNNEL = {"tunnel.max_rate": 10.0, "tunnel.time_constant": 0.2}


def start_sim(tmp_path: Path, domain: int, name: str = "sim", **params: object) -> NodeProcess:
    return NodeProcess(
        NodeSpec("rollwing_ros.sim_node", parameters={**QUICK_TUNNEL, **params}),
        domain_id=domain,
        log_path=str(tmp_path / f"{name}.log"),
    ).start()


def tool(domain: int, *args: str, timeout: float = 60.0) -> subprocess.CompletedProcess[str]:
    """The manual command tool, as a user runs it."""
    return subprocess.run(
        [sys.executable, "-m", "rollwing_ros.command", *args],
        env=ros_env(domain),
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def holding(domain: int, *args: str) -> subprocess.Popen[str]:
    """The manual command tool holding a command, in the background."""
    return subprocess.Popen(
        [sys.executable, "-m", "rollwing_ros.command", *args],
        env=ros_env(domain),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )


def watch(g: Graph) -> tuple[list[TunnelState], list[SafetyStatus]]:
    return g.collect(TunnelState, "/tunnel/state"), g.collect(
        SafetyStatus, "/safety/status", qos.LATCHED
    )


def run_down_time(u0: float, rate: float, tau: float, at_rest: float = 0.1) -> float:
    """Seconds for the tunnel to run down from ``u0`` to ``at_rest`` m/s with the setpoint at 0,
    by the tunnel's law (rollwing_ros/rig/tunnel_law.py: a first-order lag of time constant tau,
    its slope limited to rate): du/dt = -min(u / tau, rate), so the slope limit holds down to
    u = rate tau, and the lag decays the rest, u = rate tau exp(-t / tau)."""
    knee = rate * tau
    return max(u0 - knee, 0.0) / rate + tau * math.log(knee / at_rest)


def test_a_killed_controller_leaves_the_tunnel_running_down(tmp_path: Path) -> None:
    domain = fresh_domain_id()
    sim = start_sim(tmp_path, domain)
    ctl = None
    try:
        with Graph(domain) as g:
            tunnel, status = watch(g)
            assert g.spin_until(lambda: bool(status), 20.0), sim.log()
            ctl = holding(domain, "--name", "ctl", "tunnel", "25")
            assert g.spin_until(lambda: tunnel and tunnel[-1].airspeed > 24.5, 30.0), sim.log()
            assert status[-1].tunnel_owner == "ctl"
            os.kill(ctl.pid, signal.SIGKILL)
            t_kill = header_seconds(tunnel[-1])  # the twin's time (it lags the wall when busy)
            # lease 2 s, then the run-down from 25 m/s at 10 m/s^2 through a 0.2 s lag; the wall
            # deadline only keeps a broken twin from hanging the test
            assert g.spin_until(lambda: tunnel[-1].airspeed < 0.1, 60.0), sim.log()
            at_rest = next(m for m in tunnel if header_seconds(m) > t_kill and m.airspeed < 0.1)
            t_safe = header_seconds(at_rest) - t_kill
            assert status[-1].state == SafetyStatus.STATE_WATCHDOG
            assert "no fresh tunnel command for 2 s" in status[-1].reason
            assert status[-1].watchdog_events == 1 and status[-1].tunnel_owner == ""
    finally:
        if ctl is not None:
            ctl.kill()
        sim.stop()
    print(f"\nkilled controller at 25 m/s: tunnel at rest {t_safe:.2f} s of the twin's time later")
    # The lease (2 s) runs from the last command the twin applied, which the tool sent at most
    # KEEPALIVE (0.5 s) before the kill; then the run-down from 24.5-25 m/s at 10 m/s^2 through
    # the 0.2 s lag (2.85-2.90 s). SLACK: a state period (20 ms), the delivery of the last state
    # before the kill, and the tool's own wake-up being late under load.
    lease, slack = 2.0, 0.2
    rate, tau = QUICK_TUNNEL["tunnel.max_rate"], QUICK_TUNNEL["tunnel.time_constant"]
    lo = lease - KEEPALIVE - slack + run_down_time(24.5, rate, tau)
    hi = lease + run_down_time(25.0, rate, tau) + slack
    assert lo < t_safe < hi, (lo, t_safe, hi)
    assert "watchdog: no fresh tunnel command" in sim.log()


def test_emergency_stop_runs_down_rejects_commands_until_reset(tmp_path: Path) -> None:
    domain = fresh_domain_id()
    sim = start_sim(tmp_path, domain, **{"safety.estop_deceleration": 2.0})
    try:
        with Graph(domain) as g:
            tunnel, status = watch(g)
            assert g.spin_until(lambda: bool(status), 20.0), sim.log()
            held = holding(domain, "tunnel", "20", "--hold", "60")
            try:
                assert g.spin_until(lambda: tunnel and tunnel[-1].airspeed > 19.5, 30.0)
                assert "emergency stop" in tool(domain, "estop").stdout
                assert g.spin_until(lambda: status[-1].state == SafetyStatus.STATE_ESTOP, 5.0)
                assert status[-1].tunnel_owner == ""  # an emergency stop ends every claim
                tunnel.clear()
                g.spin_for(1.0)
                # the air does not stop at once: at most 2 m/s per second through the lag
                speeds = [(header_seconds(m), m.airspeed) for m in tunnel]
                assert speeds[-1][1] > 5.0 and all(m.airspeed_setpoint == 0.0 for m in tunnel)
                rate = (speeds[0][1] - speeds[-1][1]) / (speeds[-1][0] - speeds[0][0])
                assert 1.0 < rate <= 2.0 * 1.05
                refused = tool(domain, "--name", "op", "tunnel", "10", "--once")
                assert refused.returncode == 1 and "emergency stop" in refused.stderr
                early = tool(domain, "reset")
                assert early.returncode == 1 and "still running down" in early.stderr
                assert g.spin_until(lambda: tunnel[-1].airspeed < 0.3, 30.0)
                print(f"\nemergency stop from 20 m/s: run-down at {rate:.2f} m/s^2")
            finally:
                held.kill()
            assert tool(domain, "reset").returncode == 0
            again = holding(domain, "tunnel", "5", "--hold", "1")
            assert g.spin_until(lambda: tunnel[-1].airspeed_setpoint == 5.0, 20.0)
            assert again.wait(timeout=30) == 0, again.stderr.read() if again.stderr else ""
            assert status[-1].emergency_stops == 1
    finally:
        sim.stop()
    assert "EMERGENCY STOP: emergency stop service" in sim.log()


def test_resetting_an_emergency_stop_restarts_nothing(tmp_path: Path) -> None:
    """Issue 26's reproduction: a holder (``rollwing-command --name holder tunnel 20``), an
    emergency stop, the run-down, a reset. ISO 13850 / IEC 60204-1: resetting a stop does not
    restart the machine. The holder stopped sending at the stop and exited 1 naming it; after the
    reset the tunnel stays at rest, a command from the old holder without a new claim is rejected
    with the reason, and a new command (a new claim) is taken. (Before: the holder kept sending
    through the stop and its next command after the reset set 20 m/s again.)"""
    domain = fresh_domain_id()
    sim = start_sim(tmp_path, domain, **{"safety.estop_deceleration": 10.0})
    holder = None
    try:
        with Graph(domain) as g:
            tunnel, status = watch(g)
            assert g.spin_until(lambda: bool(status), 20.0), sim.log()
            holder = holding(domain, "--name", "holder", "tunnel", "20")
            assert g.spin_until(lambda: tunnel and tunnel[-1].airspeed > 19.5, 30.0), sim.log()
            assert status[-1].tunnel_owner == "holder" and status[-1].claim_epoch == 0
            assert tool(domain, "estop").returncode == 0
            code = holder.wait(timeout=10.0)
            said = holder.stderr.read() if holder.stderr else ""
            assert code == 1, said
            assert "emergency stop (emergency stop service (tunnel/estop))" in said, said
            assert len(said.strip().splitlines()) == 1 and "Traceback" not in said
            assert g.spin_until(lambda: tunnel[-1].airspeed < 0.3, 30.0)  # the run-down
            assert tool(domain, "reset").returncode == 0
            assert g.spin_until(lambda: status[-1].claim_epoch == 2, 5.0)
            tunnel.clear()
            g.spin_for(3.0)
            assert tunnel and all(m.airspeed_setpoint == 0.0 for m in tunnel)
            assert max(m.airspeed for m in tunnel) < 0.3
            # the old holder's next command, without a new claim: rejected, with the reason
            rejected = status[-1].commands_rejected
            g.send("/tunnel/command", TunnelCommand(airspeed_setpoint=20.0, controller="holder"))
            assert g.spin_until(lambda: status[-1].commands_rejected > rejected, 5.0)
            assert "claim the tunnel again" in status[-1].last_rejection
            g.spin_for(0.5)
            assert tunnel[-1].airspeed_setpoint == 0.0
            # a new command after the reset: a new claim, taken
            again = holding(domain, "--name", "holder", "tunnel", "5", "--hold", "1")
            assert g.spin_until(lambda: tunnel[-1].airspeed_setpoint == 5.0, 20.0)
            assert again.wait(timeout=30) == 0, again.stderr.read() if again.stderr else ""
    finally:
        if holder is not None and holder.poll() is None:
            holder.kill()
        sim.stop()
    log = sim.log()
    assert "emergency stop reset (claim epoch 2): nothing restarts" in log
    assert "has not claimed the tunnel since the emergency stop was reset" in log


def test_a_claim_shuts_out_other_controllers_until_released(tmp_path: Path) -> None:
    domain = fresh_domain_id()
    sim = start_sim(tmp_path, domain, **{"safety.command_timeout": 0.0})
    try:
        with Graph(domain) as g:
            tunnel, status = watch(g)
            assert g.spin_until(lambda: bool(status), 20.0), sim.log()
            claim = ClaimControl.Request(controller="sweep", tunnel=True, lease=60.0)
            assert g.call(ClaimControl, "/tunnel/claim", claim).success
            g.send("/tunnel/command", TunnelCommand(airspeed_setpoint=12.0, controller="sweep"))
            g.send("/tunnel/command", TunnelCommand(airspeed_setpoint=30.0, controller="intruder"))
            g.send("/tunnel/command", TunnelCommand(airspeed_setpoint=30.0))
            assert g.spin_until(lambda: status[-1].commands_rejected == 2, 10.0)
            assert "claimed by 'sweep', not by" in status[-1].last_rejection
            assert status[-1].tunnel_owner == "sweep"
            g.spin_for(1.0)
            assert tunnel[-1].airspeed_setpoint == 12.0
            other = ClaimControl.Request(controller="intruder", tunnel=True)
            resp = g.call(ClaimControl, "/tunnel/claim", other)
            assert not resp.success and resp.tunnel_owner == "sweep"
            release = ClaimControl.Request(controller="sweep", tunnel=True, release=True)
            assert g.call(ClaimControl, "/tunnel/claim", release).success
            g.send("/tunnel/command", TunnelCommand(airspeed_setpoint=8.0, controller="intruder"))
            assert g.spin_until(lambda: tunnel[-1].airspeed_setpoint == 8.0, 10.0)
    finally:
        sim.stop()


def test_a_second_twin_on_the_domain_refuses_to_run(tmp_path: Path) -> None:
    domain = fresh_domain_id()
    first = start_sim(tmp_path, domain, "first")
    try:
        with Graph(domain) as g:
            _, status = watch(g)
            assert g.spin_until(lambda: bool(status), 20.0), first.log()
        t0 = time.monotonic()
        second = subprocess.run(
            [sys.executable, "-m", "rollwing_ros.sim_node"],
            env=ros_env(domain),
            capture_output=True,
            text=True,
            timeout=60,
        )
        took = time.monotonic() - t0
        assert first.alive()
    finally:
        first.stop()
    print(f"\nsecond twin on the domain: refused after {took:.2f} s (process start included)")
    assert second.returncode == 2
    assert "another twin" in second.stderr and f"ROS_DOMAIN_ID {domain}" in second.stderr


def test_a_burst_of_ten_thousand_commands_is_fully_accounted_for(tmp_path: Path) -> None:
    """Every command the controller sends is applied, rejected or counted as dropped (a number
    missing from its sequence), from its very first: the claim says the first number, so that a
    command lost before any arrived counts too (a publisher that sees the twin's subscription may
    still be unknown to it: discovery matches each side in its own time, and what it sends then
    never arrives; before, 1-2 of such commands went uncounted)."""
    domain = fresh_domain_id()
    sim = start_sim(tmp_path, domain)
    n = 10_000
    try:
        with Graph(domain) as g:
            _, status = watch(g)
            assert g.spin_until(lambda: bool(status), 20.0), sim.log()
            pub = g.node.create_publisher(
                TunnelCommand,
                "/tunnel/command",
                QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE),
            )
            claim = ClaimControl.Request(
                controller="burst", tunnel=True, lease=600.0, first_sequence=1
            )
            assert g.spin_until(lambda: g.call(ClaimControl, "/tunnel/claim", claim).success, 20.0)
            assert g.spin_until(lambda: pub.get_subscription_count() > 0, 10.0)
            g.spin_for(1.5)  # the counts go out once a second

            def accounted() -> int:
                m = status[-1]
                return m.commands_applied + m.commands_rejected + m.commands_dropped

            before = accounted()
            t0 = time.monotonic()
            # at once: the first ones may leave before the twin knows this publisher
            for k in range(1, n + 1):  # all invalid: beyond the tunnel's top speed
                pub.publish(TunnelCommand(airspeed_setpoint=99.0, controller="burst", sequence=k))
            burst = time.monotonic() - t0
            # and one valid last command, so that a loss at the end would show as a gap too
            pub.publish(TunnelCommand(airspeed_setpoint=0.0, controller="burst", sequence=n + 1))
            assert g.spin_until(lambda: status[-1].commands_applied == 1, 30.0), status[-1]
            g.spin_for(1.5)
            m = status[-1]
            assert accounted() == before + n + 1, m
            log = sim.log()
    finally:
        sim.stop()
    print(
        f"\nburst of {n} in {burst:.2f} s: rejected {m.commands_rejected}, dropped {m.commands_dropped}"
    )
    assert burst < 5.0
    # throttled: a line a second, not ten thousand
    assert 1 <= log.count("rejected tunnel command: airspeed setpoint 99.0") < 20


def test_parameters_tell_the_truth(tmp_path: Path) -> None:
    typo = subprocess.run(
        [
            sys.executable,
            "-m",
            "rollwing_ros.sim_node",
            *NodeSpec("m", parameters={"tunnel.max_sped": 30.0}).argv(),
        ],
        env=ros_env(fresh_domain_id()),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert typo.returncode == 2
    assert "unknown parameter 'tunnel.max_sped'; did you mean 'tunnel.max_speed'?" in typo.stderr
    domain = fresh_domain_id()
    sim = start_sim(tmp_path, domain)
    try:
        with Graph(domain) as g:
            _, status = watch(g)
            assert g.spin_until(lambda: bool(status), 20.0), sim.log()
            refused = g.set_parameters("rollwing_sim", {"tunnel.max_speed": 39.0 + 61.0})
            assert refused and "only lower than the hard limit 40.0 m/s" in refused[0]
            assert "start-up only" in g.set_parameters("rollwing_sim", {"roll_inertia": -1.0})[0]
            assert g.set_parameters("rollwing_sim", {"friction.breakaway_moment": -1.0})
            assert g.set_parameters("rollwing_sim", {"tunnel.max_speed": 30.0}) == []
            assert g.set_parameters("rollwing_sim", {"safety.trip_twist": 1.0})  # read-only
            req = SetParameters.Request(
                parameters=[Parameter("time_scale", value=-5.0).to_parameter_msg()]
            )
            assert (
                not g.call(SetParameters, "/rollwing_sim/set_parameters", req).results[0].successful
            )
            assert g.spin_until(lambda: status[-1].max_speed == 30.0, 10.0)
            g.send("/tunnel/command", TunnelCommand(airspeed_setpoint=35.0))
            assert g.spin_until(
                lambda: "above the tunnel's 30.0 m/s" in status[-1].last_rejection, 10.0
            )
    finally:
        sim.stop()


def test_a_killed_experiment_leaves_no_process_and_the_tunnel_at_rest(tmp_path: Path) -> None:
    from rollwing_msgs.msg import SweepStatus

    from rollwing_ros.bag.reader import read_bag

    prof = tmp_path / "long.yaml"
    # each point held 20 s of sim time: killed on its second point (12 m/s), the run has at least
    # 80 s of sim time to go, whatever the machine's speed
    prof.write_text(
        "name: long\nup: [8, 12, 16, 20, 24]\ndown: [20, 10]\nsettle: {tolerance: 0.02, "
        "window: 1.0, dwell: 20.0, max_wait: 40.0, speed_tolerance: 0.05}\n"
    )
    domain = fresh_domain_id()
    exp = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "rollwing_ros.experiment",
            "--profile",
            str(prof),
            "--bags",
            str(tmp_path),
            "--name",
            "killed",
            "--quiet",
        ],
        env={**ros_env(), "ROS_DOMAIN_ID": str(domain)},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    bag = tmp_path / "killed"
    logs = tmp_path / ".killed_logs"
    try:
        with Graph(domain) as g:  # until the sweep is on its second point (12 m/s), twin's time
            status = g.collect(SweepStatus, "/sweep/status", QoSProfile(depth=50))
            mid_run = g.spin_until(
                lambda: exp.poll() is not None or any(m.point_index >= 2 for m in status), 120.0
            )
            assert mid_run and exp.poll() is None, f"exit {exp.poll()}"
        children = supervised_processes(exp.pid)
        assert len(children) >= 3, children
        exp.send_signal(signal.SIGKILL)
        exp.wait()
        t0 = time.monotonic()
        while supervised_processes(exp.pid) and time.monotonic() - t0 < 5.0:
            time.sleep(0.05)
        gone = time.monotonic() - t0
    finally:
        for pid in supervised_processes(exp.pid):
            os.kill(pid, signal.SIGKILL)
    print(f"\nexperiment SIGKILLed: its {len(children)} children gone after {gone:.2f} s")
    # by design the last to go is the recorder, after at most LINGER s of the twin's run-down;
    # allow 1 s more for the processes' own shutdown on a busy machine
    assert gone < LINGER + 1.0, f"children left after {gone:.1f} s"
    sim_log = (logs / "sim.log").read_text()
    assert "EMERGENCY STOP: the supervising process" in sim_log
    assert "supervisor gone: tunnel at 0.00 m/s" in sim_log
    tunnel = read_bag(bag, ["/tunnel/state"]).topic("/tunnel/state")
    assert tunnel and tunnel[-1][1].airspeed < 0.05  # the bag holds the run-down to rest


@pytest.mark.parametrize(
    "strategy,code,word", [("Enforce", 2, "error"), ("Permissive", None, "warning")]
)
def test_sros2_is_said_in_one_line(strategy: str, code: int | None, word: str) -> None:
    env = ros_env(
        fresh_domain_id(),
        {"ROS_SECURITY_ENABLE": "true", "ROS_SECURITY_STRATEGY": strategy},
    )
    proc = subprocess.Popen(
        [sys.executable, "-m", "rollwing_ros.sweep_node"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        _, err = proc.communicate(timeout=5.0)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30.0)
    lines = [ln for ln in err.splitlines() if "no security libraries" in ln]
    assert len(lines) == 1 and lines[0].startswith(f"rollwing_sweep: {word}:")
    if code is not None:
        assert proc.returncode == code
    assert "Traceback" not in err
