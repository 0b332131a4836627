"""The sweep node's configuration errors (a real process)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from rclpy.qos import QoSProfile

from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec, ros_env

pytestmark = pytest.mark.ros


@pytest.mark.parametrize("value", ["0.5", "nan", "'fast'"])
def test_sweep_node_refuses_a_bad_judge_rate(value: str) -> None:
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "rollwing_ros.sweep_node",
            *NodeSpec("rollwing_ros.sweep_node", parameters={"judge_rate": value}).argv(),
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2, proc.stderr
    assert "judge_rate" in proc.stderr and "within [1, 100000]" in proc.stderr


def _profile(tmp_path: Path, up: str = "[8.0, 10.0]") -> Path:
    prof = tmp_path / "p.yaml"
    prof.write_text(
        f"name: p\nup: {up}\ndown: [6.0]\n"
        "settle: {tolerance: 0.02, window: 1.0, dwell: 1.0, max_wait: 20.0}\n"
    )
    return prof


def test_a_plan_beyond_the_rig_is_refused_at_start(tmp_path: Path) -> None:
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "rollwing_ros.sweep_node",
            *NodeSpec(
                "rollwing_ros.sweep_node",
                parameters={"profile": str(_profile(tmp_path, "[8.0, 45.0]"))},
            ).argv(),
        ],
        capture_output=True,
        text=True,
        timeout=60,
        env=ros_env(fresh_domain_id()),
    )
    assert proc.returncode == 2, proc.stderr
    assert "up: 45.0 m/s exceeds the tunnel's top speed 40.0 m/s" in proc.stderr
    assert "Traceback" not in proc.stderr


def _run_sweep(
    tmp_path: Path, domain: int, sweep_params: dict | None = None, **sim: object
) -> tuple[NodeProcess, NodeProcess]:
    from rollwing_ros.ros.jobs.experiment import twin

    sim_p = NodeProcess(twin(dict(sim)), domain_id=domain, log_path=str(tmp_path / "sim.log"))
    sweep = NodeProcess(
        NodeSpec(
            "rollwing_ros.sweep_node",
            parameters={"profile": str(_profile(tmp_path)), **(sweep_params or {})},
        ),
        domain_id=domain,
        log_path=str(tmp_path / "sweep.log"),
    )
    return sim_p.start(), sweep


def subscribe_as_recorder(g: Graph) -> None:
    """Subscribe ``g`` to the rig's topics the sweep reads, as a recorder does (wait_for_recorder
    waits for them)."""
    from rollwing_msgs.msg import R30ABlock, R30AChannel, TunnelState, WingState

    for msg_type, topic in (
        (R30AChannel, "/r30a"),
        (R30ABlock, "/r30a/block"),
        (TunnelState, "/tunnel/state"),
        (WingState, "/wing/state"),
    ):
        g.collect(msg_type, topic)


def test_a_command_the_rig_rejects_fails_the_sweep_with_the_reason(tmp_path: Path) -> None:
    """Another controller holds the tunnel: the sweep's claim is refused, it says why in a
    'failed' status and exits 1 (it does not sweep on unheard). The sweep waits for this test's
    node as its recorder, so its first status (and everything after) reaches the test: the
    node subscribes to the rig's topics the sweep reads, as a recorder does."""
    from rollwing_msgs.msg import SurfaceCommand, SweepResult, SweepStatus, TunnelCommand
    from rollwing_msgs.srv import ClaimControl

    from rollwing_ros.ros.plumbing import qos

    domain = fresh_domain_id()
    me = {"wait_for_recorder": f"test_graph_{domain}"}
    sim, sweep = _run_sweep(tmp_path, domain, me, **{"safety.command_timeout": 0.0})
    try:
        with Graph(domain) as g:
            status = g.collect(SweepStatus, "/sweep/status", QoSProfile(depth=200))
            commands = g.collect(TunnelCommand, "/tunnel/command", qos.RELIABLE)
            g.collect(SweepResult, "/sweep/result", qos.LATCHED)
            surfaces = g.collect(SurfaceCommand, "/surfaces/command", qos.RELIABLE)
            subscribe_as_recorder(g)
            claim = ClaimControl.Request(controller="operator", tunnel=True, lease=600.0)
            assert g.spin_until(lambda: g.node.count_publishers("/safety/status") > 0, 30.0)
            assert g.spin_until(
                lambda: g.call(ClaimControl, "/tunnel/claim", claim).success, 30.0
            ), sim.log()
            sweep.start()
            assert sweep.proc is not None
            assert g.spin_until(lambda: not sweep.alive(), 60.0), sweep.log()
            g.spin_for(0.3)
        assert sweep.proc.returncode == 1, sweep.log()
        failed = [s for s in status if s.phase == "failed"]
        assert failed and "claimed by 'operator'" in failed[-1].reason, (status, sweep.log())
        assert "sweep failed" in sweep.log() and "Traceback" not in sweep.log()
        # its first command reached the recorder (here: this test), and its last ran it down
        sent = sorted(m.sequence for m in commands + surfaces)
        assert sent == list(range(1, len(sent) + 1)) and commands[-1].airspeed_setpoint == 0.0
    finally:
        sweep.stop()
        sim.stop()


def test_the_sweep_waits_for_its_recorder_to_take_the_rig_topics_it_reads(tmp_path: Path) -> None:
    """wait_for_recorder: a recorder matched on the sweep's own topics but not subscribed to the
    rig's (the R30A channel, the tunnel and wing states) holds the sweep back; once it subscribes,
    the sweep begins, so that the bag holds what the sweep judged."""
    from rollwing_msgs.msg import SurfaceCommand, SweepResult, SweepStatus, TunnelCommand

    from rollwing_ros.ros.plumbing import qos

    domain = fresh_domain_id()
    me = {"wait_for_recorder": f"test_graph_{domain}"}
    sim, sweep = _run_sweep(tmp_path, domain, me, **{"safety.command_timeout": 0.0})
    try:
        with Graph(domain) as g:
            status = g.collect(SweepStatus, "/sweep/status", qos.STATUS)
            commands = g.collect(TunnelCommand, "/tunnel/command", qos.RELIABLE)
            g.collect(SweepResult, "/sweep/result", qos.LATCHED)
            surfaces = g.collect(SurfaceCommand, "/surfaces/command", qos.RELIABLE)
            sweep.start()
            # the sweep is up and matched on its topics, the rig answers: it still waits
            assert g.spin_until(lambda: g.node.count_publishers("/sweep/status") > 0, 30.0)
            assert g.spin_until(lambda: g.node.count_publishers("/safety/status") > 0, 30.0)
            assert g.spin_until(lambda: "taking commands" in sim.log(), 30.0), sim.log()
            g.spin_for(3.0)
            assert not status and not commands and not surfaces, (status, sweep.log())
            subscribe_as_recorder(g)
            assert g.spin_until(lambda: bool(status) and bool(commands), 30.0), sweep.log()
            # (from its first command on: the surfaces, then the first point's airspeed)
            assert g.spin_until(lambda: bool(surfaces), 5.0)
            assert min(m.sequence for m in commands + surfaces) == 1
            assert commands[0].airspeed_setpoint == 8.0
    finally:
        sweep.stop()
        sim.stop()


def test_limits_in_force_are_checked_before_the_sweep_starts(tmp_path: Path) -> None:
    """The twin's top speed lowered to 9 m/s: the profile's 10 m/s point is refused before any
    command, from the limits on /safety/status."""
    domain = fresh_domain_id()
    sim, sweep = _run_sweep(tmp_path, domain, **{"tunnel.max_speed": 9.0})
    try:
        sweep.start()
        assert sweep.proc is not None
        assert sweep.proc.wait(timeout=90) == 1, sweep.log()
        assert "10.0 m/s exceeds the tunnel's top speed 9.0 m/s" in sweep.log()
        assert "claims the tunnel" not in sim.log()
    finally:
        sweep.stop()
        sim.stop()


def test_a_command_rejected_mid_run_fails_the_sweep(tmp_path: Path) -> None:
    """The operator lowers the top speed to 9 m/s while the sweep holds 8 m/s: its 10 m/s command
    is rejected and the sweep fails with the rig's reason (exit 1), the tunnel run down."""
    domain = fresh_domain_id()
    # twice real time: the 8 m/s point settles in about 7 s of wall time instead of 13 (time
    # enough to lower the top speed first on a loaded machine)
    sim, sweep = _run_sweep(tmp_path, domain, time_scale=2.0)
    try:
        with Graph(domain) as g:
            sweep.start()
            assert sweep.proc is not None
            assert g.spin_until(lambda: "claims the tunnel" in sim.log(), 60.0), sweep.log()
            assert g.set_parameters("rollwing_sim", {"tunnel.max_speed": 9.0}) == []
            assert g.spin_until(lambda: not sweep.alive(), 120.0), sweep.log()
        assert sweep.proc.returncode == 1
        log = sweep.log()
        assert "the rig rejected command #" in log and "above the tunnel's 9.0 m/s" in log
        assert "sweep failed" in log and "Traceback" not in log
    finally:
        sweep.stop()
        sim.stop()


def _sweep_running(tmp_path: Path, domain: int, **sweep_params: object):
    """A twin at twice real time and a sweep that has claimed the tunnel (and so begun)."""
    sim, sweep = _run_sweep(tmp_path, domain, dict(sweep_params), time_scale=2.0)
    sweep.start()
    assert sweep.proc is not None
    return sim, sweep


def test_an_emergency_stop_fails_the_sweep_at_once_with_its_reason(tmp_path: Path) -> None:
    """The sweep watches /safety/status: on an emergency stop it sends nothing more (before: it
    went on sending, every command rejected, until one rejection failed it) and fails with the
    stop's reason, exit 1."""
    from rollwing_msgs.msg import SafetyStatus
    from std_srvs.srv import Trigger

    from rollwing_ros.ros.plumbing import qos

    domain = fresh_domain_id()
    sim, sweep = _sweep_running(tmp_path, domain)
    try:
        with Graph(domain) as g:
            status = g.collect(SafetyStatus, "/safety/status", qos.LATCHED)
            assert g.spin_until(lambda: "claims the tunnel" in sim.log(), 60.0), sweep.log()
            g.spin_for(1.0)
            assert g.call(Trigger, "/tunnel/estop", Trigger.Request()).success
            assert g.spin_until(lambda: not sweep.alive(), 30.0), sweep.log()
            g.spin_for(2.0)  # anything it sent after the stop would be rejected and counted
            m = status[-1]
        assert sweep.proc is not None and sweep.proc.returncode == 1
        log = sweep.log()
        assert "sweep failed: emergency stop: emergency stop service (tunnel/estop)" in log, log
        assert "Traceback" not in log
        # nothing sent once it knew: a command rejected is one it sent before the stop's status
        # reached it (on a loaded machine a keep-alive or two can cross the stop)
        last = int(re.search(r"its last command: #(\d+)", log).group(1))  # type: ignore[union-attr]
        assert m.commands_dropped == 0 and m.last_rejected_sequence <= last, (m, last)
    finally:
        sweep.stop()
        sim.stop()


def test_a_twin_that_dies_mid_run_fails_the_sweep(tmp_path: Path) -> None:
    """The twin SIGKILLed mid-run: its status falls silent, and after twin_timeout the sweep
    fails saying so, exit 1 (before: it waited for ever)."""
    import os
    import signal
    import time

    domain = fresh_domain_id()
    sim, sweep = _sweep_running(tmp_path, domain, twin_timeout=2.0)
    try:
        with Graph(domain) as g:
            assert g.spin_until(lambda: "claims the tunnel" in sim.log(), 60.0), sweep.log()
            assert sim.proc is not None
            os.kill(sim.proc.pid, signal.SIGKILL)
            t_kill = time.monotonic()
            assert g.spin_until(lambda: not sweep.alive(), 30.0), sweep.log()
            took = time.monotonic() - t_kill
        assert sweep.proc is not None and sweep.proc.returncode == 1
        log = sweep.log()
        assert "the twin's /safety/status has been silent for" in log and "Traceback" not in log
        # twin_timeout after the last status (sent at most 1 s before the kill), the failed
        # status repeated FAIL_LINGER, and the process's exit
        assert 1.0 < took < 8.0, took
    finally:
        sweep.stop()
        sim.stop()


def test_a_sweep_interrupted_mid_run_exits_130(tmp_path: Path) -> None:
    import signal

    domain = fresh_domain_id()
    sim, sweep = _sweep_running(tmp_path, domain)
    try:
        with Graph(domain) as g:
            assert g.spin_until(lambda: "claims the tunnel" in sim.log(), 60.0), sweep.log()
            assert sweep.proc is not None
            sweep.proc.send_signal(signal.SIGINT)
            assert sweep.proc.wait(timeout=30) == 130, sweep.log()
        assert "interrupted mid-run" in sweep.log() and "Traceback" not in sweep.log()
    finally:
        sweep.stop()
        sim.stop()


def test_exit_when_done_waits_for_the_recorder_then_gives_up_after_its_limit(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The rule of SweepNode.finished (no graph: the rule alone; the launcher's test runs it over
    real processes): not before the result, not while the recorder has not reported it, at once
    once it has, and after RESULT_RECORDED_WAIT s without a report, with a warning."""
    import time
    from types import SimpleNamespace

    from rollwing_ros.ros.nodes import sweep_node

    warnings: list[str] = []
    logger = SimpleNamespace(warning=warnings.append)
    node = SimpleNamespace(
        exit_when_done=True,
        done_wall=None,
        recorder="rollwing_recorder",
        result_recorded=False,
        get_logger=lambda: logger,
    )
    finished = sweep_node.SweepNode.finished
    assert not finished(node)  # no result yet
    node.done_wall = time.monotonic()
    assert not finished(node)  # the recorder has not said it has the result
    node.result_recorded = True
    assert finished(node) and not warnings
    node.result_recorded = False
    monkeypatch.setattr(sweep_node, "RESULT_RECORDED_WAIT", 0.0)
    assert finished(node) and "did not report /sweep/result" in warnings[-1]
    node.exit_when_done = False
    assert not finished(node)  # (the default: the sweep stays until stopped)
