"""rollwing-launch running the shipped launch files (real processes, real DDS, a real WebSocket
client), and the domain every command picks (rollwing_ros.ros.plumbing.domains)."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from ws_client import advertised_topics, free_port

from rollwing_ros.ros.plumbing.domains import choose_domain
from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
from rollwing_ros.ros.plumbing.launch import ros_env
from rollwing_ros.ros.plumbing.supervision import supervised_processes

pytestmark = pytest.mark.ros

QUICK = """name: quick
eta_te: {value: 5.0, unit: deg}
gearing_ratio: 0.0
spring_locked: false
up: [8.0, 11.0]
down: [6.0, 4.0]
settle: {tolerance: 0.02, window: 1.0, dwell: 1.0, max_wait: 20.0, speed_tolerance: 0.05}
"""


def launcher(*args: str, domain: int) -> subprocess.Popen[str]:
    """``python -m rollwing_ros.launcher ARGS`` with ROS_DOMAIN_ID as its only domain setting."""
    env = {**ros_env(), "ROS_DOMAIN_ID": str(domain)}
    env.pop("ROLLWING_DOMAINS", None)
    return subprocess.Popen(
        [sys.executable, "-m", "rollwing_ros.launcher", *args],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )


def test_the_domain_is_the_option_then_ros_domain_id_then_private() -> None:
    assert choose_domain(7, env={"ROS_DOMAIN_ID": "3"}).id == 7
    assert choose_domain(None, env={"ROS_DOMAIN_ID": "3"}).describe() == (
        "ROS domain 3 (ROS_DOMAIN_ID)"
    )
    assert choose_domain(None, private=False, env={}).id == 0
    assert "private" in choose_domain(None, env={}).source
    for bad, env in ((300, {}), (None, {"ROS_DOMAIN_ID": "x"}), (-1, {})):
        with pytest.raises(ValueError, match=r"a ROS domain id is an integer 0\.\.232"):
            choose_domain(bad, env=env)


@pytest.mark.parametrize(
    ("args", "env", "message"),
    [
        (["--domain", "999"], {}, "--domain 999"),
        ([], {"ROS_DOMAIN_ID": "ten"}, "ROS_DOMAIN_ID 'ten'"),
        (["--sim-param", "tunnel.max_sped:=30"], {}, "did you mean 'tunnel.max_speed'"),
    ],
)
def test_the_experiment_refuses_a_bad_domain_or_parameter_before_anything_starts(
    tmp_path: Path, args: list[str], env: dict[str, str], message: str
) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "rollwing_ros.experiment", "--bags", str(tmp_path), *args],
        env={**ros_env(), **env},
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2, proc.stderr
    assert message in proc.stderr and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert list(tmp_path.iterdir()) == []  # no bag, no logs


@pytest.mark.parametrize(
    "command",
    [
        ["rollwing_ros.launcher", "two_twins"],
        ["rollwing_ros.bridge"],
        ["rollwing_ros.command", "status"],
    ],
)
def test_every_command_refuses_a_bad_domain_in_one_line(command: list[str]) -> None:
    for extra, env, message in (
        (["--domain", "233"], {}, "--domain 233: a ROS domain id is an integer 0..232"),
        ([], {"ROS_DOMAIN_ID": "-1"}, "ROS_DOMAIN_ID '-1': a ROS domain id is an integer"),
    ):
        proc = subprocess.run(
            [sys.executable, "-m", command[0], *extra, *command[1:]],
            env={**ros_env(), **env},
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert proc.returncode == 2, (command, proc.stderr)
        assert message in proc.stderr and len(proc.stderr.strip().splitlines()) == 1, proc.stderr


def test_a_busy_live_port_fails_the_experiment_before_it_starts(tmp_path: Path) -> None:
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        proc = subprocess.run(
            [
                sys.executable,
                "-m",
                "rollwing_ros.experiment",
                "--bags",
                str(tmp_path),
                "--live",
                str(port),
            ],
            env=ros_env(),
            capture_output=True,
            text=True,
            timeout=60,
        )
    assert proc.returncode == 2, proc.stderr
    assert f"--live {port}: cannot serve Foxglove on 127.0.0.1:{port}" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and list(tmp_path.iterdir()) == []


def test_two_twins_in_two_namespaces_beside_one_bridge_on_ros_domain_id() -> None:
    """The two-twin file: each twin answers under its namespace on the domain ROS_DOMAIN_ID
    names (nothing else set), the bridge on that domain advertises both, Ctrl-C stops all."""
    from std_srvs.srv import Trigger

    domain, port = fresh_domain_id(), free_port()
    launch = launcher("two_twins", f"port:={port}", domain=domain)
    try:
        with Graph(domain) as g:
            for ns in ("twin_a", "twin_b"):
                res = g.call(Trigger, f"/{ns}/sim/reset", Trigger.Request(), timeout=60.0)
                assert res is not None and res.success, (ns, res)
            wanted = {"/twin_a/r30a", "/twin_b/r30a", "/twin_a/safety/status"}
            advertised = advertised_topics(port, wanted, 30.0)
            assert wanted <= advertised, advertised
        children = supervised_processes(launch.pid)
        assert len(children) == 3, children
        launch.send_signal(signal.SIGINT)
        out, _ = launch.communicate(timeout=30)
    finally:
        launch.kill()
    assert launch.returncode == 0, out
    assert f"on ROS domain {domain} (ROS_DOMAIN_ID)" in out
    assert "[twin_a/rollwing_sim]" in out and "[twin_b/rollwing_sim]" in out
    assert "Traceback" not in out
    assert not [pid for pid in children if os.path.exists(f"/proc/{pid}")]


def test_the_experiment_file_runs_a_sweep_to_its_end(tmp_path: Path) -> None:
    """rollwing-launch experiment: the sweep (on_exit: shutdown) ends the launch with its exit
    code once its result is out; the bag holds the run and the domain it ran on."""
    from rollwing_ros.bag.reader import read_bag

    prof = tmp_path / "quick.yaml"
    prof.write_text(QUICK)
    bag = tmp_path / "bag"
    domain = fresh_domain_id()
    launch = launcher(
        "experiment", f"profile:={prof}", f"bag:={bag}", "time_scale:=0.0", domain=domain
    )
    try:
        out, _ = launch.communicate(timeout=180)
    finally:
        launch.kill()
    assert launch.returncode == 0, out
    assert "rollwing_sweep is marked on_exit: shutdown" in out, out
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["custom_data"]["rollwing.ros_domain_id"] == str(domain)
    result = read_bag(bag, ["/sweep/result"]).topic("/sweep/result")
    assert result and len(result[-1][1].points) == 4


def test_the_experiment_and_a_bridge_on_ros_domain_id_find_each_other(tmp_path: Path) -> None:
    """rollwing-experiment and rollwing-bridge started apart, ROS_DOMAIN_ID their only domain
    setting: the experiment says the domain, the bridge advertises the run's topics, and the
    bag records the domain."""

    prof = tmp_path / "quick.yaml"
    prof.write_text(QUICK)
    domain, port = fresh_domain_id(), free_port()
    env = {**ros_env(), "ROS_DOMAIN_ID": str(domain)}
    env.pop("ROLLWING_DOMAINS", None)
    bridge = subprocess.Popen(
        [sys.executable, "-m", "rollwing_ros.bridge", "--port", str(port)],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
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
            "run",
        ],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        wanted = {"/sweep/status", "/r30a/block", "/tunnel/state"}
        advertised = advertised_topics(port, wanted, 90.0)
        assert wanted <= advertised, advertised
        out, _ = exp.communicate(timeout=120)
    finally:
        exp.kill()
        bridge.send_signal(signal.SIGINT)
        bridge.wait(timeout=30)
    assert exp.returncode == 0, out
    assert f"experiment: ROS domain {domain} (ROS_DOMAIN_ID)" in out
    meta = yaml.safe_load((tmp_path / "run" / "metadata.yaml").read_text())
    assert meta["rosbag2_bagfile_information"]["custom_data"]["rollwing.ros_domain_id"] == str(
        domain
    )
