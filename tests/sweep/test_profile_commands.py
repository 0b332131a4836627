"""Every command that loads a ramp profile says a broken one in one line and exits 2 (issue 24,
item 4b): rollwing-experiment (--profile), rollwing-sweep (-p profile:=) and rollwing-campaign
(a matrix naming the profile). Real processes, run side by side; the sweep node on its own ROS
domain (it loads its profile after rclpy.init)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from rollwing_ros.ros.plumbing.graph import fresh_domain_id
from rollwing_ros.ros.plumbing.launch import ros_env
from rollwing_ros.sweep.profile import PROFILE_DIR

#: Wall s a refusal may take: each comes before anything runs (1-2 s on the idle machine).
TIMEOUT = 60.0


def test_each_command_refuses_a_profile_without_up_in_one_line(tmp_path: Path) -> None:
    text = (PROFILE_DIR / "r0_flexible.yaml").read_text()
    broken = tmp_path / "no_up.yaml"
    broken.write_text("\n".join(ln for ln in text.splitlines() if not ln.startswith("up:")))
    matrix = tmp_path / "matrix.yaml"
    matrix.write_text(f"runs:\n  - profile: {broken}\n")
    commands = {
        "experiment": (
            ["rollwing_ros.experiment", "--profile", str(broken), "--bags", str(tmp_path / "b")],
            "experiment: ",
        ),
        "sweep": (
            ["rollwing_ros.sweep_node", "--ros-args", "-p", f"profile:={broken}"],
            "rollwing_sweep: ",
        ),
        "campaign": (
            ["rollwing_ros.campaign", "--matrix", str(matrix), "--out", str(tmp_path / "c")],
            "campaign: ",
        ),
    }
    procs = {
        name: subprocess.Popen(
            [sys.executable, "-m", *args],
            env=ros_env(fresh_domain_id()),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for name, (args, _) in commands.items()
    }
    for name, proc in procs.items():
        out, err = proc.communicate(timeout=TIMEOUT)
        assert proc.returncode == 2, (name, err)
        assert err.count("\n") == 1, (name, err)
        assert err.startswith(commands[name][1]), (name, err)
        assert f"{broken}: up is missing" in err, (name, err)
        assert "Traceback" not in out + err
    assert not (tmp_path / "b").exists() and not (tmp_path / "c").exists()
