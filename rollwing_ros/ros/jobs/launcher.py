"""Run a launch file: every node it declares as a process of its own, until Ctrl-C (the library
behind ``rollwing-launch FILE [name:=value ...]``, as ``ros2 launch`` runs one).

The file is read by rollwing_ros.ros.plumbing.launch_file (the ROS 2 YAML format). The nodes
start in the file's order on one ROS domain (rollwing_ros.ros.plumbing.domains: ``--domain``,
else ``ROS_DOMAIN_ID``, else 0 as in ROS 2), printed at start; each node's output is shown
line by line behind ``[its label]``. Each node watches the launcher (ROLLWING_SUPERVISOR_PID),
so a launcher killed outright still takes its nodes down safely (the twin runs its tunnel down).

It ends on SIGINT or SIGTERM (every node is sent SIGINT, then SIGTERM and SIGKILL if it does not
stop), when a node marked ``on_exit: shutdown`` exits (with that node's exit code), or when every
node has exited (with the worst code). A node that fails is reported in one line with its exit
cause; the others run on, as in ros2 launch.

Exit codes: 0 stopped by Ctrl-C or every node ended well; 2 a launch file or argument that cannot
be run (one line, nothing started); otherwise the failing node's code.
"""

from __future__ import annotations

import signal
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import IO, Any

from rollwing_ros.ros.plumbing.domains import Domain
from rollwing_ros.ros.plumbing.launch import NodeProcess
from rollwing_ros.ros.plumbing.launch_file import LaunchDescription, LaunchedNode
from rollwing_ros.ros.plumbing.supervision import supervised_env

#: Seconds between two looks at the nodes.
POLL = 0.1


@dataclass
class Running:
    """A launched node and its process."""

    node: LaunchedNode
    process: NodeProcess
    echo: threading.Thread | None = None


def echo_lines(label: str, stream: IO[bytes], out: Callable[[str], None]) -> threading.Thread:
    """A thread that passes each line of ``stream`` to ``out`` behind ``[label]``."""

    def run() -> None:
        for raw in iter(stream.readline, b""):
            out(f"[{label}] {raw.decode(errors='replace').rstrip()}")
        stream.close()

    t = threading.Thread(target=run, name=f"echo {label}", daemon=True)
    t.start()
    return t


def command_line(node: LaunchedNode) -> str:
    """The node's command line, as the launcher runs it (for ``--print``)."""
    import shlex

    return shlex.join(["python", "-m", node.spec.module, *node.spec.argv()])


class Launch:
    """The processes of one launch description on one domain."""

    def __init__(
        self,
        description: LaunchDescription,
        domain: Domain,
        out: Callable[[str], None] | None = None,
    ):
        self.description = description
        self.domain = domain
        self.out = out or (lambda line: print(line, flush=True))
        self.running: list[Running] = []
        self._lock = threading.Lock()
        self.signal = 0

    def say(self, text: str) -> None:
        with self._lock:
            self.out(f"[launch] {text}")

    def start(self) -> None:
        self.say(
            f"{self.description.path.name}: {len(self.description.nodes)} node(s) on "
            f"{self.domain.describe()}"
        )
        for node in self.description.nodes:
            proc = NodeProcess(node.spec, domain_id=self.domain.id, env=supervised_env())
            proc.start(pipe=True)
            assert proc.proc is not None and proc.proc.stdout is not None
            echo = echo_lines(node.label, proc.proc.stdout, self._print)
            self.running.append(Running(node, proc, echo))
            self.say(f"started {node.label} (pid {proc.proc.pid}): {command_line(node)}")

    def _print(self, line: str) -> None:
        with self._lock:
            self.out(line)

    def wait(self) -> int:
        """Until a signal, an on_exit: shutdown node's end or every node's end; the exit code."""
        ended: set[str] = set()
        while True:
            if self.signal:
                self.say(f"{signal.Signals(self.signal).name}: stopping every node")
                self.stop()
                return 0
            for r in self.running:
                code = r.process.proc.poll() if r.process.proc is not None else None
                if code is None or r.node.label in ended:
                    continue
                ended.add(r.node.label)
                how = "ended" if code == 0 else f"failed (exit code {code})"
                self.say(f"{r.node.label} {how}")
                if r.node.shutdown_on_exit:
                    self.say(f"{r.node.label} is marked on_exit: shutdown: stopping the others")
                    self.stop()
                    return code
            if len(ended) == len(self.running):
                codes = [r.process.proc.returncode for r in self.running if r.process.proc]
                return max((abs(c) for c in codes), default=0)
            time.sleep(POLL)

    def stop(self) -> None:
        """SIGINT to every node at once, then wait for each (escalating)."""
        from rollwing_ros.ros.plumbing.launch import stop_together

        stop_together([r.process for r in self.running])
        for r in self.running:
            if r.echo is not None:
                r.echo.join(timeout=2.0)

    def on_signal(self, sig: int, _frame: Any) -> None:
        self.signal = sig


def run_launch(description: LaunchDescription, domain: Domain) -> int:
    """Start the description's nodes and supervise them until the end (module docstring)."""
    launch = Launch(description, domain)
    previous = {s: signal.signal(s, launch.on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        launch.start()
        return launch.wait()
    finally:
        if any(r.process.alive() for r in launch.running):
            launch.stop()
        for s, handler in previous.items():
            signal.signal(s, handler)
        sys.stdout.flush()
