"""The nodes declare their parameters from their tables (rollwing_ros.ros.plumbing.node_params): a real node
started with the params file of ``--dump-params`` holds exactly those values and types, declares
nothing the help does not list, and describes each as the table does. Real processes, each on its
own domain."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
import yaml
from rcl_interfaces.msg import ParameterDescriptor
from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters
from rclpy.parameter import Parameter, parameter_value_to_python

from rollwing_ros.ros.nodes import gearing_node, sim_node, sweep_node
from rollwing_ros.ros.plumbing import node_cli
from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec, ros_env
from rollwing_ros.ros.plumbing.node_params import NodeParam, describe, descriptor

CLIS = {
    "rollwing_ros.sim_node": sim_node.CLI,
    "rollwing_ros.sweep_node": sweep_node.CLI,
    "rollwing_ros.gearing_node": gearing_node.CLI,
}

#: Other values of every type, nested names too, and strings YAML would misread unquoted.
CHANGES: dict[str, dict[str, Any]] = {
    "rollwing_ros.sim_node": {
        "state_rate": 50.0,
        "seed": 7,
        "own_clock": True,
        "tunnel.max_speed": 30.0,
        "r30a.adc_bits": 14,
    },
    "rollwing_ros.sweep_node": {"span": 0.2, "judge_rate": 100.0, "wait_for_recorder": "true"},
    "rollwing_ros.gearing_node": {"u_max": 35.0, "hysteresis": 1.0, "wait_for_recorder": "1.5"},
}

#: Generous: a node may take tens of seconds to come up on a loaded two-core machine.
START = 120.0


def flat(tree: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """A params file's nested ros__parameters as dotted names."""
    out: dict[str, Any] = {}
    for key, value in tree.items():
        if isinstance(value, dict):
            out.update(flat(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def help_names(text: str) -> list[str]:
    """The parameter names of a help text (each entry's first line: NAME  TYPE ... default ...)."""
    lines = text.splitlines()
    return [ln.split()[0] for ln in lines if ln.startswith("  ") and "  default " in ln]


def ros_type(value: Any) -> int:
    return int(Parameter.Type.from_parameter_value(value).value)


def read_back(g: Graph, node: NodeProcess, name: str) -> dict[str, tuple[int, Any]]:
    """Every parameter of the running node ``name`` (its own services): type and value."""
    client = g.node.create_client(ListParameters, f"/{name}/list_parameters")
    assert g.spin_until(lambda: client.service_is_ready() or not node.alive(), START), node.log()
    assert node.alive(), node.log()
    listed = g.call(ListParameters, f"/{name}/list_parameters", ListParameters.Request(), START)
    assert listed is not None, node.log()
    names = list(listed.result.names)
    got = g.call(GetParameters, f"/{name}/get_parameters", GetParameters.Request(names=names))
    assert got is not None, node.log()
    return {
        n: (v.type, parameter_value_to_python(v)) for n, v in zip(names, got.values, strict=True)
    }


def descriptors(g: Graph, name: str, names: list[str]) -> dict[str, ParameterDescriptor]:
    req = DescribeParameters.Request(names=names)
    res = g.call(DescribeParameters, f"/{name}/describe_parameters", req)
    assert res is not None
    return dict(zip(names, res.descriptors, strict=True))


def start_with(module: str, path: Path, tmp_path: Path, domain: int) -> NodeProcess:
    return NodeProcess(
        NodeSpec(module, params_file=str(path)),
        domain_id=domain,
        log_path=str(tmp_path / f"{module}.log"),
    ).start()


def own(params: dict[str, tuple[int, Any]]) -> dict[str, tuple[int, Any]]:
    """Without what rclpy declares on every node."""
    return {k: v for k, v in params.items() if k not in node_cli.RCLPY_PARAMETERS}


@pytest.mark.ros
@pytest.mark.parametrize("module", CLIS)
def test_a_node_started_with_its_dump_holds_exactly_those_values(
    module: str, tmp_path: Path
) -> None:
    cli = CLIS[module]
    path = tmp_path / "params.yaml"
    dump = subprocess.run(
        [sys.executable, "-m", module, "--dump-params", str(path)],
        env=ros_env(fresh_domain_id()),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert dump.returncode == 0, dump.stderr
    dumped = flat(yaml.safe_load(path.read_text())[cli.node]["ros__parameters"])
    domain = fresh_domain_id()
    node = start_with(module, path, tmp_path, domain)
    try:
        with Graph(domain) as g:
            params = own(read_back(g, node, cli.node))
            described = descriptors(g, cli.node, list(params))
    finally:
        node.stop()
    assert params == {k: (ros_type(v), v) for k, v in dumped.items()}, node.log()
    # the help lists exactly what the node declares, in its order
    assert help_names(node_cli.help_text(cli)) == [p.name for p in cli.params()] == list(params)
    for p in cli.params():
        assert_described(described[p.name], p)
    assert "Traceback" not in node.log()


def assert_described(d: ParameterDescriptor, p: NodeParam) -> None:
    """The descriptor over ROS is the table's: description, read-only, dynamic typing, range."""
    want = descriptor(p)
    assert d.description == describe(p)
    assert (d.read_only, d.dynamic_typing) == (not p.runtime, p.dynamic_typing), p.name
    got_range = [(r.from_value, r.to_value) for r in [*d.floating_point_range, *d.integer_range]]
    want_range = [
        (r.from_value, r.to_value) for r in [*want.floating_point_range, *want.integer_range]
    ]
    assert got_range == want_range, p.name
    if p.lo is not None and not p.dynamic_typing and not isinstance(p.default, bool):
        assert got_range == [(p.lo, p.hi)], p.name


@pytest.mark.ros
@pytest.mark.parametrize("module", CLIS)
def test_changed_values_in_the_params_file_reach_the_node(module: str, tmp_path: Path) -> None:
    cli = CLIS[module]
    changes = CHANGES[module]

    def changed() -> list[node_cli.Section]:
        return [
            (h, [dataclasses.replace(p, default=changes.get(p.name, p.default)) for p in ps])
            for h, ps in cli.sections()
        ]

    path = tmp_path / "changed.yaml"
    node_cli.write_params(dataclasses.replace(cli, sections=changed), str(path))
    domain = fresh_domain_id()
    node = start_with(module, path, tmp_path, domain)
    try:
        with Graph(domain) as g:
            params = own(read_back(g, node, cli.node))
    finally:
        node.stop()
    for name, value in changes.items():
        assert params[name] == (ros_type(value), value), (name, node.log())
    assert {k: v for k, v in params.items() if k not in changes} == {
        p.name: (ros_type(p.default), p.default) for p in cli.params() if p.name not in changes
    }
