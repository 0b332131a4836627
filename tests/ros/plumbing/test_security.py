"""SROS2 asked for (rollwing_ros.ros.plumbing.security): Fast DDS is asked, and what it says is said in one
line; under Enforce nothing starts (exit 2, no traceback, no bag). Real processes, real Fast DDS."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from rollwing_ros.ros.plumbing import security
from rollwing_ros.ros.plumbing.graph import fresh_domain_id
from rollwing_ros.ros.plumbing.launch import ros_env

#: What the wheels' Fast DDS says when asked for a secured participant (its own words).
FAST_DDS_SAYS = "This Fast DDS version doesn't have the security libraries"


def secured_env(strategy: str) -> dict[str, str]:
    return ros_env(
        fresh_domain_id(), {"ROS_SECURITY_ENABLE": "true", "ROS_SECURITY_STRATEGY": strategy}
    )


def test_fast_dds_is_asked_and_its_answer_reported(monkeypatch: pytest.MonkeyPatch) -> None:
    """The answer is Fast DDS's (the old check printed a sentence of its own without asking)."""
    for k, v in secured_env("Permissive").items():
        monkeypatch.setenv(k, v)
    monkeypatch.delenv("ROS_SECURITY_KEYSTORE", raising=False)
    ok, said = security.ask_fast_dds()
    assert not ok and said.startswith(FAST_DDS_SAYS) and "\n" not in said
    fatal, message = security.security_problem() or (None, "")
    assert fatal is False and FAST_DDS_SAYS in message and "running UNSECURED" in message


@pytest.mark.parametrize(
    "command",
    [
        ["rollwing_ros.experiment"],
        ["rollwing_ros.sim_node"],
        ["rollwing_ros.recorder", "--output", "bags/x"],
        ["rollwing_ros.command", "status"],
    ],
)
def test_enforce_is_one_line_and_exit_2_and_starts_nothing(
    command: list[str], tmp_path: Path
) -> None:
    """Issue 26: the experiment under Enforce was rcl's 19-line traceback ("failed to initialize
    rcl: error not set": no keystore); now it is Fast DDS's answer in one line, and no bag."""
    proc = subprocess.run(
        [sys.executable, "-m", *command],
        env=secured_env("Enforce"),
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1, proc.stderr
    assert FAST_DDS_SAYS in proc.stderr and "Enforce no node can start" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert os.listdir(tmp_path) == []
