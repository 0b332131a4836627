"""The live shadow over real processes: a recorded run replayed into a namespace
(``rollwing-replay BAG --namespace rig --rate R``) plays the rig, ``rollwing-shadow --live
--measured rig`` shadows it with the nominal twin, this side reads /shadow/verdict,
/shadow/state and /diagnostics.

* The nominal twin's own reference bag at 20 times real time (sim time per wall time): no alarm
  over the whole run, every R30A sample predicted.
* The fault bags of bags/faults (scripts/record_fault_bags.sh) at 50 times real time: breakaway
  friction +30 %, trailing-edge effectiveness 0.8, the spring locked at 150 s, the R30A's code
  stuck at 250 s: each raises its alarm within 60 s of sim time of the change, naming its cause,
  and none before it. For the two parameters the rig had from the start the change shows when
  the shadow's nominal twin, driven by the bag's airspeed, first rolls (before, both wings rest):
  the start of the first /shadow/state block it ends rolling in.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from rollwing_ros.bag.columns import read_recording
from rollwing_ros.shadow_live.core import BLOCK

ROOT = Path(__file__).resolve().parents[2]
REF = ROOT / "bags" / "reference" / "ref_r0_flexible"
FAULTS = ROOT / "bags" / "faults"

pytestmark = pytest.mark.ros


def sim_and_wall(bag: Path) -> tuple[float, float, float]:
    """(first stamp s, sim seconds, wall seconds) of a twin bag: its stamps and its log time."""
    t = read_recording(bag).stream("/tunnel/state").stamp_ns * 1e-9
    meta = yaml.safe_load(next(bag.glob("metadata.yaml")).read_text())
    wall = meta["rosbag2_bagfile_information"]["duration"]["nanoseconds"] * 1e-9
    return float(t[0]), float(t[-1] - t[0]), float(wall)


def shadow_run(
    bag: Path, speedup: float, tmp: Path, r30a_rate: float = 100.0, extra: tuple[str, ...] = ()
) -> dict[str, Any]:
    """Replay ``bag`` into /rig at ``speedup`` times real time beside a live shadow (told the
    R30A's rate, so that its twin is built before the first sample); what came."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rollwing_msgs.msg import ShadowEstimate, ShadowState, ShadowVerdict

    from rollwing_ros.ros.plumbing import qos
    from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
    from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec

    _, sim, wall = sim_and_wall(bag)
    rate = speedup * wall / sim
    domain = fresh_domain_id()
    shadow = NodeProcess(
        NodeSpec(
            "rollwing_ros.shadow",
            arguments=("--live", "--measured", "rig", "--r30a-rate", f"{r30a_rate:g}", *extra),
        ),
        domain_id=domain,
        log_path=str(tmp / "shadow.log"),
    )
    with Graph(domain) as g:
        verdicts = g.collect(ShadowVerdict, "/shadow/verdict", qos.LATCHED)
        states = g.collect(ShadowState, "/shadow/state", qos.SENSOR)
        diags = g.collect(DiagnosticArray, "/diagnostics", 10)
        estimates = g.collect(ShadowEstimate, "/shadow/estimate", qos.LATCHED)
        shadow.start()
        replay = None
        try:
            ok = g.spin_until(lambda: g.node.count_subscribers("/rig/r30a/block") > 0, 30.0)
            assert ok, shadow.log()
            replay = NodeProcess(
                NodeSpec(
                    "rollwing_ros.replay",
                    arguments=(str(bag), "--namespace", "rig", "--rate", f"{rate:.6f}"),
                ),
                domain_id=domain,
                log_path=str(tmp / "replay.log"),
            ).start()
            done = g.spin_until(lambda: not replay.alive(), sim / speedup + 60.0)
            assert done, replay.log()

            def finished() -> bool:
                st = [s for d in diags for s in d.status if s.name == "shadow: /rig"]
                return (
                    bool(st)
                    and float({kv.key: kv.value for kv in st[-1].values}.get("twin_time", 0))
                    >= sim - 1.0
                )

            g.spin_until(finished, 20.0)
            g.spin_for(1.5)  # the last diagnostics
            shadow.interrupt()
            g.spin_until(lambda: not shadow.alive(), 10.0)
        finally:
            code = shadow.stop(interrupted=True)
            if replay is not None:
                replay.stop()
    status = [s for d in diags for s in d.status if s.name == "shadow: /rig"]
    values = {kv.key: kv.value for kv in status[-1].values} if status else {}
    return {
        "code": code,
        "verdicts": list(verdicts),
        "states": list(states),
        "estimates": list(estimates),
        "values": values,
        "log": shadow.log(),
    }


def test_the_nominal_twins_bag_at_20x_raises_no_alarm(tmp_path: Path) -> None:
    got = shadow_run(REF, 20.0, tmp_path)
    assert got["code"] == 0, got["log"]
    levels = [v.level for v in got["verdicts"]]
    assert levels and max(levels) == 0, [v.message for v in got["verdicts"]]
    n = len(read_recording(REF).stream("/r30a"))
    values = got["values"]
    assert int(values["samples"]) >= 0.99 * n, values
    assert int(values["unpaired"]) == 0 and int(values["rejected"]) == 0, values
    states = got["states"]
    assert len(states) > 100
    assert max(abs(s.normalised_residual) for s in states) < 3.0
    assert max(max(s.cusum_high, s.cusum_low) for s in states) < states[0].threshold
    # the end of the run's estimate: offline calibrate's least squares within its interval
    from rollwing_ros.calibration.crossval import fit_form
    from rollwing_ros.calibration.measurements import read_run
    from rollwing_ros.interfaces.rig_description import RigDescription
    from rollwing_ros.ros.jobs.calibrate_job import (
        chosen_form,
        config_name,
        starting_configuration,
    )

    text = read_recording(REF).topic("/rig/description")[0][1].data
    desc = RigDescription.from_yaml(text)
    begin = starting_configuration(config_name(None, [desc]), None)
    offline = fit_form(
        begin.model, [read_run(REF)], begin.start, chosen_form("auto", None, bags=True)
    )
    last = got["estimates"][-1]
    live = dict(zip(last.names, last.values, strict=True))
    assert set(live) == set(offline.ci95) and last.points > 20
    for name, value in live.items():
        assert abs(value - offline.values[name]) <= offline.ci95[name], (name, value)


@pytest.mark.parametrize(
    ("name", "cause", "change"),
    [
        ("breakaway130", "friction", None),
        ("te080", "effectiveness", None),
        ("lock150", "spring_lock", 150.0),
        ("stuck250", "sensor_stuck", 250.0),
    ],
)
def test_a_fault_bag_at_50x_raises_its_alarm_within_60_s_naming_its_cause(
    name: str, cause: str, change: float | None, tmp_path: Path
) -> None:
    bag = FAULTS / name
    got = shadow_run(bag, 50.0, tmp_path)
    rolls = [s for s in got["states"] if s.predicted_regime == 1]
    twin_rolls = rolls[0].header.stamp.sec + 1e-9 * rolls[0].header.stamp.nanosec
    at = change if change is not None else twin_rolls - BLOCK
    assert got["code"] == 0, got["log"]
    raised = [v for v in got["verdicts"] if v.level > 0]
    assert raised, (got["values"], got["log"][-3000:])
    first_alarm = raised[0]
    assert at - 0.5 <= first_alarm.alarm_time <= at + 60.0, (at, first_alarm.message)
    final = got["verdicts"][-1]
    assert final.level == 2 and final.cause == cause, (final.cause, final.message)
    named = [v for v in raised if v.cause == cause]
    assert named and named[0].header.stamp.sec <= at + 60.0, [
        (v.cause, v.header.stamp.sec) for v in raised
    ]
    assert final.false_alarm_rate_per_hour > 0.0


def test_the_shadow_stops_a_live_twin_on_its_divergence_margin(tmp_path: Path) -> None:
    """A live sim node under /rig plays the rig; the shadow's twin, from a params file with a
    spring soft enough to diverge below the tunnel's top speed (K = 0.07 N m/rad: about 29 m/s,
    lambda fixed so U ~ sqrt(K)), has a divergence margin under --stop-margin 35 m/s even at
    rest: it calls /rig/tunnel/estop, and the rig's interlock latches the stop with the
    service's reason."""
    from rollwing_msgs.msg import SafetyStatus, ShadowMargins

    from rollwing_ros.ros.plumbing import qos
    from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
    from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec

    params = tmp_path / "soft.yaml"
    params.write_text(
        yaml.safe_dump({"rollwing_sim": {"ros__parameters": {"torsional_stiffness": 0.07}}})
    )
    domain = fresh_domain_id()
    sim = NodeProcess(
        NodeSpec("rollwing_ros.sim_node", namespace="rig", parameters={"r30a.sample_rate": 100.0}),
        domain_id=domain,
        log_path=str(tmp_path / "sim.log"),
    )
    shadow = NodeProcess(
        NodeSpec(
            "rollwing_ros.shadow",
            arguments=("--live", "--measured", "rig", "--params-file", str(params),
                       "--stop-margin", "35"),
        ),
        domain_id=domain,
        log_path=str(tmp_path / "shadow.log"),
    )  # fmt: skip
    with Graph(domain) as g:
        status = g.collect(SafetyStatus, "/rig/safety/status", qos.LATCHED)
        margins = g.collect(ShadowMargins, "/shadow/margins", qos.RELIABLE)
        sim.start()
        shadow.start()
        try:
            stopped = g.spin_until(
                lambda: any(s.state == SafetyStatus.STATE_ESTOP for s in status), 40.0
            )
            shadow.interrupt()
            sim.interrupt()
            g.spin_until(lambda: not (shadow.alive() or sim.alive()), 10.0)
        finally:
            codes = [shadow.stop(interrupted=True), sim.stop(interrupted=True)]
    assert stopped, (shadow.log()[-2000:], sim.log()[-2000:])
    assert codes == [0, 0], shadow.log()[-2000:]
    estop = next(s for s in status if s.state == SafetyStatus.STATE_ESTOP)
    assert "tunnel/estop" in estop.reason
    assert margins and 20.0 < margins[0].divergence_speed < 35.0, [
        m.divergence_speed for m in margins
    ]
    assert margins[0].divergence_margin < margins[0].stop_margin == 35.0
    assert "below the stop margin" in shadow.log()
