"""The sweep node's configuration errors (a real process)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from rollwing_ros.ros.launch import NodeSpec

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
