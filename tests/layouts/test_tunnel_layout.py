"""The Foxglove layout shipped with the package (rollwing_ros/layouts/tunnel.json) cannot rot: it
parses, its panels are all placed, and every topic and field it names is one the nodes publish,
with the field in the message definition (numeric where a Plot draws it)."""

from __future__ import annotations

import ast
import json
import re
from pathlib import Path
from typing import Any

from rollwing_ros.interfaces.definitions import PRIMITIVES, msg_text

PKG = Path(__file__).resolve().parents[2] / "rollwing_ros"
LAYOUT = PKG / "layouts" / "tunnel.json"
NUMERIC = PRIMITIVES - {"string", "wstring"}
PATH_KEYS = {"value", "topicPath", "topicToRender", "diffTopicPath"}


def _literal_calls(method: str) -> dict[str, str]:
    """Name -> ROS type of every ``<method>(Type, "literal name", ...)`` in the nodes."""
    out: dict[str, str] = {}
    for f in (PKG / "ros").rglob("*.py"):
        tree = ast.parse(f.read_text())
        types = {
            a.asname or a.name: f"{n.module.replace('.', '/')}/{a.name}"
            for n in ast.walk(tree)
            if isinstance(n, ast.ImportFrom) and n.module and n.module.endswith((".msg", ".srv"))
            for a in n.names
        }
        for n in ast.walk(tree):
            if (
                isinstance(n, ast.Call)
                and isinstance(n.func, ast.Attribute)
                and n.func.attr == method
                and len(n.args) >= 2
                and isinstance(n.args[0], ast.Name)
                and n.args[0].id in types
                and isinstance(n.args[1], ast.Constant)
            ):
                out["/" + str(n.args[1].value).lstrip("/")] = types[n.args[0].id]
    return out


def published_topics() -> dict[str, str]:
    """Topic -> ROS type of every ``create_publisher(Type, "literal name", ...)`` in the nodes."""
    out: dict[str, str] = {}
    for f in (PKG / "ros").rglob("*.py"):
        tree = ast.parse(f.read_text())
        types = {
            a.asname or a.name: f"{n.module.replace('.', '/')}/{a.name}"
            for n in ast.walk(tree)
            if isinstance(n, ast.ImportFrom) and n.module and n.module.endswith(".msg")
            for a in n.names
        }
        for n in ast.walk(tree):
            if (
                isinstance(n, ast.Call)
                and isinstance(n.func, ast.Attribute)
                and n.func.attr == "create_publisher"
                and len(n.args) >= 2
                and isinstance(n.args[0], ast.Name)
                and n.args[0].id in types
                and isinstance(n.args[1], ast.Constant)
            ):
                out["/" + str(n.args[1].value).lstrip("/")] = types[n.args[0].id]
    return out


def fields(type_name: str) -> dict[str, str]:
    """Field name -> field type (pkg/msg/Type or a primitive, arrays as ``T[]``) of a message."""
    pkg = type_name.split("/")[0]
    out = {}
    for line in msg_text(type_name).splitlines():
        tokens = line.split("#", 1)[0].split()
        if len(tokens) < 2 or "=" in tokens[1] or (len(tokens) > 2 and tokens[2][0] == "="):
            continue  # blank, comment or constant
        ftype = re.sub(r"<=\d+", "", tokens[0])
        base = ftype.split("[", 1)[0]
        if base == "Header":
            base = "std_msgs/msg/Header"
        elif base not in NUMERIC | {"string", "wstring"} and "/" not in base:
            base = f"{pkg}/msg/{base}"
        elif base.count("/") == 1:
            base = base.replace("/", "/msg/")
        out[tokens[1]] = base + ("[]" if "[" in ftype else "")
    return out


def field_type(type_name: str, path: str) -> str:
    """The type at a dotted field path (``header.stamp.sec``); KeyError names what is missing."""
    current = type_name
    for name in path.split("."):
        name, index, _ = name.partition("[")
        known = fields(current.removesuffix("[]"))
        if name not in known:
            raise KeyError(f"{current} has no field {name!r} (it has {sorted(known)})")
        current = known[name]
        if index:  # an element (``[0]``) or every element (``[:]``) of an array
            if not current.endswith("[]"):
                raise KeyError(f"{name} of {type_name} is not an array")
            current = current.removesuffix("[]")
    return current


def message_paths(node: Any, key: str = "") -> list[tuple[str, str]]:
    """Every (key, message path) in the layout: series and x-axis values, panels' topics."""
    if isinstance(node, dict):
        return [p for k, v in node.items() for p in message_paths(v, k)]
    if isinstance(node, list):
        return [p for v in node for p in message_paths(v, key)]
    if key in PATH_KEYS and isinstance(node, str) and node.startswith("/"):
        return [(key, node)]
    return []


def tree_panels(node: Any) -> set[str]:
    if isinstance(node, str):
        return {node}
    return tree_panels(node["first"]) | tree_panels(node["second"])


def layout() -> dict[str, Any]:
    return json.loads(LAYOUT.read_text())


def test_the_layout_parses_and_places_every_panel() -> None:
    data = layout()
    assert {"configById", "layout", "globalVariables", "userNodes"} <= set(data)
    assert tree_panels(data["layout"]) == set(data["configById"])
    types = {panel.split("!", 1)[0] for panel in data["configById"]}
    assert {"Plot", "RawMessages", "DiagnosticSummary"} <= types


def test_every_topic_and_field_it_names_exists() -> None:
    topics = published_topics()
    assert topics["/r30a"] == "rollwing_msgs/msg/R30AChannel"  # the table is read right
    paths = message_paths(layout())
    assert len(paths) >= 12
    for key, path in paths:
        topic, _, field = path.partition(".")
        assert topic in topics, f"{path}: no node publishes {topic} (published: {sorted(topics)})"
        if field:
            ftype = field_type(topics[topic], field)
            if key == "value":  # a Plot series or x axis draws numbers
                assert ftype in NUMERIC, f"{path} is {ftype}, not a number"


def test_the_engineers_panels_are_there() -> None:
    paths = {p for _, p in message_paths(layout())}
    assert {
        "/r30a.roll_rate",
        "/tunnel/state.airspeed",
        "/wing/state.twist",
        "/wing/state.eta_te",
        "/wing/state.eta_le",
        "/diagnostics",
        "/safety/status",
        "/sweep/status",
    } <= paths
    custom = [
        c for c in layout()["configById"].values() if c.get("xAxisVal") == "custom"
    ]  # the hysteresis loop: roll rate against airspeed
    assert any(
        c["xAxisPath"]["value"].endswith(".airspeed")
        and all(p["value"].endswith(".roll_rate") for p in c["paths"])
        for c in custom
    )


def test_the_field_resolver_refuses_what_is_not_there() -> None:
    assert field_type("rollwing_msgs/msg/R30AChannel", "header.stamp.sec") == "int32"
    try:
        field_type("rollwing_msgs/msg/R30AChannel", "rollrate")
    except KeyError as err:
        assert "roll_rate" in str(err)
    else:
        raise AssertionError("a missing field was accepted")


def test_an_r30a_trace_shows_in_a_fast_run() -> None:
    """Faster than real time the twin sends /r30a/block, not /r30a: a time plot of each block's
    first sample, and the latest block's samples by index."""
    plots = [c for k, c in layout()["configById"].items() if k.startswith("Plot!")]
    timed = {p["value"] for c in plots if c["xAxisVal"] == "timestamp" for p in c["paths"]}
    assert "/r30a/block.roll_rate[0]" in timed and "/r30a.roll_rate" in timed
    by_index = {p["value"] for c in plots if c["xAxisVal"] == "index" for p in c["paths"]}
    assert "/r30a/block.roll_rate[:]" in by_index


def test_the_control_panels_name_real_services_and_a_command_topic() -> None:
    configs = layout()["configById"]
    services = _literal_calls("create_service")
    called = {c["serviceName"]: c for k, c in configs.items() if k.startswith("CallService!")}
    assert {"/tunnel/estop", "/tunnel/reset"} <= set(called)
    for name, c in called.items():
        assert name in services, f"no node serves {name} (served: {sorted(services)})"
        assert services[name] == "std_srvs/srv/Trigger" and json.loads(c["requestPayload"]) == {}
    from rollwing_ros.ros.nodes.bridge.client_publish import COMMANDS  # what a viewer may send

    (publish,) = [c for k, c in configs.items() if k.startswith("Publish!")]
    topic, datatype = publish["topicName"], publish["datatype"]
    cls = COMMANDS[topic][0]
    assert topic == "/tunnel/command" and datatype == f"rollwing_msgs/msg/{cls.__name__}"
    for key in json.loads(publish["value"]):
        field_type(datatype, key)  # every field it sends exists
    assert any(k.startswith("Parameters!") for k in configs)


def test_time_plots_use_the_stamps_of_sim_time() -> None:
    """Plots against time use each message's header stamp (the twin's time, exact per message):
    the receive time is the newest /clock at reception, coarse when the twin runs fast."""
    topics = published_topics()
    for key, c in layout()["configById"].items():
        if key.startswith("Plot!") and c["xAxisVal"] == "timestamp":
            for p in c["paths"]:
                topic = p["value"].split(".", 1)[0]
                assert p["timestampMethod"] == "headerStamp", (key, p["value"])
                assert field_type(topics[topic], "header.stamp.sec") == "int32"
