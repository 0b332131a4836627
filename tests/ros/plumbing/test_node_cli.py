"""The nodes' own command line (rollwing_ros.ros.plumbing.node_cli): ``--help`` lists every parameter from
the tables the nodes declare from, ``--dump-params`` writes a params file that rclpy reads back
with the same values and types, and neither starts ROS. No ROS graph needed."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from rclpy.parameter import Parameter, parameter_dict_from_yaml_file

from rollwing_ros.ros.nodes import gearing_node, rig_params, sim_node, sweep_node
from rollwing_ros.ros.plumbing import node_cli
from rollwing_ros.ros.plumbing.graph import fresh_domain_id
from rollwing_ros.ros.plumbing.launch import ros_env
from rollwing_ros.ros.plumbing.node_params import NodeParam

NODES = {
    "rollwing_ros.sim_node": sim_node,
    "rollwing_ros.sweep_node": sweep_node,
    "rollwing_ros.gearing_node": gearing_node,
}


def table_names(module: str) -> list[str]:
    """The parameter names of the node's tables, as written in the code."""
    if module == "rollwing_ros.sim_node":
        return [p.name for p in rig_params.NODE_PARAMS] + [s.name for s in rig_params.SPECS]
    return [p.name for p in NODES[module].PARAMS]


def help_entries(text: str) -> dict[str, str]:
    """Each parameter's line of facts in a help text, by name."""
    out = {}
    for line in text.splitlines():
        if line.startswith("  ") and not line.startswith("   ") and "  default " in line:
            out[line.split()[0]] = line
    return out


def run_command(module: str, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", module, *args],
        env=ros_env(fresh_domain_id()),
        capture_output=True,
        text=True,
        timeout=120,
    )


@pytest.mark.parametrize("module", NODES)
def test_help_lists_every_declared_parameter_with_range_default_and_mutability(
    module: str,
) -> None:
    cli = NODES[module].CLI
    entries = help_entries(node_cli.help_text(cli))
    assert list(entries) == table_names(module) == [p.name for p in cli.params()]
    for p in cli.params():
        line = entries[p.name]
        assert f"range {node_cli.value_range(p)}" in line
        assert f"default {node_cli.show(p.default)}" in line
        assert line.endswith("run time" if p.runtime else "start-up")
        assert not p.unit or f"[{p.unit}]" in line


def test_sim_node_help_shows_the_rig_configuration_defaults() -> None:
    entries = help_entries(node_cli.help_text(sim_node.CLI))
    expected = {
        "tunnel.max_speed": "double [m/s]  range 0.1..200  default 40.0  run time",
        "safety.trip_twist": f"range 0.0001..1.5  default {math.radians(20.0)!r} (= 20 deg)",
        "r30a.adc_bits": "integer [bits]  range 4..32  default 16  start-up",
        "friction.breakaway_moment": "range -1..1  default -1.0  run time",
        "aero_model": 'string  range any  default "rom"  start-up',
        "config": 'default "experimental_rig"  start-up',
        "time_scale": "double  range 0..10000  default 1.0  run time",
        "seed": "range 0..2147483647  default 0",
        "torsional_stiffness": "[N m/rad]  range 1e-06..1e+06  default 0.3138128",
    }
    for name, facts in expected.items():
        assert facts in entries[name], entries[name]


def test_every_sim_parameter_with_a_unit_in_the_yaml_has_one() -> None:
    """Dimensional rig parameters state their unit (the rig configuration does)."""
    unitless = {
        "elastic_axis",
        "spring_locked",
        "gearing_ratio",
        "effectiveness.trailing_edge",
        "effectiveness.leading_edge",
        "lattice.km",
        "lattice.kn",
        "lattice.n_wake",
        "lattice.relaxation",
        "lattice.lift_slope_factor",
        "aero_model",
        "rom_modes",
    }
    assert {s.name for s in rig_params.SPECS if not s.unit} == unitless


def test_help_and_dump_do_not_initialise_ros(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    import rclpy
    from rclpy.node import Node

    def refuse(*_a: object, **_k: object) -> None:
        raise AssertionError("ROS initialised or a node created")

    monkeypatch.setattr(rclpy, "init", refuse)
    monkeypatch.setattr(Node, "__init__", refuse)
    for module in NODES.values():
        assert module.main(["node", "--help"]) == 0
        assert module.main(["node", "-h", "--ros-args", "-p", "x:=1"]) == 0
        assert module.main(["node", "--dump-params", str(tmp_path / "p.yaml")]) == 0
    out = capsys.readouterr()
    assert out.out.count("usage: python -m rollwing_ros.") == 6 and out.err == ""
    assert not rclpy.ok()


@pytest.mark.parametrize("module", NODES)
def test_dump_reads_back_through_rclpy_with_the_same_values_and_types(
    module: str, tmp_path: Path
) -> None:
    cli = NODES[module].CLI
    path = tmp_path / "params.yaml"
    node_cli.write_params(cli, str(path))
    read = parameter_dict_from_yaml_file(str(path), target_nodes=[cli.node])
    got = {name: Parameter.from_parameter_msg(msg) for name, msg in read.items()}
    assert list(got) == [p.name for p in cli.params()]
    for p in cli.params():
        assert got[p.name].value == p.default and type(got[p.name].value) is type(p.default)
    doc = yaml.safe_load(path.read_text())
    assert list(doc) == [cli.node] and list(doc[cli.node]) == ["ros__parameters"]


def test_dump_keeps_floats_floats_and_quotes_strings_yaml_would_misread() -> None:
    cli = node_cli.NodeCli(
        "n",
        "m",
        "s",
        lambda: [
            (
                "p",
                [
                    NodeParam("a.b", 4.0, "x"),
                    NodeParam("a.c", 1e-6, "x"),
                    NodeParam("s", "true", "x"),
                    NodeParam("t", "1.5", "x"),
                    NodeParam("e", "", "x"),
                    NodeParam("i", 3, "x"),
                ],
            )
        ],
    )
    text = node_cli.params_yaml(cli)
    assert "b: 4.0\n" in text and "c: 1.0e-06\n" in text and "i: 3\n" in text
    assert "s: 'true'\n" in text and "t: '1.5'\n" in text and "e: ''\n" in text


def test_dump_to_standard_output(capsys: pytest.CaptureFixture[str]) -> None:
    assert sweep_node.main(["node", "--dump-params", "-"]) == 0
    doc = yaml.safe_load(capsys.readouterr().out)
    assert doc["rollwing_sweep"]["ros__parameters"]["judge_rate"] == 200.0


@pytest.mark.parametrize(
    "args,message",
    [
        (["--dump-params"], "argument --dump-params: expected one argument"),
        (["--dump-params", "{tmp}/missing/p.yaml"], "No such file or directory"),
        (["--dump-params", "{tmp}"], "Is a directory"),
        (["--bogus"], "unrecognized arguments: --bogus"),
        (["extra"], "unrecognized arguments: extra"),
    ],
)
def test_a_bad_argument_is_one_line_and_exit_2(
    args: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["node", *(a.format(tmp=tmp_path) for a in args)]
    assert gearing_node.main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("rollwing_gearing: ") and message in err


def test_arguments_after_ros_args_are_not_ours() -> None:
    assert node_cli.node_arguments(["n", "-h", "--ros-args", "--dump-params"]) == ["-h"]
    assert node_cli.node_arguments(["n"]) == []


@pytest.mark.parametrize("flag", ["--help", "-h"])
def test_the_command_prints_help_and_exits_0(flag: str) -> None:
    proc = run_command("rollwing_ros.sim_node", flag)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("usage: python -m rollwing_ros.sim_node")
    assert set(help_entries(proc.stdout)) == set(table_names("rollwing_ros.sim_node"))
    assert "Traceback" not in proc.stderr and "rig '" not in proc.stderr + proc.stdout


def test_the_command_dumps_and_refuses_bad_arguments(tmp_path: Path) -> None:
    path = tmp_path / "sweep.yaml"
    ok = run_command("rollwing_ros.sweep_node", "--dump-params", str(path))
    assert ok.returncode == 0 and ok.stderr == "", ok.stderr
    assert yaml.safe_load(path.read_text())["rollwing_sweep"]["ros__parameters"]["profile"]
    for args in (["--dump-params"], ["--dump-params", str(tmp_path / "no" / "p.yaml")]):
        bad = run_command("rollwing_ros.sweep_node", *args)
        assert bad.returncode == 2, bad.stderr
        assert bad.stderr.count("\n") == 1 and bad.stderr.startswith("rollwing_sweep: ")


#: The malformed --ros-args that rcl refuses inside rclpy.init (issue 26: each was rcl's 19-line
#: traceback and exit 1), with what the one line must name.
BAD_ROS_ARGS = {
    "a -p without :=VALUE": (["-p", "time_scale"], "'-p time_scale'"),
    "--params-file without a path": (["--params-file"], "--params-file flag. No file path"),
    "a missing --params-file": (["--params-file", "{tmp}/none.yaml"], "{tmp}/none.yaml"),
    "a --params-file that is not YAML": (["--params-file", "{tmp}/broken.yaml"], "broken.yaml"),
}
#: Every command that takes --ros-args, with the name its messages start with.
ROS_ARGS_COMMANDS = {
    "rollwing_ros.sim_node": ("rollwing_sim", []),
    "rollwing_ros.sweep_node": ("rollwing_sweep", []),
    "rollwing_ros.gearing_node": ("rollwing_gearing", []),
    "rollwing_ros.recorder": ("rollwing_recorder", ["--output", "{tmp}/bag"]),
}


@pytest.mark.parametrize("case", BAD_ROS_ARGS)
@pytest.mark.parametrize("module", ROS_ARGS_COMMANDS)
def test_malformed_ros_args_are_one_line_and_exit_2(module: str, case: str, tmp_path: Path) -> None:
    """Each command, each malformed --ros-args: exit 2, exactly one line on stderr starting with
    the node's name and naming the rule or file rcl refused, no traceback, no bag written."""
    (tmp_path / "broken.yaml").write_text("a: [\n")
    name, own = ROS_ARGS_COMMANDS[module]
    args, named = BAD_ROS_ARGS[case]
    fill = [a.format(tmp=tmp_path) for a in (*own, "--ros-args", *args)]
    proc = run_command(module, *fill)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1, proc.stderr
    assert proc.stderr.startswith(f"{name}: bad --ros-args: "), proc.stderr
    assert named.format(tmp=tmp_path) in proc.stderr
    assert not (tmp_path / "bag").exists()


#: Start-up parameters the twin must refuse (issue 26, item 5), with what its one line must say:
#: sliding friction above breakaway (it was clipped to the breakaway while /rig/description said
#: 0.5), and a hard limit of the rig configuration raised (the over-speed trip stood on 200 m/s).
REFUSED_AT_START = {
    "sliding above breakaway": (
        ["friction.sliding_moment:=0.5", "friction.breakaway_moment:=0.1"],
        ["friction.sliding_moment 0.5 N m", "friction.breakaway_moment 0.1 N m"],
    ),
    "tunnel.max_speed above the hard limit": (
        ["tunnel.max_speed:=200.0"],
        ["tunnel.max_speed = 200 m/s", "hard limit of 40 m/s"],
    ),
    "max_deflection above the hard limit": (
        ["max_deflection:=0.5"],
        ["max_deflection = 0.5 rad", "hard limit of 0.349066 rad"],
    ),
}
#: Wall s the refusal may take: it comes before the rig is built, 1.3-1.5 s after launch on the
#: idle machine (Python, rclpy, the parameters); three times that and a margin for a loaded one.
#: A twin that took the values would run on (until this timeout).
REFUSAL_TIMEOUT = 30.0


@pytest.mark.parametrize("case", REFUSED_AT_START)
def test_the_twin_refuses_bad_start_up_parameters_in_one_line(case: str) -> None:
    """The process, as a user starts it: exit 2, one line on stderr starting with the node's
    name and naming the parameter and its value, no traceback, nothing started."""
    assignments, named = REFUSED_AT_START[case]
    args = [a for kv in assignments for a in ("-p", kv)]
    try:
        proc = subprocess.run(
            [sys.executable, "-m", "rollwing_ros.sim_node", "--ros-args", *args],
            env=ros_env(fresh_domain_id()),
            capture_output=True,
            text=True,
            timeout=REFUSAL_TIMEOUT,
        )
    except subprocess.TimeoutExpired as err:
        pytest.fail(f"the twin ran with {' '.join(args)} for {err.timeout:g} s: not refused")
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1, proc.stderr
    assert proc.stderr.startswith("rollwing_sim: "), proc.stderr
    for text in named:
        assert text in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr + proc.stdout
    assert "rig '" not in proc.stderr + proc.stdout  # its "rig '...' ready" line: not built


def test_rcl_reason_is_one_line_without_source_locations() -> None:
    err = RuntimeError(
        "failed to initialize rcl: Couldn't parse params file: '--params-file /x.yaml'. Error: "
        "Sequences can only be values and not keys in params. Error at line 1\n, at "
        "/project/src/parse.c:841, at /project/src/rcl/arguments.c:415"
    )
    assert node_cli.rcl_reason(err) == (
        "Couldn't parse params file: '--params-file /x.yaml'. Error: Sequences can only be "
        "values and not keys in params. Error at line 1"
    )


def test_params_files_are_those_inside_ros_args() -> None:
    args = ["--params-file", "mine", "--ros-args", "--params-file", "a.yaml", "-p", "x:=1"]
    assert node_cli.params_files([*args, "--", "--params-file", "b", "--ros-args"]) == ["a.yaml"]
    assert node_cli.params_files(["--ros-args", "--params-file"]) == []  # (rcl's to refuse)
    assert node_cli.params_files(["--ros-args", "--params-file", "-p"]) == []


#: Wall s the twin may take to refuse a missing params file: it comes before rclpy.init, after
#: the node's imports (about 2 s on the idle machine); a loaded machine gets a margin.
MISSING_FILE_TIMEOUT = 20.0


def test_a_missing_params_file_is_one_line_before_ros_starts() -> None:
    """``rollwing-sim --ros-args --params-file /nonexistent.yaml`` as a user types it (issue 24,
    item 4c): exit 2 in seconds, one stderr line naming the file and the system's reason (rcl
    alone says only "Error opening YAML file"), no traceback."""
    path = "/nonexistent.yaml"
    proc = subprocess.run(
        [sys.executable, "-m", "rollwing_ros.sim_node", "--ros-args", "--params-file", path],
        env=ros_env(fresh_domain_id()),
        capture_output=True,
        text=True,
        timeout=MISSING_FILE_TIMEOUT,
    )
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr == (
        f"rollwing_sim: bad --ros-args: --params-file {path}: cannot read: "
        "No such file or directory\n"
    )
    assert proc.stdout == ""


def test_a_params_file_that_will_not_open_is_said_with_the_reason(tmp_path: Path) -> None:
    """A directory, a missing file: the first that cannot be opened, with the system's words."""
    (tmp_path / "dir.yaml").mkdir()
    (tmp_path / "ok.yaml").write_text("{}\n")
    ok, folder = str(tmp_path / "ok.yaml"), str(tmp_path / "dir.yaml")
    assert node_cli.unreadable_params_file(["--ros-args", "--params-file", ok]) is None
    args = ["--ros-args", "--params-file", ok, "--params-file", folder, "--params-file", "/no"]
    assert node_cli.unreadable_params_file(args) == (
        f"--params-file {folder}: cannot read: Is a directory"
    )
