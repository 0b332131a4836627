"""ROS 2 YAML launch files read by rollwing_ros.ros.plumbing.launch_file (no processes here)."""

from __future__ import annotations

from pathlib import Path

import pytest

from rollwing_ros.ros.plumbing.launch_file import (
    LaunchFileError,
    declared_arguments,
    launch_path,
    load_launch,
    shipped_launch_files,
)


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "test.launch.yaml"
    path.write_text(text)
    return path


def test_the_shipped_files_are_found_by_name() -> None:
    assert {"experiment", "two_twins"} <= set(shipped_launch_files())
    assert launch_path("experiment").is_file()


def test_the_experiment_file_renders_the_experiment_s_graph() -> None:
    """The nodes, their names, parameters and arguments as the experiment ran them in code
    before it was a file (own clock, real-time start, reliable sensors, the recorder's bag)."""
    desc = load_launch(launch_path("experiment"), {"bag": "/tmp/b", "r30a_rate": "500.0"})
    assert desc.labels() == ["rollwing_sim", "rollwing_recorder", "rollwing_sweep"]
    sim = desc.node("rollwing_sim").spec
    assert sim.module == "rollwing_ros.sim_node"
    assert sim.parameters == {
        "config": "experimental_rig",
        "own_clock": True,
        "time_scale": 1.0,
        "reliable_sensors": True,
        "r30a.sample_rate": 500.0,
    }
    assert desc.node("rollwing_recorder").spec.arguments == ("--output", "/tmp/b")
    sweep = desc.node("rollwing_sweep")
    assert sweep.shutdown_on_exit
    assert sweep.spec.parameters["wait_for_recorder"] == "rollwing_recorder"
    assert sweep.spec.parameters["exit_when_done"] is True
    # a node named as its executable names it is not remapped (rclpy warns when it is)
    assert sim.name is None and "__node:=" not in " ".join(sim.argv())
    both = load_launch(launch_path("experiment"), {"use_gearing": "true", "live": "true"})
    assert both.labels() == [
        "rollwing_sim",
        "rollwing_recorder",
        "rollwing_gearing",
        "rollwing_sweep",
        "rollwing_bridge",
    ]
    assert both.node("rollwing_bridge").spec.arguments == ("--port", "8765")


def test_two_twins_get_two_namespaces_and_one_bridge() -> None:
    desc = load_launch(launch_path("two_twins"), {"port": "9001"})
    assert desc.labels() == ["twin_a/rollwing_sim", "twin_b/rollwing_sim", "rollwing_bridge"]
    argv = desc.node("twin_b/rollwing_sim").spec.argv()
    assert "__ns:=/twin_b" in argv and "seed:=1" in argv and "__node:=rollwing_sim" not in argv


def test_substitutions_conditions_groups_and_remaps(tmp_path: Path) -> None:
    params = tmp_path / "p.yaml"
    params.write_text("/**:\n  ros__parameters: {seed: 3}\n")
    path = write(
        tmp_path,
        """launch:
- arg: {name: ns, default: outer}
- arg: {name: extra, default: "false"}
- let: {name: rate, value: "2$(var extra)"}
- node:
    pkg: rollwing_ros
    exec: rollwing-sim
    name: sim
    namespace: "$(var ns)"
    param:
    - {name: state_rate, value: "20.0"}
    - {name: label, value: "$(env ROLLWING_TEST_LABEL fallback)"}
    - {from: "$(dirname)/p.yaml"}
    remap:
    - {from: /tunnel/command, to: /operator/tunnel}
- node: {pkg: rollwing_ros, exec: recorder, if: "$(var extra)"}
- node: {pkg: rollwing_ros, exec: recorder, name: rec, unless: "$(var extra)"}
- group:
  - push-ros-namespace: {namespace: inner}
  - node: {pkg: rollwing_ros, exec: bridge, name: b, args: "--port 1 --topics '/a b'"}
""",
    )
    desc = load_launch(path, {"ns": "mine"}, env={})
    assert desc.labels() == ["mine/sim", "rec", "inner/b"]
    sim = desc.node("mine/sim").spec
    assert sim.parameters == {"state_rate": 20.0, "label": "fallback"}
    assert sim.params_file == str(params.resolve())
    assert sim.remappings == {"/tunnel/command": "/operator/tunnel"}
    assert sim.argv()[-len(["-p", "label:=fallback"]) :] == ["-p", "label:=fallback"]
    assert desc.node("inner/b").spec.arguments == ("--port", "1", "--topics", "/a b")
    assert [a.name for a in declared_arguments(path)] == ["ns", "extra"]


@pytest.mark.parametrize(
    ("text", "arguments", "message"),
    [
        ("launch: [{node: {pkg: other_pkg, exec: x}}]", {}, "only rollwing_ros"),
        ("launch: [{node: {pkg: rollwing_ros, exec: talker}}]", {}, "exec 'talker'"),
        ("launch: [{node: {pkg: rollwing_ros, exec: recorder, respawn: true}}]", {}, "respawn"),
        ("launch: [{include: {file: x}}]", {}, "unsupported entry 'include'"),
        ("launch: [{arg: {name: a}}]", {}, "argument 'a' is required"),
        ("launch: [{arg: {name: a, default: x}}]", {"b": "1"}, "unknown argument(s) b"),
        ("launch: [{let: {name: a, value: '$(var nope)'}}]", {}, "$(var nope)"),
        ("launch: [{let: {name: a, value: '$(command ls)'}}]", {}, "unsupported substitution"),
        ("launch: [{node: {pkg: rollwing_ros, exec: recorder, if: maybe}}]", {}, "not true/false"),
        (
            "launch: [{node: {pkg: rollwing_ros, exec: recorder, param: [{from: /no/file}]}}]",
            {},
            "no such file",
        ),
        (
            "launch:\n- node: {pkg: rollwing_ros, exec: recorder}\n"
            "- node: {pkg: rollwing_ros, exec: recorder}",
            {},
            "a second node 'recorder'",
        ),
        ("nodes: []", {}, "one key, launch"),
        ("launch: [unclosed", {}, "not YAML"),
    ],
)
def test_what_cannot_run_is_one_error_naming_file_and_entry(
    tmp_path: Path, text: str, arguments: dict[str, str], message: str
) -> None:
    path = write(tmp_path, text)
    with pytest.raises(LaunchFileError) as err:
        load_launch(path, arguments, env={})
    assert message in str(err.value) and str(path) in str(err.value)
    assert "\n" not in str(err.value)


def test_a_missing_file_names_the_shipped_ones(tmp_path: Path) -> None:
    with pytest.raises(LaunchFileError, match="shipped: experiment, two_twins"):
        load_launch(tmp_path / "nope.launch.yaml")
