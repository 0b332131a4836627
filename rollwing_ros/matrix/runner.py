"""One run of a campaign: ``python -m rollwing_ros.experiment`` in its own process, on its own
ROS domain, its output in a log beside its bag; what it found comes back as a plain dict.

The run is a process of its own (with its twin, recorder and sweep controller under it), so a
run that fails, hangs or is killed takes nothing else with it: its exit code and the last lines
it wrote say why, and the campaign goes on. The same function is the task a Dask worker runs
(rollwing_ros.matrix.pool), so it takes and returns only plain data.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

#: Seconds a run gets beyond its experiment's own --timeout before it is killed.
KILL_GRACE = 60.0
_POINTS = re.compile(r"\((\d+)/(\d+)")


def run_experiment(
    name: str,
    args: list[str],
    bags: str,
    domain: int,
    timeout: float = 600.0,
) -> dict[str, Any]:
    """Run one experiment (``args`` from rollwing_ros.matrix.spec.Run.experiment_args) with its
    bag in ``bags/<name>`` and its output in ``bags/<name>.log``; never raises.

    Returns ``{"name", "ok", "exit_code", "cause", "wall_s", "started", "ended", "bag", "log",
    "comparison", "host"}`` (``started``/``ended``: epoch seconds): ``comparison`` is the run's comparison.json entry (None if there is none),
    ``cause`` the reason a run failed ("" for a run that did not).
    """
    out = Path(bags)
    out.mkdir(parents=True, exist_ok=True)
    log = out / f"{name}.log"
    bag = out / name
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(domain)  # (the experiment honours it)
    cmd = [
        sys.executable,
        "-m",
        "rollwing_ros.experiment",
        *args,
        "--bags",
        str(out),
        "--timeout",
        f"{timeout:g}",
    ]
    t0 = time.time()
    code: int | None
    with open(log, "wb") as f:
        try:
            proc = subprocess.Popen(cmd, stdout=f, stderr=subprocess.STDOUT, env=env)
        except OSError as err:
            return _result(name, None, f"could not start: {err}", t0, bag, log)
        try:
            code = proc.wait(timeout=timeout + KILL_GRACE)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
            code = None
    if code is None:
        return _result(name, None, f"killed after {timeout + KILL_GRACE:.0f} s", t0, bag, log)
    return _result(name, code, "" if code == 0 else cause_of(log, code), t0, bag, log)


def _result(
    name: str, code: int | None, cause: str, t0: float, bag: Path, log: Path
) -> dict[str, Any]:
    comparison = None
    path = bag / "comparison.json"
    if path.is_file():
        try:
            comparison = json.loads(path.read_text())[0]
        except (OSError, ValueError, IndexError, KeyError):
            cause = cause or f"{path} is unreadable"
    return {
        "name": name,
        "ok": code == 0 and comparison is not None,
        "exit_code": code,
        "cause": cause,
        "wall_s": time.time() - t0,
        "started": t0,
        "ended": time.time(),
        "bag": str(bag),
        "log": str(log),
        "comparison": comparison,
        "host": os.uname().nodename,
    }


def cause_of(log: Path, code: int) -> str:
    """Why a run ended with ``code``: its last line that says so, else its last line."""
    lines = [ln.strip() for ln in tail(log).replace("\r", "\n").splitlines() if ln.strip()]
    for i in range(len(lines) - 1, -1, -1):
        if lines[i].startswith(("experiment failed:", "experiment:")):
            # a line that ends in ':' is followed by what it introduces (a process's last words)
            said = " ".join(lines[i : i + 3]) if lines[i].endswith(":") else lines[i]
            return f"exit {code}: {said}"
    return f"exit {code}: {lines[-1]}" if lines else f"exit {code} (no output)"


def tail(path: str | Path, size: int = 4096) -> str:
    """The last ``size`` bytes of a file as text ("" if it cannot be read)."""
    try:
        with open(path, "rb") as f:
            f.seek(0, os.SEEK_END)
            f.seek(max(0, f.tell() - size))
            return f.read().decode(errors="replace")
    except OSError:
        return ""


#: What a run's log says once its recording is over (the experiment's line; its comparison and
#: figure follow).
RECORDED = " recorded in "


def recorded(log: str | Path) -> bool:
    """Whether a run's log says its recording is over."""
    return RECORDED in tail(log)


def points_done(log: str | Path) -> tuple[int, int] | None:
    """(points done, points) from a run's progress line in its log, or None before the first."""
    text = tail(log, 1024)
    found = _POINTS.findall(text)
    if not found:
        return None
    done, total = found[-1]
    return int(done), int(total)
