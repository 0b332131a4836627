"""ROS 2 params files read without ROS (rollwing_ros.config.params_file), and the tools that take
one with ``--params-file`` (experiment, calibrate) refusing a missing one in one line, exit 2,
before anything runs or is written (issue 24, item 4c)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from rollwing_ros.config.params_file import ParamsFileError, read_params_file

REF = Path(__file__).resolve().parents[2] / "bags" / "reference" / "ref_r0_flexible"


def test_the_nodes_section_over_every_nodes_flattened(tmp_path: Path) -> None:
    p = tmp_path / "p.yaml"
    p.write_text(
        "/**: {ros__parameters: {time_scale: 2.0, qos_overrides: {x: 1}}}\n"
        "rollwing_sim: {ros__parameters: {tunnel: {max_speed: 30.0}, time_scale: 0.0}}\n"
    )
    assert read_params_file(p) == {"time_scale": 0.0, "tunnel.max_speed": 30.0}


@pytest.mark.parametrize(
    "text,says",
    [
        (None, "cannot read: No such file or directory"),
        ("a: [\n", "not valid YAML"),
        ("- 1\n", "expected a mapping at the top level"),
        ("other_node: {ros__parameters: {}}\n", "no parameters for rollwing_sim"),
        ("rollwing_sim: {time_scale: 1.0}\n", "rollwing_sim: expected a mapping with ros__param"),
    ],
)
def test_an_unusable_file_names_itself_and_the_problem(
    tmp_path: Path, text: str | None, says: str
) -> None:
    p = tmp_path / "params.yaml"
    if text is not None:
        p.write_text(text)
    with pytest.raises(ParamsFileError) as err:
        read_params_file(p)
    assert isinstance(err.value, ValueError)
    assert str(err.value).startswith(f"{p}: ") and says in str(err.value)


def test_the_tools_refuse_a_missing_params_file_in_one_line(tmp_path: Path) -> None:
    """experiment and calibrate as a user runs them, side by side: exit 2, one stderr line
    naming the file, nothing recorded or written. (The nodes' --ros-args --params-file:
    tests/ros/plumbing/test_node_cli.py.)"""
    missing = tmp_path / "none.yaml"
    commands = {
        "experiment": ["--params-file", str(missing), "--bags", str(tmp_path / "bags")],
        "calibrate": [str(REF), "--params-file", str(missing), "--out", str(tmp_path / "cal")],
    }
    procs = {
        tool: subprocess.Popen(
            [sys.executable, "-m", f"rollwing_ros.{tool}", *args],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for tool, args in commands.items()
    }
    for tool, proc in procs.items():
        out, err = proc.communicate(timeout=60)
        assert proc.returncode == 2, (tool, err)
        assert err == f"{tool}: {missing}: cannot read: No such file or directory\n", err
        assert "Traceback" not in out
    assert sorted(p.name for p in tmp_path.iterdir()) == []
