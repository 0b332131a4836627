"""The main job end to end: launcher, twin, sweep, recorder, comparison (real processes, real DDS)."""

from __future__ import annotations

import itertools
import json
import math
import os
from pathlib import Path

import pytest

from rollwing_ros import experiment

pytestmark = pytest.mark.ros

QUICK = """name: quick
eta_te: {value: 5.0, unit: deg}
gearing_ratio: 0.0
spring_locked: false
up: [8.0, 11.0, 15.0]
down: [12.0, 6.0, 4.0]
settle: {tolerance: 0.02, window: 1.0, dwell: 1.0, max_wait: 20.0, speed_tolerance: 0.05}
"""


def run_experiment(tmp_path: Path, profile: str, name: str, *extra: str) -> int:
    """The experiment command on a profile written here, quiet, its bag in tmp_path/name."""
    prof = tmp_path / f"{name}.yaml"
    prof.write_text(profile)
    return experiment.main(
        ["--profile", str(prof), "--bags", str(tmp_path), "--name", name, "--quiet", *extra]
    )


def test_short_experiment_leaves_bag_and_comparison(tmp_path: Path) -> None:
    import yaml

    from rollwing_ros.ros.nodes.recorder import DOMAIN_KEY
    from rollwing_ros.ros.plumbing.graph import fresh_domain_id

    domain = fresh_domain_id()
    rc = run_experiment(tmp_path, QUICK, "quick", "--domain", str(domain))
    assert rc == 0
    bag = tmp_path / "quick"
    assert (bag / "metadata.yaml").exists() and (bag / "quick_0.mcap").exists()
    # the domain it ran on (--domain) is in the bag's metadata
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["custom_data"][DOMAIN_KEY] == str(domain)
    res = json.loads((bag / "comparison.json").read_text())[0]
    assert res["recorded_result"]["profile"] == "quick"
    assert [p["stuck"] for p in res["points"]] == [True, False, False, False, False, True]
    assert res["complete"] and res["incomplete"] == []
    assert (bag / "comparison.png").stat().st_size > 10_000
    # the sweep's claim held from its first command: the twin took its commands before it ran
    # faster than real time (SimNode.pace_scale)
    sim_log = (tmp_path / ".quick_logs" / "sim.log").read_text()
    assert "taking commands" in sim_log and "lapsed" not in sim_log, sim_log
    # recorded from the first message: every command the sweep sent is in the bag, from #1
    from rollwing_ros.bag.reader import read_bag

    data = read_bag(bag, ["/tunnel/command", "/surfaces/command", "/wing/state"])
    surfaces = data.topic("/surfaces/command")
    sent = sorted(m.sequence for _, m in data.topic("/tunnel/command") + surfaces if m.controller)
    assert surfaces and sent == list(range(1, len(sent) + 1))
    # every command is accounted for by the twin, and none counted lost (issue 26). The twin's
    # last status in the bag may come before its last commands were served (it goes out on a
    # change and once a second; a loaded CI run recorded 52 of 54 counted), so: 0 dropped, and
    # applied + rejected + dropped lies between the commands recorded over LAG wall seconds
    # before that status (served by then: the twin polls its commands after every chunk, ms
    # apart) and all commands sent.
    lag = 1.0
    log_status, status = read_bag(bag, ["/safety/status"]).topic("/safety/status")[-1]
    commands = data.topic("/tunnel/command") + surfaces
    before = sum(1 for t, m in commands if m.controller and t <= log_status - lag * 1e9)
    counts = (status.commands_applied, status.commands_rejected, status.commands_dropped)
    assert status.commands_dropped == 0, counts
    assert before <= sum(counts) <= len(sent), (counts, before, len(sent))
    # the result is labelled with the surfaces the rig applied (its /wing/state while measuring)
    from rollwing_ros.interfaces.stamps import header_seconds

    result = read_bag(bag, ["/sweep/result"]).topic("/sweep/result")[-1][1]
    stamps = [p.stamp.sec + 1e-9 * p.stamp.nanosec for p in result.points]
    t0 = min(stamps) - 1.0
    applied = {
        round(m.eta_te, 12)
        for _, m in data.topic("/wing/state")
        if t0 <= header_seconds(m) <= max(stamps)
    }
    assert applied == {round(math.radians(5.0), 12)}
    assert result.eta_te == pytest.approx(math.radians(5.0)) and result.gearing_ratio == 0.0


def test_failing_process_stops_the_others_and_says_which(tmp_path: Path, capsys) -> None:
    rc = run_experiment(
        tmp_path, QUICK, "broken", "--sim-param", "time_scale:=-5.0", "--timeout", "60"
    )
    assert rc == 1
    err = capsys.readouterr().err
    assert "the sim node failed (exit code 2)" in err
    assert "time_scale out of range" in err and "Traceback" not in err


@pytest.mark.parametrize(
    "change, words",
    [
        ("up: [8.0, 41.0]", ["up: 41.0 m/s", "top speed 40.0 m/s"]),
        ("eta_te: {value: 30.0, unit: deg}", ["eta_te: 30.0 deg", "limit 20.0 deg"]),
        ("up: {start: 4, stop: 1.0e9, step: 1.0e-9}", ["up:", "exceeds the limit of 2000 points"]),
        (
            "settle: {tolerance: 0.02, window: 0.01, dwell: 1.0, max_wait: 20.0}",
            ["settle.window: 0.01 s", "fewer than the 20 a steady point needs"],
        ),
    ],
)
def test_a_plan_beyond_the_rig_is_refused_before_anything_starts(
    tmp_path: Path, capsys, change: str, words: list[str]
) -> None:
    key = change.split(":")[0]
    text = "\n".join(change if line.startswith(f"{key}:") else line for line in QUICK.splitlines())
    assert change in text
    assert run_experiment(tmp_path, text, "beyond") == 2
    err = capsys.readouterr().err
    assert all(w in err for w in words), err
    assert not (tmp_path / "beyond").exists() and not (tmp_path / ".beyond_logs").exists()


def test_a_recorder_stopped_from_outside_fails_the_run_by_its_cause(tmp_path: Path) -> None:
    """SIGTERM to the recorder mid-run: the experiment fails and names the signal; the bag it
    leaves is finalised, and compare calls the half sweep incomplete."""
    import signal
    import subprocess
    import sys

    from rclpy.qos import QoSProfile
    from rollwing_msgs.msg import SweepStatus

    from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
    from rollwing_ros.ros.plumbing.launch import ros_env
    from rollwing_ros.ros.plumbing.supervision import supervised_processes

    prof = tmp_path / "half.yaml"
    # each point held 20 s of sim time: after the second point the run has at least 80 s of
    # sim time to go, whatever the machine's speed
    prof.write_text(QUICK.replace("dwell: 1.0, max_wait: 20.0", "dwell: 20.0, max_wait: 40.0"))
    domain = fresh_domain_id()
    exp = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "rollwing_ros.experiment",
            *("--profile", str(prof), "--bags", str(tmp_path), "--name", "half", "--quiet"),
        ],
        env={**ros_env(), "ROS_DOMAIN_ID": str(domain)},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        with Graph(domain) as g:  # mid-run in the twin's time: the sweep on its second point
            status = g.collect(SweepStatus, "/sweep/status", QoSProfile(depth=50))
            mid_run = g.spin_until(
                lambda: exp.poll() is not None or any(m.point_index >= 2 for m in status), 120.0
            )
            assert mid_run and exp.poll() is None, exp.communicate(timeout=10)
        recorders = [
            pid
            for pid in supervised_processes(exp.pid)
            if b"rollwing_ros.recorder" in Path(f"/proc/{pid}/cmdline").read_bytes()
        ]
        assert len(recorders) == 1
        os.kill(recorders[0], signal.SIGTERM)
        _out, err = exp.communicate(timeout=120)
    finally:
        exp.kill()
    assert exp.returncode == 1, err
    assert "the recorder was stopped by SIGTERM (exit code 143)" in err
    assert "Traceback" not in err
    from rollwing_ros import compare

    assert compare.main([str(tmp_path / "half"), "--out", str(tmp_path / "cmp")]) == 1
    res = json.loads((tmp_path / "cmp" / "comparison.json").read_text())[0]
    assert not res["complete"]
    assert any("no sweep result" in why for why in res["incomplete"])
    partial = [str(tmp_path / "half"), "--out", str(tmp_path / "cmp"), "--accept-partial"]
    assert compare.main(partial) == (0 if res["points"] else 1)


def test_malformed_profile_is_refused_before_anything_starts(tmp_path: Path, capsys) -> None:
    prof = tmp_path / "bad.yaml"
    prof.write_text("up: [5]\n")
    assert experiment.main(["--profile", str(prof), "--bags", str(tmp_path)]) == 2
    assert str(prof) in capsys.readouterr().err


ADAPTIVE = """name: adaptive_quick
command_surfaces: false
up: [20.0, 24.0, 26.0, 30.0]
down: [22.0]
settle: {tolerance: 0.02, window: 1.0, dwell: 1.0, max_wait: 20.0, speed_tolerance: 0.05}
"""


def test_gearing_node_drives_the_twin_and_the_twin_follows_the_model(tmp_path: Path) -> None:
    """Issue 6 over ROS 2: the sweep ramps the tunnel, the gearing node sets the surfaces; the
    twin's steady roll rates are within 5 % of the model at the same speeds and rotations, the roll
    keeps its sign through the fixed-gearing reversal, and eta_te flips once on the way up."""
    from rollwing_ros.bag.reader import read_bag

    # The gearing node renews the surfaces' lease with every /tunnel/state it takes; a loaded
    # machine can stall it for more than the default 1 s of wall grace (then compare reports the
    # watchdog event and the run is incomplete), which is not what this test is about.
    grace = ("--sim-param", "safety.wall_grace:=5.0")
    rc = run_experiment(tmp_path, ADAPTIVE, "adaptive", "--gearing", "max_roll", *grace)
    assert rc == 0, json.loads((tmp_path / "adaptive" / "comparison.json").read_text())[0]
    res = json.loads((tmp_path / "adaptive" / "comparison.json").read_text())[0]
    gear = res["gearing"]
    assert gear["max_deviation"] < 0.05
    assert all(p["roll_rate"] > 0 for p in res["points"])
    cmds = read_bag(tmp_path / "adaptive", ["/surfaces/command"]).topic("/surfaces/command")
    te = [m.eta_te for _, m in cmds]
    assert max(abs(v) for v in te) <= math.radians(5.0) + 1e-12
    # every command of the gearing node is in the bag, from its first (wait_for_recorder)
    seq = [m.sequence for _, m in cmds if m.controller == "rollwing_gearing"]
    assert seq == list(range(1, len(seq) + 1))
    signs = [v > 0 for v in te if abs(v) > 1e-9]
    assert sum(a != b for a, b in itertools.pairwise(signs)) == 2  # up through 24.9, down again


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("rollwing_sim:\n  ros__parameters:\n    torsional_stifness: 0.3\n", "did you mean"),
        ("rollwing_sim:\n  ros__parameters:\n    torsional_stiffness: -1.0\n", "outside its range"),
        ("other:\n  ros__parameters: {}\n", "no parameters for rollwing_sim"),
        ("[1, 2\n", "not valid YAML"),
    ],
)
def test_a_bad_params_file_is_refused_before_anything_starts(
    tmp_path: Path, capsys, content: str, message: str
) -> None:
    f = tmp_path / "calibration.yaml"
    f.write_text(content)
    argv = ["--profile", "ref_r0_flexible", "--bags", str(tmp_path), "--params-file", str(f)]
    assert experiment.main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and str(f) in err and "Traceback" not in err
    assert not any(tmp_path.glob("*/metadata.yaml"))


def test_the_start_stage_names_what_the_start_still_waits_for(tmp_path: Path) -> None:
    """A run whose sweep does not begin fails with what it still waits for (start_stage): on an
    empty domain the twin; with a twin up and no recorder, the recorder."""
    from rollwing_ros.ros.jobs.experiment import start_stage, twin
    from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
    from rollwing_ros.ros.plumbing.launch import NodeProcess

    domain = fresh_domain_id()
    with Graph(domain) as g:
        assert start_stage(g) == "the twin has not come up (nothing publishes /r30a)"
        sim = NodeProcess(twin(), domain_id=domain, log_path=str(tmp_path / "sim.log")).start()
        try:
            assert g.spin_until(lambda: g.node.count_publishers("/r30a") > 0, 30.0), sim.log()
            assert start_stage(g) == "the recorder has not subscribed to the twin's topics"
        finally:
            sim.stop()
