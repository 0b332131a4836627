"""The Foxglove layout shipped with the package (rollwing_ros/layouts/tunnel.json) cannot rot: it
parses, its panels are all placed (in one of its tabs: the control room, the live shadow), and
every topic and field it names is one the nodes publish, with the field in the message definition
(numeric where a Plot draws it or an Indicator compares it)."""

from __future__ import annotations

import ast
import json
import re
from functools import cache
from pathlib import Path
from typing import Any

from rollwing_ros.interfaces.definitions import PRIMITIVES, msg_text

PKG = Path(__file__).resolve().parents[2] / "rollwing_ros"
LAYOUT = PKG / "layouts" / "tunnel.json"
MSG_SRC = PKG.parent / "msgs_spec" / "rollwing_msgs" / "msg"
NUMERIC = PRIMITIVES - {"string", "wstring"}
#: The keys of message paths: a Plot's series and x axis (value), an Indicator's (path), a panel's
#: topic.
PATH_KEYS = {"value", "path", "topicPath", "topicToRender", "diffTopicPath"}
#: Keys whose message path must end in a number: what a Plot draws, what an Indicator compares.
NUMBER_KEYS = {"value", "path"}
#: The live shadow's topics (at the root whatever the measured twin's namespace), as its node
#: publishes them (rollwing_ros/shadow_live/node.py): the two must agree.
SHADOW_TOPICS = {
    "/shadow/state": "rollwing_msgs/msg/ShadowState",
    "/shadow/verdict": "rollwing_msgs/msg/ShadowVerdict",
    "/shadow/estimate": "rollwing_msgs/msg/ShadowEstimate",
    "/shadow/margins": "rollwing_msgs/msg/ShadowMargins",
}
#: The panels of each tab of the layout, by tab title.
CONTROL_ROOM = {
    "Plot!rollrate",
    "Plot!airspeed",
    "Plot!wing",
    "Plot!hysteresis",
    "Plot!sweep",
    "RawMessages!safety",
    "RawMessages!sweep",
    "DiagnosticSummary!diag",
    "Plot!r30ablock",
    "CallService!estop",
    "CallService!reset",
    "Publish!tunnel",
    "Parameters!params",
}
SHADOW_PANELS = {
    "Plot!shadowrollrate",
    "Plot!shadowresidual",
    "Plot!shadowmargins",
    "Indicator!shadowverdict",
    "RawMessages!shadowverdict",
    "RawMessages!shadowestimate",
}


def node_files() -> list[Path]:
    """The modules that hold nodes: ros/ and the live shadow's node."""
    return [*(PKG / "ros").rglob("*.py"), PKG / "shadow_live" / "node.py"]


def _literal_calls(method: str) -> dict[str, str]:
    """Name -> ROS type of every ``<method>(Type, "literal name", ...)`` in the nodes."""
    out: dict[str, str] = {}
    for f in node_files():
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
    for f in node_files():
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


@cache
def topics() -> dict[str, str]:
    """Topic -> ROS type of what the layout may show: the nodes' publishers, and the shadow's."""
    published = published_topics()
    for topic, type_name in SHADOW_TOPICS.items():
        assert published.get(topic) == type_name, (topic, published.get(topic))
    return {**SHADOW_TOPICS, **published}


def fields(type_name: str) -> dict[str, str]:
    """Field name -> field type (pkg/msg/Type or a primitive, arrays as ``T[]``) of a message."""
    return fields_of(type_name.split("/")[0], msg_text(type_name))


def fields_of(pkg: str, text: str) -> dict[str, str]:
    """The fields of a .msg text of package ``pkg``, as :func:`fields`."""
    out = {}
    for line in text.splitlines():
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


def tree_panels(node: Any, configs: dict[str, Any] | None = None) -> list[str]:
    """The panels placed in a layout tree, in order, and in each tab of a Tab panel in it (its
    tabs' layouts are in its config)."""
    if node is None:
        return []
    if isinstance(node, str):
        tabs = (configs or {}).get(node, {}).get("tabs", []) if node.startswith("Tab!") else []
        return [node] + [p for tab in tabs for p in tree_panels(tab.get("layout"), configs)]
    return tree_panels(node["first"], configs) + tree_panels(node["second"], configs)


def tab_panels(data: dict[str, Any]) -> dict[str, set[str]]:
    """The panels of each tab of the layout's Tab panel, by the tab's title."""
    (tab,) = [k for k in data["configById"] if k.startswith("Tab!")]
    assert data["layout"] == tab  # the tabs are the whole layout
    return {
        t["title"]: set(tree_panels(t["layout"], data["configById"]))
        for t in data["configById"][tab]["tabs"]
    }


def path_problems(data: dict[str, Any]) -> list[str]:
    """What is wrong with the message paths of a layout: a topic nobody publishes, a field its
    message does not have, a Plot series or Indicator that is not a number."""
    known = topics()
    problems = []
    for key, path in message_paths(data):
        topic, _, field = path.partition(".")
        if topic not in known:
            problems.append(f"{path}: no node publishes {topic} (published: {sorted(known)})")
            continue
        if field:
            try:
                ftype = field_type(known[topic], field)
            except KeyError as err:
                problems.append(f"{path}: {err.args[0]}")
                continue
            if key in NUMBER_KEYS and ftype not in NUMERIC:
                problems.append(f"{path} is {ftype}, not a number")
    return problems


def layout() -> dict[str, Any]:
    return json.loads(LAYOUT.read_text())


def test_the_layout_parses_and_places_every_panel() -> None:
    data = layout()
    assert {"configById", "layout", "globalVariables", "userNodes"} <= set(data)
    placed = tree_panels(data["layout"], data["configById"])
    assert len(placed) == len(set(placed)), "a panel placed twice"
    assert set(placed) == set(data["configById"])
    types = {panel.split("!", 1)[0] for panel in data["configById"]}
    assert {"Plot", "RawMessages", "DiagnosticSummary", "Indicator", "Tab"} <= types


def test_every_topic_and_field_it_names_exists() -> None:
    assert topics()["/r30a"] == "rollwing_msgs/msg/R30AChannel"  # the table is read right
    assert len(message_paths(layout())) >= 12
    assert path_problems(layout()) == []


def test_a_misspelt_topic_or_field_is_a_problem() -> None:
    """The check above fails on a name that is not there: a topic, a field, a nested field."""
    text = LAYOUT.read_text()
    for right, wrong, said in [
        ("/shadow/state.measured_roll_rate", "/shadow/state.measured_rollrate", "no field"),
        ("/shadow/margins.divergence_margin", "/shadow/margins.divergence_marg", "no field"),
        ('"/shadow/estimate"', '"/shadow/estimates"', "no node publishes"),
        ("/shadow/verdict.level", "/shadow/verdict.cause", "not a number"),
        ("/r30a.roll_rate", "/r30a.header.stamp.secs", "no field"),
    ]:
        assert right in text, right
        problems = path_problems(json.loads(text.replace(right, wrong, 1)))
        assert len(problems) == 1 and said in problems[0], (wrong, problems)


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
    known = topics()
    for key, c in layout()["configById"].items():
        if key.startswith("Plot!") and c["xAxisVal"] == "timestamp":
            for p in c["paths"]:
                topic = p["value"].split(".", 1)[0]
                assert p["timestampMethod"] == "headerStamp", (key, p["value"])
                assert field_type(known[topic], "header.stamp.sec") == "int32"


def test_the_control_room_and_the_shadow_each_have_a_tab() -> None:
    """The control room as it was, in the first tab (the one that opens); the shadow beside it,
    with every /shadow/ topic the layout names and none of the control room's."""
    data = layout()
    tabs = tab_panels(data)
    assert list(tabs) == ["Control room", "Shadow"]
    assert data["configById"][data["layout"]]["activeTabIdx"] == 0
    assert tabs == {"Control room": CONTROL_ROOM, "Shadow": SHADOW_PANELS}
    configs = data["configById"]
    for title, panels in tabs.items():
        for panel in panels:
            for _, path in message_paths(configs[panel]):
                assert path.startswith("/shadow/") == (title == "Shadow"), (title, panel, path)


def _msg_source(type_name: str) -> str:
    return (MSG_SRC / f"{type_name.rsplit('/', 1)[1]}.msg").read_text()


def _constants(type_name: str) -> dict[str, int]:
    """NAME -> value of the integer constants of a .msg source."""
    out = {}
    for line in _msg_source(type_name).splitlines():
        m = re.match(r"^\s*u?int\d+\s+([A-Z][A-Z0-9_]*)\s*=\s*(-?\d+)", line)
        if m:
            out[m.group(1)] = int(m.group(2))
    return out


def test_the_shadow_panels_show_fields_of_its_messages() -> None:
    """Each shadow panel names the fields of its message as the .msg sources define them (the
    installed definitions the resolver reads are the sources)."""
    from rollwing_ros.interfaces.definitions import layout as declarations

    for type_name in SHADOW_TOPICS.values():  # (comments aside)
        installed, source = msg_text(type_name), _msg_source(type_name)
        assert declarations(installed) == declarations(source), f"{type_name}: rebuild the msgs"
    configs = layout()["configById"]
    plotted = {
        k: [p["value"] for p in c["paths"]]
        for k, c in configs.items()
        if k in SHADOW_PANELS and k.startswith("Plot!")
    }
    assert plotted == {
        "Plot!shadowrollrate": [
            "/shadow/state.measured_roll_rate",
            "/shadow/state.predicted_roll_rate",
        ],
        "Plot!shadowresidual": [
            "/shadow/state.normalised_residual",
            "/shadow/state.cusum_high",
            "/shadow/state.cusum_low",
            "/shadow/state.threshold",
        ],
        "Plot!shadowmargins": [
            "/shadow/margins.reversal_margin",
            "/shadow/margins.divergence_margin",
            "/shadow/margins.stop_margin",
        ],
    }
    for panel in plotted:
        assert configs[panel]["xAxisVal"] == "timestamp"  # against the header stamps
        for value in plotted[panel]:
            topic, _, field = value.partition(".")
            declared = fields_of("rollwing_msgs", _msg_source(SHADOW_TOPICS[topic]))
            assert declared.get(field) == "float64", f"{value}: the .msg has {sorted(declared)}"
    shown = {c["topicPath"] for k, c in configs.items() if k.startswith("RawMessages!shadow")}
    assert shown == {"/shadow/verdict", "/shadow/estimate"}
    verdict = fields_of("rollwing_msgs", _msg_source(SHADOW_TOPICS["/shadow/verdict"]))
    assert {"level", "cause", "message"} <= set(verdict)  # what the engineer reads there


def test_the_verdict_indicator_colours_each_level() -> None:
    """The Indicator keyed on /shadow/verdict.level: OK green, WARN yellow, ERROR red, as the
    message's constants number them; grey until a verdict arrives."""
    ind = layout()["configById"]["Indicator!shadowverdict"]
    verdict = SHADOW_TOPICS["/shadow/verdict"]
    assert ind["path"] == "/shadow/verdict.level"
    assert fields_of("rollwing_msgs", _msg_source(verdict))["level"] == "uint8"
    levels = _constants(verdict)
    assert levels == {"OK": 0, "WARN": 1, "ERROR": 2}
    colours = {"OK": "#68e24a", "WARN": "#f5c518", "ERROR": "#d62728"}
    rules = ind["rules"]
    assert [(r["operator"], json.loads(r["rawValue"])) for r in rules] == [
        ("=", levels[name]) for name in colours
    ]
    for rule, (name, colour) in zip(rules, colours.items(), strict=True):
        assert rule["color"] == colour and rule["label"].startswith(f"{name}:")
    assert ind["style"] in ("bulb", "background") and ind["fallbackColor"] == "#a0a0a0"
