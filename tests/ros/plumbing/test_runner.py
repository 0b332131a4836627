"""The nodes' common main (ros/plumbing/runner.py), in a process of its own with real rclpy."""

from __future__ import annotations

import subprocess
import sys

import pytest

pytestmark = pytest.mark.ros

INTERRUPTED_BUILD = """
import sys
from rollwing_ros.ros.plumbing.runner import run_node

def make():
    raise KeyboardInterrupt  # (SIGINT while the node builds: its rig, its endpoints)

sys.exit(run_node(make, "rollwing_test", ["rollwing_test"]))
"""


def test_an_interrupt_while_the_node_builds_is_one_line_and_exit_130() -> None:
    out = subprocess.run(
        [sys.executable, "-c", INTERRUPTED_BUILD], capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 130, out.stderr
    assert "rollwing_test: interrupted while starting" in out.stderr
    assert "Traceback" not in out.stderr, out.stderr
