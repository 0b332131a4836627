"""Start and stop the project's nodes as separate processes (the wheels have no ros2 launch)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field


def ros_env(domain_id: int | None = None, extra: Mapping[str, str] | None = None) -> dict[str, str]:
    """Environment for a child ROS process: same venv, discovery on this host only.

    The wheels' bootstrap re-executes Python with LD_LIBRARY_PATH set and marks that with
    _ROS_WHEELS_BOOTSTRAP_COMPLETE; the child must do its own bootstrap, so the mark is dropped.
    """
    env = dict(os.environ)
    env.pop("_ROS_WHEELS_BOOTSTRAP_COMPLETE", None)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env["PYTHONUNBUFFERED"] = "1"
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(domain_id)
    if extra:
        env.update(extra)
    return env


@dataclass
class NodeProcess:
    """One node started as ``python -m module [args]`` with the current interpreter."""

    module: str
    args: Sequence[str] = ()
    domain_id: int | None = None
    env: Mapping[str, str] | None = None
    log_path: str | None = None
    proc: subprocess.Popen[bytes] | None = field(default=None, init=False)

    def start(self) -> NodeProcess:
        out = open(self.log_path, "wb") if self.log_path else subprocess.DEVNULL  # noqa: SIM115
        self.proc = subprocess.Popen(
            [sys.executable, "-m", self.module, *self.args],
            env=ros_env(self.domain_id, self.env),
            stdout=out,
            stderr=subprocess.STDOUT,
        )
        return self

    def alive(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def stop(self, timeout: float = 5.0) -> int | None:
        """SIGINT, then SIGTERM, then SIGKILL; returns the exit code."""
        p = self.proc
        if p is None:
            return None
        for sig in (signal.SIGINT, signal.SIGTERM):
            if p.poll() is not None:
                break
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
