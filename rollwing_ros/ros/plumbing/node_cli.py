"""A node's own command line, before ``--ros-args``: ``-h/--help`` lists its parameters and
``--dump-params FILE`` writes them at their defaults as a ROS 2 params file. Both read the tables
the node declares from (rollwing_ros.ros.plumbing.node_params) and return before rclpy is initialised.
After them, :func:`init_ros` initialises rclpy for every node and tool that takes ``--ros-args``
(sim, sweep, gearing, recorder, replay): a malformed ``--ros-args`` (``-p NAME`` without
``:=VALUE``, a broken ``--params-file``) is one line naming what rcl could not parse, and exit 2,
not rcl's traceback; a ``--params-file`` that cannot be opened is said so before rclpy starts.

The params file is the canonical form that ``ros2 param dump`` writes, dotted names nested::

    rollwing_sim:
      ros__parameters:
        own_clock: false
        tunnel:
          max_speed: 40.0

Floats are written as floats (``4.0``) and strings that YAML would read as something else
quoted, so ``--ros-args --params-file FILE`` gives the node exactly these values and types.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
import tempfile
import textwrap
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, NoReturn

import yaml
from rclpy._rclpy_pybind11 import RCLError

from rollwing_ros.ros.plumbing.discovery import rclpy_init
from rollwing_ros.ros.plumbing.node_params import NodeParam

#: A heading and the parameters under it, in the order the node declares them.
Section = tuple[str, Sequence[NodeParam]]

#: What rclpy declares on every node besides the node's own parameters.
RCLPY_PARAMETERS = ("use_sim_time", "start_type_description_service")

WIDTH = 79


class UsageError(Exception):
    """A bad command-line argument (exit 2)."""


@dataclass(frozen=True)
class NodeCli:
    """What ``--help`` and ``--dump-params`` say about one node."""

    node: str  # the node's name (the params file's top-level key)
    module: str  # python -m MODULE
    summary: str  # one paragraph
    sections: Callable[[], Sequence[Section]]  # the parameter tables, defaults resolved

    def params(self) -> list[NodeParam]:
        """Every parameter, in declaration order."""
        return [p for _, params in self.sections() for p in params]


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise UsageError(message)


def _parser(cli: NodeCli) -> _Parser:
    parser = _Parser(prog=f"python -m {cli.module}", add_help=False, allow_abbrev=False)
    parser.add_argument("-h", "--help", action="store_true")
    parser.add_argument("--dump-params", metavar="FILE")
    return parser


def node_arguments(argv: Sequence[str]) -> list[str]:
    """The arguments of a ``sys.argv``-style list that come before ``--ros-args``."""
    args = list(argv[1:])
    return args[: args.index("--ros-args")] if "--ros-args" in args else args


def handle(cli: NodeCli, argv: Sequence[str]) -> int | None:
    """Serve ``--help`` or ``--dump-params`` (the exit code), or None: run the node."""
    try:
        opts = _parser(cli).parse_args(node_arguments(argv))
    except UsageError as err:
        print(f"{cli.node}: {err} (see --help)", file=sys.stderr)
        return 2
    if opts.help:
        sys.stdout.write(help_text(cli))
        return 0
    if opts.dump_params is None:
        return None
    try:
        write_params(cli, opts.dump_params)
    except OSError as err:
        print(
            f"{cli.node}: cannot write {opts.dump_params!r}: {err.strerror or err}", file=sys.stderr
        )
        return 2
    return 0


# ------------------------------------------------------------------ rclpy.init
#: The source locations rcl appends to its messages (", at /project/src/rcl/arguments.c:352").
_RCL_LOCATION = re.compile(r",? at /\S+:\d+")


def rcl_reason(err: BaseException) -> str:
    """rcl's message as one line: without rclpy's prefix and rcl's source locations."""
    text = str(err).removeprefix("failed to initialize rcl: ")
    text = _RCL_LOCATION.sub("", text)
    return " ".join(text.split()).rstrip(" ,.")


def init_ros(name: str, args: Sequence[str], **kwargs: Any) -> int | None:
    """``rclpy.init(args=args, **kwargs)`` (through the project's discovery profile); on a
    command line rcl refuses, print ``name: bad --ros-args: <what rcl said>`` and return 2.

    rcl parses ``--ros-args`` (and reads every ``--params-file``) inside ``rclpy.init``, so this
    is where ``-p time_scale`` (no ``:=VALUE``), ``--params-file`` without a path, a missing file
    or a file that is not YAML fail; its message already names the rule or the file. rcl also
    logs "Failed to parse global arguments" to the standard error itself, a second line: what it
    writes there during the call is held back, dropped on failure and passed on otherwise.
    A params file that cannot be opened is said before rclpy is touched, with the system's
    reason (:func:`unreadable_params_file`; rcl only says "Error opening YAML file").
    """
    reason = unreadable_params_file(args)
    if reason is not None:
        print(f"{name}: bad --ros-args: {reason}", file=sys.stderr, flush=True)
        return 2
    with _HeldStderr() as held:
        try:
            rclpy_init(args=list(args), **kwargs)
        except RCLError as err:
            held.drop()
            reason = rcl_reason(err)
    if reason is None:
        return None
    print(f"{name}: bad --ros-args: {reason}", file=sys.stderr, flush=True)
    return 2


def params_files(args: Sequence[str]) -> list[str]:
    """The paths given to ``--params-file`` inside the ``--ros-args`` sections of ``args`` (each
    section runs to ``--`` or the end; a flag without a path is rcl's to refuse)."""
    out, inside = [], False
    for i, a in enumerate(args):
        if a == "--ros-args":
            inside = True
        elif a == "--":
            inside = False
        elif inside and a == "--params-file" and i + 1 < len(args) and args[i + 1][:1] != "-":
            out.append(args[i + 1])
    return out


def unreadable_params_file(args: Sequence[str]) -> str | None:
    """``--params-file FILE: cannot read: <why>`` for the first params file of ``args`` that
    cannot be opened (missing, a directory, no permission), else None."""
    for path in params_files(args):
        try:
            with open(path, "rb"):
                pass
        except OSError as err:
            return f"--params-file {path}: cannot read: {err.strerror or err}"
    return None


class _HeldStderr:
    """File descriptor 2 sent to a temporary file while open (C libraries write there directly);
    on close the file's bytes go to the real standard error unless dropped."""

    def __init__(self) -> None:
        self.keep = True

    def drop(self) -> None:
        self.keep = False

    def __enter__(self) -> _HeldStderr:
        sys.stderr.flush()
        self.saved = os.dup(2)
        self.file = tempfile.TemporaryFile()
        os.dup2(self.file.fileno(), 2)
        return self

    def __exit__(self, *_exc: object) -> None:
        sys.stderr.flush()
        os.dup2(self.saved, 2)
        os.close(self.saved)
        if self.keep:
            self.file.seek(0)
            held = self.file.read()
            if held:
                os.write(2, held)
        self.file.close()


# ------------------------------------------------------------------ --help
def help_text(cli: NodeCli) -> str:
    """Usage, the summary and every parameter with type, unit, range, default and mutability."""
    lines = [
        f"usage: python -m {cli.module} [-h] [--dump-params FILE]",
        f"{' ' * 7}[--ros-args -p NAME:=VALUE ... --params-file FILE]",
        "",
        *textwrap.wrap(cli.summary, WIDTH),
        "",
        "options:",
        "  -h, --help           this help, then exit",
        "  --dump-params FILE   write every parameter at its default to FILE as a ROS 2",
        f"{' ' * 23}params file for --params-file ('-': standard output), then exit",
    ]
    for heading, params in cli.sections():
        lines += ["", f"{heading}:"]
        lines += [line for p in params for line in entry(p)]
    lines += [
        "",
        *textwrap.wrap(
            f"rclpy also declares {' and '.join(RCLPY_PARAMETERS)} on every node (not in the "
            "params file). 'start-up' parameters are read-only once the node runs.",
            WIDTH,
        ),
    ]
    return "\n".join(lines) + "\n"


def entry(p: NodeParam) -> list[str]:
    """One parameter: a line of facts, then its description indented."""
    unit = f" [{p.unit}]" if p.unit else ""
    when = "run time" if p.runtime else "start-up"
    head = f"  {p.name}  {type_name(p.default)}{unit}  range {value_range(p)}"
    head += f"  default {show(p.default)}{in_degrees(p)}  {when}"
    return [
        head,
        *textwrap.wrap(p.description, WIDTH, initial_indent=" " * 6, subsequent_indent=" " * 6),
    ]


def in_degrees(p: NodeParam) -> str:
    """An angle's default in degrees too (the rig configuration states them so)."""
    if p.unit == "rad" and isinstance(p.default, float) and p.default != 0.0:
        return f" (= {math.degrees(p.default):.6g} deg)"
    return ""


def type_name(value: Any) -> str:
    """The ROS parameter type of a value."""
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int):
        return "integer"
    if isinstance(value, float):
        return "double"
    return "string" if isinstance(value, str) else type(value).__name__


def value_range(p: NodeParam) -> str:
    """``lo..hi``, or ``any``."""
    if p.lo is None or p.hi is None:
        return "any"
    if isinstance(p.default, int) and not isinstance(p.default, bool):
        return f"{int(p.lo)}..{int(p.hi)}"
    return f"{p.lo:g}..{p.hi:g}"


def show(value: Any) -> str:
    """A default as the help shows it: YAML-like, strings in double quotes."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    return repr(value)


# ------------------------------------------------------------------ --dump-params
def params_document(cli: NodeCli) -> dict[str, Any]:
    """``{node: {ros__parameters: {...}}}`` with every default, dotted names nested."""
    tree: dict[str, Any] = {}
    for p in cli.params():
        *groups, leaf = p.name.split(".")
        level = tree
        for g in groups:
            level = level.setdefault(g, {})
        level[leaf] = p.default
    return {cli.node: {"ros__parameters": tree}}


def params_yaml(cli: NodeCli) -> str:
    """The params file's text."""
    head = f"# {cli.node}: every parameter at its default (python -m {cli.module} --help)\n"
    body = yaml.safe_dump(params_document(cli), sort_keys=False, width=1_000_000)
    return head + body


def write_params(cli: NodeCli, path: str) -> None:
    """Write the params file to ``path`` ('-': standard output)."""
    text = params_yaml(cli)
    if path == "-":
        sys.stdout.write(text)
        return
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
