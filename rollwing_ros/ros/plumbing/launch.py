"""Nodes described as data and started as separate processes (the wheels have no ros2 launch).

A :class:`NodeSpec` says what launch_ros's ``Node(package=, executable=, parameters=[{...}],
remappings=[...])`` says: the module to run, the node's name, its parameters as a dict, its
remappings and any plain arguments. :func:`ros_args` renders that to ``--ros-args`` in one place;
:class:`NodeProcess` starts it with this interpreter on a ROS domain and stops it.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from rollwing_ros.ros.plumbing.discovery import use_fast_discovery


def render_value(value: Any) -> str:
    """A parameter value as ``-p name:=VALUE`` needs it (YAML: true/false, numbers, [lists])."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(render_value(v) for v in value) + "]"
    return str(value)


def parse_assignments(items: list[str]) -> dict[str, str]:
    """``NAME:=VALUE`` strings (as on a ros2 command line) as a parameter dict; the value as
    written (ROS parses it). Raises ValueError for an item that is not an assignment."""
    out = {}
    for item in items:
        name, sep, value = item.partition(":=")
        if not sep or not name:
            raise ValueError(f"{item!r}: expected NAME:=VALUE")
        out[name] = value
    return out


def ros_args(
    parameters: Mapping[str, Any] | None = None,
    remappings: Mapping[str, str] | None = None,
    name: str | None = None,
    params_file: str | None = None,
    namespace: str | None = None,
) -> list[str]:
    """The ``--ros-args ...`` part of a command line ([] when there is nothing to say)."""
    out: list[str] = []
    if name is not None:
        out += ["-r", f"__node:={name}"]
    if namespace:
        out += ["-r", f"__ns:=/{namespace.strip('/')}"]
    for src, dst in (remappings or {}).items():
        out += ["-r", f"{src}:={dst}"]
    if params_file is not None:
        out += ["--params-file", params_file]
    for key, value in (parameters or {}).items():
        out += ["-p", f"{key}:={render_value(value)}"]
    return ["--ros-args", *out] if out else []


@dataclass(frozen=True)
class NodeSpec:
    """One node process: ``python -m module [arguments] --ros-args ...``."""

    module: str
    name: str | None = None
    parameters: Mapping[str, Any] = field(default_factory=dict)
    remappings: Mapping[str, str] = field(default_factory=dict)
    arguments: Sequence[str] = ()
    params_file: str | None = None
    namespace: str | None = None

    def argv(self) -> list[str]:
        """The arguments after ``python -m module``."""
        return [
            *self.arguments,
            *ros_args(
                self.parameters, self.remappings, self.name, self.params_file, self.namespace
            ),
        ]


def ros_env(domain_id: int | None = None, extra: Mapping[str, str] | None = None) -> dict[str, str]:
    """Environment for a child ROS process: same venv, discovery on this host only.

    The wheels' bootstrap re-executes Python with LD_LIBRARY_PATH set and marks that with
    _ROS_WHEELS_BOOTSTRAP_COMPLETE; the child must do its own bootstrap, so the mark is dropped.
    """
    env = dict(os.environ)
    env.pop("_ROS_WHEELS_BOOTSTRAP_COMPLETE", None)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    use_fast_discovery(env)
    env["PYTHONUNBUFFERED"] = "1"
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(domain_id)
    if extra:
        env.update(extra)
    return env


@dataclass
class NodeProcess:
    """One :class:`NodeSpec` started with the current interpreter on ``domain_id``."""

    spec: NodeSpec
    domain_id: int | None = None
    env: Mapping[str, str] | None = None
    log_path: str | None = None
    proc: subprocess.Popen[bytes] | None = field(default=None, init=False)

    def start(self, pipe: bool = False) -> NodeProcess:
        """Start the process; its output goes to ``log_path``, or to ``proc.stdout`` (a pipe the
        caller reads) with ``pipe``, or nowhere."""
        out: Any = subprocess.DEVNULL
        if pipe:
            out = subprocess.PIPE
        elif self.log_path:
            out = open(self.log_path, "wb")  # noqa: SIM115
        self.proc = subprocess.Popen(
            [sys.executable, "-m", self.spec.module, *self.spec.argv()],
            env=ros_env(self.domain_id, self.env),
            stdout=out,
            stderr=subprocess.STDOUT,
        )
        return self

    def alive(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def interrupt(self) -> None:
        """SIGINT, without waiting (:meth:`stop` with ``interrupted`` then waits)."""
        if self.alive():
            assert self.proc is not None
            self.proc.send_signal(signal.SIGINT)

    def stop(self, timeout: float = 5.0, interrupted: bool = False) -> int | None:
        """SIGINT (unless :meth:`interrupt` sent it: ``interrupted``), then SIGTERM, then SIGKILL,
        each after ``timeout`` s; returns the exit code."""
        p = self.proc
        if p is None:
            return None
        for sig in (signal.SIGINT, signal.SIGTERM):
            if p.poll() is not None:
                break
            if not (interrupted and sig == signal.SIGINT):
                p.send_signal(sig)
            try:
                p.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                continue
        if p.poll() is None:
            p.kill()
            p.wait()
        return p.returncode

    def log(self) -> str:
        if self.log_path and os.path.exists(self.log_path):
            with open(self.log_path, "rb") as f:
                return f.read().decode(errors="replace")
        return ""

    def __enter__(self) -> NodeProcess:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()


def stop_together(procs: list[NodeProcess], timeout: float = 5.0) -> None:
    """Stop ``procs`` at once: SIGINT to all, then wait for each (with :meth:`NodeProcess.stop`'s
    escalation); the wall time is the slowest one's, not their sum."""
    for p in procs:
        p.interrupt()
    for p in procs:
        p.stop(timeout, interrupted=True)
