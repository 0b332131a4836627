"""Children that stop with the process that started them.

The experiment starts its nodes with ``ROLLWING_SUPERVISOR_PID`` set to its own pid
(:func:`supervised_env`). A node started that way watches its parent (:class:`ParentWatch`): when
the parent is gone, even killed by SIGKILL (the child is then re-parented), the node brings what
it owns to a safe state and exits: the twin runs the tunnel down first, the recorder finalises its
bag, the controllers stop. A node started by hand has no such variable and runs as it does.
(PR_SET_PDEATHSIG would deliver a signal instead, but a signal cannot wait for the tunnel to run
down; polling getppid costs a system call per check.)
"""

from __future__ import annotations

import os
from pathlib import Path

ENV = "ROLLWING_SUPERVISOR_PID"


def supervised_env() -> dict[str, str]:
    """The environment entry that makes a child watch this process."""
    return {ENV: str(os.getpid())}


class ParentWatch:
    """Whether the supervising process this one was started by is gone."""

    def __init__(self) -> None:
        raw = os.environ.get(ENV, "")
        self.pid = int(raw) if raw.isdigit() else None

    @property
    def supervised(self) -> bool:
        return self.pid is not None

    def gone(self) -> bool:
        """True once the parent is no longer the supervisor (it died: we were re-parented)."""
        return self.pid is not None and os.getppid() != self.pid


def supervised_processes(supervisor: int) -> list[int]:
    """Live processes started under ``supervisor`` (their environment names it: what
    :func:`supervised_env` sets), e.g. to find the children of a killed experiment (Linux)."""
    mark = f"{ENV}={supervisor}".encode()
    out = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            if mark in (d / "environ").read_bytes().split(b"\0"):
                stat = (d / "stat").read_text()
                if stat.rsplit(")", 1)[1].split()[0] != "Z":
                    out.append(int(d.name))
        except OSError:
            continue
    return out
