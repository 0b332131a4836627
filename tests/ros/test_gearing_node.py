"""The gearing node over a real graph (a separate process, a private domain)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from rollwing_msgs.msg import SurfaceCommand, TunnelState

from rollwing_ros.ros import qos
from rollwing_ros.ros.graph import Graph, fresh_domain_id
from rollwing_ros.ros.launch import NodeProcess, NodeSpec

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


def test_an_emergency_stop_stops_the_gearing_with_its_reason(tmp_path: Path) -> None:
    """The gearing node watches /safety/status: on an emergency stop it sends nothing more and
    exits 1 naming the stop (before: it kept commanding the surfaces, every command rejected,
    and after the reset it would have been obeyed again)."""
    from rollwing_msgs.msg import SafetyStatus
    from std_srvs.srv import Trigger

    from rollwing_ros.ros.experiment import twin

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
            assert g.spin_until(lambda: not node.alive(), 20.0), node.log()
            g.spin_for(1.5)
        assert node.proc is not None and node.proc.returncode == 1
        log = node.log()
        assert "failed: emergency stop: emergency stop service (tunnel/estop)" in log, log
        assert "Traceback" not in log
        # (at most the few commands sent before the stop's status reached it are rejected)
        assert status[-1].commands_rejected < 10, status[-1]
    finally:
        node.stop()
        sim.stop()
