"""The gearing node over a real graph (a separate process, a private domain)."""

from __future__ import annotations

import math
import re
import time
from pathlib import Path

import pytest
from rollwing_msgs.msg import SurfaceCommand, TunnelState

from rollwing_ros.ros.plumbing import qos
from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec

pytestmark = pytest.mark.ros


def test_gearing_node_holds_on_nan_airspeed(tmp_path: Path) -> None:
    domain = fresh_domain_id()
    node = NodeProcess(
        NodeSpec("rollwing_ros.gearing_node"), domain_id=domain, log_path=str(tmp_path / "g.log")
    ).start()
    try:
        with Graph(domain) as g:
            cmds = g.collect(SurfaceCommand, "/surfaces/command", qos.RELIABLE)
            pub = g.node.create_publisher(TunnelState, "/tunnel/state", qos.SENSOR)
            assert g.spin_until(lambda: pub.get_subscription_count() > 0, 20.0), node.log()
            for i, u in enumerate([10.0, 10.0, math.nan, math.nan, 10.0]):
                m = TunnelState(airspeed=u)
                m.header.stamp.sec = i
                pub.publish(m)
                g.spin_for(0.2)
            g.spin_for(1.5)  # and then nothing: stale
            log = node.log()
    finally:
        node.stop()
    stamps = {c.header.stamp.sec for c in cmds}
    assert 4 in stamps and not stamps & {
        2,
        3,
    }  # the NaN samples gave no command (best effort may drop the first)
    assert "not a valid measurement: holding the last command" in log
    assert "no airspeed for" in log


#: Wall seconds within which the gearing node must have exited after an emergency stop.
STOP_MARGIN = 3.0


def test_an_emergency_stop_stops_the_gearing_with_its_reason(tmp_path: Path) -> None:
    """The gearing node watches /safety/status: on an emergency stop it sends nothing more and
    exits 1 naming the stop (before: it kept commanding the surfaces, every command rejected,
    and after the reset it would have been obeyed again)."""
    from rollwing_msgs.msg import SafetyStatus
    from std_srvs.srv import Trigger

    from rollwing_ros.ros.jobs.experiment import twin

    domain = fresh_domain_id()
    sim = NodeProcess(twin({}), domain_id=domain, log_path=str(tmp_path / "sim.log")).start()
    node = NodeProcess(
        NodeSpec("rollwing_ros.gearing_node"), domain_id=domain, log_path=str(tmp_path / "g.log")
    ).start()
    try:
        with Graph(domain) as g:
            status = g.collect(SafetyStatus, "/safety/status", qos.LATCHED)
            assert g.spin_until(lambda: "claims the surfaces" in sim.log(), 60.0), node.log()
            assert g.call(Trigger, "/tunnel/estop", Trigger.Request()).success
            stopped = time.monotonic()
            assert g.spin_until(lambda: not node.alive(), 20.0), node.log()
            took = time.monotonic() - stopped
            g.spin_for(1.5)
        assert node.proc is not None and node.proc.returncode == 1
        log = node.log()
        assert "failed: emergency stop: emergency stop service (tunnel/estop)" in log, log
        assert "Traceback" not in log
        # It stops at once: the twin publishes the stop's status on the change (latched), and the
        # node serves the status before the states (one command per state). Bound: the status's
        # delivery and the node's exit, 0.1-0.3 s measured idle, within STOP_MARGIN on a loaded
        # machine; a node that kept commanding would never exit.
        assert took < STOP_MARGIN, f"the node exited {took:.2f} s after the stop"
        # every command it sent is accounted for by the twin: applied, rejected (those sent
        # before the stop's status reached it) or dropped
        sent = int(re.search(r"sent (\d+) commands", log).group(1))  # type: ignore[union-attr]
        last = status[-1]
        accounted = last.commands_applied + last.commands_rejected + last.commands_dropped
        assert sent > 0 and accounted == sent, (sent, last)
    finally:
        node.stop()
        sim.stop()


#: The gearing node's twin_timeout in the test (5 s by default), and when it must have exited
#: after the twin is SIGKILLed. Source (rollwing_ros.ros.nodes.gearing_node, check_stale): the twin
#: sends /safety/status at least once a second (rollwing_ros.ros.nodes.safety_services, after_step), so
#: the last one came at most 1 s before the kill; the node looks every 0.25 s (its timer) and
#: stops once the status has been silent for more than twin_timeout. So it exits between
#: twin_timeout - 1 s and twin_timeout + 0.25 s after the kill, plus its own shutdown (0.1-0.2 s
#: measured idle) within a margin of 1 s for a loaded machine. A node that did not watch the
#: silence would run on: it holds its last command on a stale airspeed and never exits.
TWIN_TIMEOUT = 2.0
SILENCE_CHECK_PERIOD, EXIT_MARGIN = 0.25, 1.0


def test_a_twin_that_dies_stops_the_gearing_after_twin_timeout(tmp_path: Path) -> None:
    """The twin SIGKILLed under the gearing node: its /safety/status falls silent, and after
    twin_timeout the node exits 1 with a line naming the silence, no traceback."""
    import os
    import signal
    import time

    from rollwing_ros.ros.jobs.experiment import twin

    domain = fresh_domain_id()
    sim = NodeProcess(twin({}), domain_id=domain, log_path=str(tmp_path / "sim.log")).start()
    node = NodeProcess(
        NodeSpec("rollwing_ros.gearing_node", parameters={"twin_timeout": TWIN_TIMEOUT}),
        domain_id=domain,
        log_path=str(tmp_path / "g.log"),
    ).start()
    try:
        with Graph(domain) as g:
            assert g.spin_until(lambda: "claims the surfaces" in sim.log(), 60.0), node.log()
            g.spin_for(1.2)  # a status after the claim has reached the node (one a second)
            assert node.alive(), node.log()
            assert sim.proc is not None
            os.kill(sim.proc.pid, signal.SIGKILL)
            t_kill = time.monotonic()
            bound = TWIN_TIMEOUT + SILENCE_CHECK_PERIOD + EXIT_MARGIN
            assert g.spin_until(lambda: not node.alive(), bound + 5.0), node.log()
            took = time.monotonic() - t_kill
        assert node.proc is not None and node.proc.returncode == 1, node.log()
        log = node.log()
        assert "failed: the twin's /safety/status has been silent for" in log, log
        assert f"twin_timeout {TWIN_TIMEOUT:g} s): the twin is gone or hung" in log, log
        assert "Traceback" not in log
        print(f"\ngearing node exited {took:.2f} s after the twin was killed")
        assert TWIN_TIMEOUT - 1.0 < took < bound, took
    finally:
        node.stop()
        sim.stop()
