"""Scheduled faults over a real sim node (rollwing_ros.rig.faults through the faults.* parameters):
the spring locks and the R30A's code sticks at their sim times, /rig/description records the
schedule, /sim/reset makes the faults due again, and a bad fault parameter is refused with its
reason. Sim time at 5 times real time (a subscriber in Python takes the per-sample /r30a at 1000
messages a second; as fast as possible best effort would drop most), own clock: stamps are the
origin (0) plus sim time."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
from std_msgs.msg import String
from std_srvs.srv import Trigger

from rollwing_ros.interfaces.rig_description import RigDescription
from rollwing_ros.interfaces.stamps import header_seconds
from rollwing_ros.ros.plumbing import qos
from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec

pytestmark = pytest.mark.ros

SIM_TIME = {"own_clock": True, "time_scale": 5.0, "r30a_stream": "samples"}
#: The twin takes commands after 1.5 s of real time (DUPLICATE_CHECK): the faults come after it.
LOCK_AT, STUCK_AT = 3, 4.0  # (an integer is taken for a time: faults.* have dynamic typing)
PERIOD = 1.0 / 200.0  # s, the R30A at 200 Hz
TOL = 1e-6


def start(tmp_path: Path, domain: int, params: dict, tag: str) -> NodeProcess:
    return NodeProcess(
        NodeSpec("rollwing_ros.sim_node", parameters=params),
        domain_id=domain,
        log_path=str(tmp_path / f"sim_{tag}.log"),
    ).start()


def test_the_spring_locks_and_the_code_sticks_at_their_times_and_again_after_a_reset(
    tmp_path: Path,
) -> None:
    from rollwing_msgs.msg import R30AChannel, WingState

    domain = fresh_domain_id()
    params = {
        **SIM_TIME,
        "safety.command_timeout": 0.0,
        "r30a.sample_rate": 1.0 / PERIOD,
        "state_rate": 50.0,
        "faults.spring_lock_at": LOCK_AT,
        "faults.r30a_stuck_at": STUCK_AT,
    }
    sim = start(tmp_path, domain, params, "faults")
    try:
        with Graph(domain) as g:
            wing = g.collect(WingState, "/wing/state")
            r30a = g.collect(R30AChannel, "/r30a")
            desc = g.collect(String, "/rig/description", qos.LATCHED)
            assert g.spin_until(lambda: wing and header_seconds(wing[-1]) > 5.5, 30.0), sim.log()
            # the spring: free before its time, locked from the first step boundary at it on,
            # and a /wing/state published at that instant
            t = np.array([header_seconds(m) for m in wing])
            locked = np.array([m.spring_locked for m in wing])
            assert not locked[t < LOCK_AT - TOL].any() and locked[t >= LOCK_AT - TOL].all()
            first = t[locked][0]
            assert LOCK_AT - TOL <= first < LOCK_AT + 1e-3  # (at rest: 1 ms steps)
            assert (t < LOCK_AT - TOL).sum() > 10  # seen free, too
            # the R30A's code: varying (noise) before its time, constant after it
            ts = np.array([header_seconds(m) for m in r30a])
            code = np.array([m.adc_code for m in r30a])
            after = code[ts > STUCK_AT + PERIOD]
            assert len(after) > 50 and np.all(after == after[0]), sim.log()
            before = code[(ts > STUCK_AT - 1.0) & (ts < STUCK_AT)]
            assert len(before) > 50 and len(np.unique(before)) > 3
            # the bag would say it was recorded with faults
            d = RigDescription.from_yaml(desc[-1].data)
            assert d.parameters["faults.spring_lock_at"] == float(LOCK_AT)
            assert d.parameters["faults.r30a_stuck_at"] == STUCK_AT
            assert d.parameters["faults.r30a_jump_at"] == 0.0
            # a reset heals the rig; the faults are due again at their times since it
            assert g.call(Trigger, "/sim/reset", Trigger.Request()).success
            assert g.spin_until(lambda: RigDescription.from_yaml(desc[-1].data).origin > 0, 10.0)
            origin = RigDescription.from_yaml(desc[-1].data).origin
            assert g.spin_until(lambda: header_seconds(wing[-1]) > origin + 4.5, 30.0)
            t = np.array([header_seconds(m) for m in wing]) - origin
            locked = np.array([m.spring_locked for m in wing])
            since = t > TOL  # (the last state before the reset has the new origin's stamp)
            assert not locked[since & (t < LOCK_AT - TOL)].any()
            assert locked[since & (t >= LOCK_AT - TOL)].all()
            assert (since & (t < LOCK_AT - TOL)).sum() > 10
    finally:
        sim.stop()
    log = sim.log()
    assert log.count("fault: the torsion spring locks (uncommanded) at sim time 3.0") == 2, log
    assert "fault: the R30A's ADC code sticks at sim time 4.0" in log, log
    assert "Traceback" not in log


@pytest.mark.parametrize(
    ("name", "value", "reason"),
    [
        ("faults.r30a_noise_factor", 0.0, r"must be a number within \[0.001, 1000\] V/V"),
        ("faults.spring_lock_at", "soon", r"'soon': must be a number within \[0, 1e\+06\] s"),
    ],
)
def test_a_bad_fault_parameter_is_refused_with_its_reason(
    tmp_path: Path, name: str, value: object, reason: str
) -> None:
    import re

    sim = start(tmp_path, fresh_domain_id(), {name: value}, "bad")
    assert sim.proc is not None
    t0 = time.monotonic()
    code = sim.proc.wait(timeout=60.0)
    log = sim.log()
    assert code == 2, log
    assert re.search(rf"rollwing_sim: {re.escape(name)} = .*{reason}", log), log
    assert "Traceback" not in log
    assert time.monotonic() - t0 < 30.0
