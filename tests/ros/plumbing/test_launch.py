"""Nodes described as data, rendered to a command line in one place (rollwing_ros.ros.plumbing.launch)."""

from __future__ import annotations

import sys

from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec, render_value, ros_args


def test_values_render_as_ros_reads_them() -> None:
    assert [render_value(v) for v in (True, False, 3, 0.5, 1e-9, "rom", [1.0, 2.0])] == [
        "true",
        "false",
        "3",
        "0.5",
        "1e-09",
        "rom",
        "[1.0, 2.0]",
    ]


def test_a_node_spec_renders_name_remaps_params_file_and_parameters() -> None:
    spec = NodeSpec(
        "rollwing_ros.sim_node",
        name="twin2",
        parameters={"own_clock": True, "r30a.sample_rate": 1000.0},
        remappings={"/r30a": "/r30a_b"},
        arguments=("--flag",),
        params_file="p.yaml",
    )
    assert spec.argv() == [
        "--flag",
        "--ros-args",
        "-r",
        "__node:=twin2",
        "-r",
        "/r30a:=/r30a_b",
        "--params-file",
        "p.yaml",
        "-p",
        "own_clock:=true",
        "-p",
        "r30a.sample_rate:=1000.0",
    ]


def test_nothing_to_say_gives_no_ros_args() -> None:
    assert ros_args() == [] and NodeSpec("m", arguments=("--output", "b")).argv() == [
        "--output",
        "b",
    ]


def test_a_process_runs_with_this_interpreter_and_reports_its_exit_code(tmp_path) -> None:
    log = tmp_path / "log.txt"
    proc = NodeProcess(NodeSpec("platform"), log_path=str(log)).start()
    assert proc.proc is not None and proc.proc.args[0] == sys.executable
    proc.proc.wait(timeout=60)
    assert proc.stop() == 0 and not proc.alive()
