"""ROS 2 YAML launch files, read without the launch packages (the wheels have none).

The subset of the ``ros2 launch`` YAML format (launch_yaml, launch_ros) that a graph of this
project needs, with the same spelling, so that a file reads as any ROS user expects::

    launch:
    - arg: {name: profile, default: r0_flexible, description: the ramp profile}
    - let: {name: bag, value: "$(var bags)/$(var name)"}
    - node:
        pkg: rollwing_ros
        exec: sim_node
        name: rollwing_sim
        namespace: twin_a
        if: "$(var live)"            # or unless:
        on_exit: shutdown            # the launch ends when this node does
        args: "--output $(var bag)"
        param:
        - {name: own_clock, value: true}
        - {from: "$(var params_file)"}
        remap:
        - {from: /tunnel/command, to: /operator/tunnel}
    - group:                          # a namespace for every node inside
        - push-ros-namespace: {namespace: twin_b}
        - node: {...}

Substitutions: ``$(var NAME)``, ``$(env NAME)``, ``$(env NAME DEFAULT)``, ``$(find-pkg-share
rollwing_ros)`` (this package's folder) and ``$(dirname)`` (the launch file's folder). Conditions
are true for ``true``/``1`` and false for ``false``/``0`` (anything else is an error, as in
launch). ``exec`` names one of this package's executables (:data:`EXECUTABLES`, by module or by
console-script name). Anything outside the subset is a :class:`LaunchFileError` naming the file
and the entry, never silently ignored.

:func:`load_launch` returns the nodes as :class:`LaunchedNode` (a
rollwing_ros.ros.plumbing.launch.NodeSpec each); rollwing_ros.ros.jobs.launcher starts them.
"""

from __future__ import annotations

import os
import re
import shlex
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from rollwing_ros.ros.plumbing.launch import NodeSpec, parse_assignments

PACKAGE = "rollwing_ros"

#: This package's executables: ``exec`` as in its lib folder (the module's name) -> the module.
EXECUTABLES: dict[str, str] = {
    "sim_node": "rollwing_ros.sim_node",
    "sweep_node": "rollwing_ros.sweep_node",
    "gearing_node": "rollwing_ros.gearing_node",
    "recorder": "rollwing_ros.recorder",
    "replay": "rollwing_ros.replay",
    "bridge": "rollwing_ros.bridge",
    "shadow": "rollwing_ros.shadow",
}
#: The console-script names (pyproject.toml) of the same executables.
SCRIPT_NAMES: dict[str, str] = {
    "rollwing-sim": "sim_node",
    "rollwing-sweep": "sweep_node",
    "rollwing-gearing": "gearing_node",
    "rollwing-recorder": "recorder",
    "rollwing-replay": "replay",
    "rollwing-bridge": "bridge",
    "rollwing-shadow": "shadow",
}

#: The node name each executable gives its node. A ``name`` equal to it is not remapped: rclpy
#: warns ("Publisher already registered for node name", 4 times a node) when a node's name is
#: remapped to what it would be anyway; any other name is (``-r __node:=NAME``, as ros2 launch).
DEFAULT_NAMES: dict[str, str] = {
    "sim_node": "rollwing_sim",
    "sweep_node": "rollwing_sweep",
    "gearing_node": "rollwing_gearing",
    "recorder": "rollwing_recorder",
    "replay": "rollwing_replay",
    "bridge": "rollwing_bridge",
}

_NODE_KEYS = {"pkg", "exec", "name", "namespace", "ros_namespace", "param", "remap", "args"}
_NODE_KEYS |= {"if", "unless", "on_exit", "output"}
_SUBSTITUTION = re.compile(r"\$\(([^()]*)\)")


class LaunchFileError(ValueError):
    """A launch file that cannot be run; the message names the file and the entry."""


def launch_dir() -> Path:
    """The launch files shipped with the package (``$(find-pkg-share rollwing_ros)/launch``)."""
    return Path(str(resources.files(PACKAGE) / "launch"))


def launch_path(name: str) -> Path:
    """A shipped launch file by name (``experiment``, ``experiment.launch.yaml``) or a path."""
    path = Path(name)
    if path.suffix in (".yaml", ".yml") or path.exists() or os.sep in name:
        return path
    return launch_dir() / f"{name}.launch.yaml"


def shipped_launch_files() -> list[str]:
    """The names of the shipped launch files."""
    return sorted(p.name.removesuffix(".launch.yaml") for p in launch_dir().glob("*.launch.yaml"))


@dataclass(frozen=True)
class LaunchArg:
    """A declared argument: its default (None: it must be given) and description."""

    name: str
    default: str | None
    description: str = ""


@dataclass(frozen=True)
class LaunchedNode:
    """A node entry after substitution: its process as a NodeSpec, and whether the launch ends
    with it (``on_exit: shutdown``)."""

    label: str
    spec: NodeSpec
    shutdown_on_exit: bool = False


@dataclass
class LaunchDescription:
    """What a launch file declares and, with its arguments, runs."""

    path: Path
    args: list[LaunchArg] = field(default_factory=list)
    nodes: list[LaunchedNode] = field(default_factory=list)

    def node(self, label: str) -> LaunchedNode:
        """The node labelled ``label`` (its name, with its namespace if it has one)."""
        for n in self.nodes:
            if n.label == label:
                return n
        raise KeyError(f"{self.path.name}: no node '{label}' (has {', '.join(self.labels())})")

    def labels(self) -> list[str]:
        return [n.label for n in self.nodes]


class _Reader:
    """Walks a launch file's entries in order, substituting as launch does."""

    def __init__(self, path: Path, given: Mapping[str, str], env: Mapping[str, str]):
        self.path = path
        self.given = dict(given)
        self.env = env
        self.vars: dict[str, str] = {}
        self.out = LaunchDescription(path)
        self.used: set[str] = set()

    def fail(self, where: str, what: str) -> LaunchFileError:
        return LaunchFileError(f"{self.path}: {where}: {what}")

    # -- substitutions ------------------------------------------------------------------------
    def subst(self, value: Any, where: str) -> str:
        text = str(value)

        def one(m: re.Match[str]) -> str:
            words = m.group(1).split()
            if not words:
                raise self.fail(where, f"empty substitution in {text!r}")
            kind, rest = words[0], words[1:]
            if kind == "var" and len(rest) == 1:
                if rest[0] not in self.vars:
                    raise self.fail(where, f"$(var {rest[0]}): no such argument or let")
                return self.vars[rest[0]]
            if kind == "env" and len(rest) in (1, 2):
                if rest[0] in self.env:
                    return self.env[rest[0]]
                if len(rest) == 2:
                    return rest[1]
                raise self.fail(where, f"$(env {rest[0]}): not set and no default given")
            if kind == "find-pkg-share" and rest == [PACKAGE]:
                return str(Path(str(resources.files(PACKAGE))))
            if kind == "find-pkg-share":
                raise self.fail(where, f"$(find-pkg-share {' '.join(rest)}): only {PACKAGE} here")
            if kind == "dirname" and not rest:
                return str(self.path.resolve().parent)
            raise self.fail(where, f"unsupported substitution $({m.group(1)})")

        return _SUBSTITUTION.sub(one, text)

    def condition(self, entry: Mapping[str, Any], where: str) -> bool:
        for key, want in (("if", True), ("unless", False)):
            if key in entry:
                raw = self.subst(entry[key], where).strip().lower()
                if raw not in ("true", "1", "false", "0"):
                    raise self.fail(where, f"{key}: {raw!r} is not true/false")
                if (raw in ("true", "1")) != want:
                    return False
        return True

    # -- entries ------------------------------------------------------------------------------
    def entries(self, items: Any, namespace: str, where: str) -> None:
        if not isinstance(items, list):
            raise self.fail(where, "expected a list of entries")
        for i, item in enumerate(items):
            here = f"{where}[{i}]"
            if not isinstance(item, dict) or len(item) != 1:
                raise self.fail(here, "each entry is one of arg, let, node, group")
            ((kind, body),) = item.items()
            if kind == "arg":
                self.arg(body, here)
            elif kind == "let":
                self.let(body, here)
            elif kind == "node":
                self.node(body, namespace, f"{here} node")
            elif kind == "group":
                self.group(body, namespace, f"{here} group")
            else:
                raise self.fail(here, f"unsupported entry '{kind}' (arg, let, node, group)")

    def arg(self, body: Any, where: str) -> None:
        if not isinstance(body, dict) or "name" not in body:
            raise self.fail(where, "arg needs a name")
        name = str(body["name"])
        default = None if body.get("default") is None else self.subst(body["default"], where)
        self.out.args.append(LaunchArg(name, default, str(body.get("description", ""))))
        if name in self.given:
            self.vars[name] = self.given[name]
            self.used.add(name)
        elif default is not None:
            self.vars[name] = default
        else:
            raise self.fail(where, f"argument '{name}' is required: give {name}:=VALUE")

    def let(self, body: Any, where: str) -> None:
        if not isinstance(body, dict) or "name" not in body or "value" not in body:
            raise self.fail(where, "let needs a name and a value")
        self.vars[str(body["name"])] = self.subst(body["value"], where)

    def group(self, body: Any, namespace: str, where: str) -> None:
        if isinstance(body, dict):  # (launch_yaml also allows {scoped:, forwarding:, children:})
            if not self.condition(body, where):
                return
            body = body.get("children", [])
        if not isinstance(body, list):
            raise self.fail(where, "a group is a list of entries")
        inner, ns = [], namespace
        for item in body:
            if isinstance(item, dict) and "push-ros-namespace" in item:
                spec = item["push-ros-namespace"] or {}
                ns = _join(ns, self.subst(spec.get("namespace", ""), where))
            else:
                inner.append(item)
        saved = dict(self.vars)
        self.entries(inner, ns, where)
        self.vars = saved  # (scoped, launch's default)

    def node(self, body: Any, namespace: str, where: str) -> None:
        if not isinstance(body, dict):
            raise self.fail(where, "a node is a mapping")
        unknown = set(body) - _NODE_KEYS
        if unknown:
            raise self.fail(where, f"unsupported key(s) {', '.join(sorted(unknown))}")
        if not self.condition(body, where):
            return
        pkg = self.subst(body.get("pkg", ""), where)
        exe = self.subst(body.get("exec", ""), where)
        if pkg != PACKAGE:
            raise self.fail(where, f"pkg '{pkg}': only {PACKAGE}'s executables can run here")
        exe = SCRIPT_NAMES.get(exe, exe)
        if exe not in EXECUTABLES:
            raise self.fail(
                where, f"exec '{exe}': not an executable of {PACKAGE} ({', '.join(EXECUTABLES)})"
            )
        name = self.subst(body["name"], where) if "name" in body else None
        ns = _join(
            namespace, self.subst(body.get("namespace", body.get("ros_namespace", "")), where)
        )
        parameters: dict[str, Any] = {}
        params_file = None
        for p in body.get("param", []) or []:
            if not isinstance(p, dict):
                raise self.fail(where, "param entries are {name:, value:} or {from:}")
            if "from" in p:
                if params_file is not None:
                    raise self.fail(where, "one param file per node here")
                params_file = self.subst(p["from"], where)
                if not Path(params_file).is_file():
                    raise self.fail(where, f"params file {params_file}: no such file")
            elif "name" in p and "value" in p:
                parameters[str(p["name"])] = self.value(p["value"], where)
            else:
                raise self.fail(where, f"param {p}: needs name and value, or from")
        remaps = {}
        for r in body.get("remap", []) or []:
            if not isinstance(r, dict) or "from" not in r or "to" not in r:
                raise self.fail(where, "remap entries are {from:, to:}")
            remaps[self.subst(r["from"], where)] = self.subst(r["to"], where)
        args = shlex.split(self.subst(body.get("args", ""), where))
        on_exit = body.get("on_exit")
        if on_exit not in (None, "shutdown"):
            raise self.fail(where, f"on_exit: {on_exit!r} (only shutdown)")
        spec = NodeSpec(
            EXECUTABLES[exe],
            name=None if name == DEFAULT_NAMES.get(exe) else name,
            parameters=parameters,
            remappings=remaps,
            arguments=tuple(args),
            params_file=params_file,
            namespace=ns or None,
        )
        label = _join(ns, name or exe).lstrip("/")
        if label in self.out.labels():
            raise self.fail(where, f"a second node '{label}'")
        self.out.nodes.append(LaunchedNode(label, spec, on_exit == "shutdown"))

    def value(self, raw: Any, where: str) -> Any:
        """A parameter value: substituted strings are read as YAML, as ``-p`` reads them."""
        if isinstance(raw, str):
            text = self.subst(raw, where)
            return yaml.safe_load(text) if text.strip() else text
        if isinstance(raw, list):
            return [self.value(v, where) for v in raw]
        return raw


def _join(outer: str, inner: str) -> str:
    """A namespace inside another (an absolute inner one replaces it), without trailing slashes."""
    inner = inner.strip().rstrip("/")
    if inner.startswith("/"):
        return inner
    outer = outer.rstrip("/")
    return f"{outer}/{inner}" if inner else outer


def parse_launch_arguments(items: list[str]) -> dict[str, str]:
    """``name:=value`` items of a launch command line (launch.parse_assignments); LaunchFileError
    for anything else."""
    try:
        return parse_assignments(items)
    except ValueError as err:
        raise LaunchFileError(f"{err} (launch arguments are NAME:=VALUE)") from None


def _document(path: Path) -> list[Any]:
    """The ``launch:`` list of the file at ``path`` (LaunchFileError if it is not one)."""
    if not path.is_file():
        raise LaunchFileError(
            f"{path}: no such launch file (shipped: {', '.join(shipped_launch_files())})"
        )
    try:
        doc = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        raise LaunchFileError(f"{path}: not YAML: {str(err).splitlines()[0]}") from err
    if not isinstance(doc, dict) or set(doc) != {"launch"} or not isinstance(doc["launch"], list):
        raise LaunchFileError(f"{path}: a launch file is a mapping with one key, launch: a list")
    return doc["launch"]


def declared_arguments(path: Path | str) -> list[LaunchArg]:
    """The top-level arguments the file declares, defaults as written (``ros2 launch -s``)."""
    out = []
    for item in _document(Path(path)):
        body = item.get("arg") if isinstance(item, dict) else None
        if isinstance(body, dict) and "name" in body:
            default = body.get("default")
            out.append(
                LaunchArg(
                    str(body["name"]),
                    None if default is None else str(default),
                    str(body.get("description", "")),
                )
            )
    return out


def load_launch(
    path: Path | str,
    arguments: Mapping[str, str] | None = None,
    env: Mapping[str, str] | None = None,
) -> LaunchDescription:
    """The launch file at ``path`` read with ``arguments`` (``name: value``) and ``env`` (the
    environment for ``$(env ...)``, default this process's). Raises LaunchFileError naming the
    file and the entry for a missing file, bad YAML, an unknown argument or anything it cannot
    run."""
    path = Path(path)
    items = _document(path)
    reader = _Reader(path, arguments or {}, os.environ if env is None else env)
    reader.entries(items, "", "launch")
    unknown = set(reader.given) - {a.name for a in reader.out.args}
    if unknown:
        declared = ", ".join(a.name for a in reader.out.args) or "none"
        raise LaunchFileError(
            f"{path}: unknown argument(s) {', '.join(sorted(unknown))} (declared: {declared})"
        )
    return reader.out
