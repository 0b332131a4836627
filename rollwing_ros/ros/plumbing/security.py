"""SROS2 in this environment: asked of Fast DDS, and said in one line.

With ROS_SECURITY_ENABLE=true a node's participant is created by Fast DDS with the security
plugins, or not at all (ROS_SECURITY_STRATEGY=Enforce), or without them (Permissive). Whether this
Fast DDS can do it is asked of Fast DDS itself, not assumed: :func:`ask_fast_dds` creates one
secured participant in a child process (a keystore of the user's, ROS_SECURITY_KEYSTORE, or an
empty one so that rcl hands the question on) and reports what Fast DDS said. The Fast DDS of the
ROS 2 wheels says "This Fast DDS version doesn't have the security libraries": under Enforce no
node can start (exit 2, one line, instead of rcl's traceback or its "error not set" when there is
no keystore), under Permissive the nodes warn that they run unsecured. The probe runs only when
security is asked for (about a second, once per process). The claims of the interlock protect
against accidents, not adversaries.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

#: Wall seconds the probe may take (a Python start, rclpy's import, one participant).
PROBE_TIMEOUT = 60.0

#: The child that asks Fast DDS: one secured participant, its answer as JSON on stdout.
_PROBE = """
import json
import rclpy
from rclpy.context import Context
c = Context()
try:
    rclpy.init(args=[], context=c)
    try:
        rclpy.create_node(
            "rollwing_security_probe", context=c, enable_rosout=False,
            start_parameter_services=False,
        ).destroy_node()
        out = {"ok": True, "said": ""}
    finally:
        c.try_shutdown()
except Exception as err:
    out = {"ok": False, "said": str(err)}
print(json.dumps(out))
"""


class SecurityRefused(ValueError):
    """SROS2 asked for under Enforce, and Fast DDS cannot give it (the message says why)."""


def ask_fast_dds() -> tuple[bool, str]:
    """(whether a secured participant could be created, what rcl and Fast DDS said), from a child
    process under ROS_SECURITY_STRATEGY=Enforce."""
    from rollwing_ros.ros.plumbing.node_cli import rcl_reason

    with tempfile.TemporaryDirectory(prefix="rollwing_keystore_") as empty:
        env = dict(os.environ)
        env["ROS_SECURITY_ENABLE"] = "true"
        env["ROS_SECURITY_STRATEGY"] = "Enforce"
        if not env.get("ROS_SECURITY_KEYSTORE"):
            (Path(empty) / "enclaves").mkdir()
            env["ROS_SECURITY_KEYSTORE"] = empty
        try:
            proc = subprocess.run(
                [sys.executable, "-c", _PROBE],
                env=env,
                capture_output=True,
                text=True,
                timeout=PROBE_TIMEOUT,
            )
        except subprocess.TimeoutExpired:
            return False, f"no answer within {PROBE_TIMEOUT:g} s"
    try:
        answer = json.loads(proc.stdout.strip().splitlines()[-1])
    except (IndexError, ValueError):
        last = proc.stderr.strip().splitlines()[-1:] or [f"exit {proc.returncode}"]
        return False, f"the probe failed: {last[0]}"
    lines = str(answer["said"]).splitlines()
    said = rcl_reason(RuntimeError(". ".join(lines))).removeprefix("error creating node: ")
    return bool(answer["ok"]), said


def security_problem() -> tuple[bool, str] | None:
    """(fatal, message) when security is asked for and cannot be had; None when it is not asked
    for, or when Fast DDS creates a secured participant with the user's keystore."""
    if os.environ.get("ROS_SECURITY_ENABLE", "").lower() != "true":
        return None
    enforce = os.environ.get("ROS_SECURITY_STRATEGY", "").lower() == "enforce"
    ok, said = ask_fast_dds()
    if ok:
        if os.environ.get("ROS_SECURITY_KEYSTORE") or not enforce:
            return None
        return True, (
            "ROS_SECURITY_ENABLE=true with ROS_SECURITY_STRATEGY=Enforce needs "
            "ROS_SECURITY_KEYSTORE (rcl cannot initialise without a keystore)"
        )
    if "doesn't have the security libraries" in said:
        base = f'ROS_SECURITY_ENABLE=true, but this Fast DDS has no security libraries: "{said}"'
    else:
        base = f'ROS_SECURITY_ENABLE=true, but Fast DDS refused a secured participant: "{said}"'
    if enforce:
        return True, f"{base}; with ROS_SECURITY_STRATEGY=Enforce no node can start"
    return False, f"{base}; running UNSECURED (ROS_SECURITY_STRATEGY is not Enforce)"


def check_security(name: str) -> int | None:
    """Print the one-line warning; an exit code (2) when the node must not start."""
    problem = security_problem()
    if problem is None:
        return None
    fatal, message = problem
    print(f"{name}: {'error' if fatal else 'warning'}: {message}", file=sys.stderr, flush=True)
    return 2 if fatal else None


def require_security(name: str) -> None:
    """As :func:`check_security` for a launcher: the warning printed, SecurityRefused raised
    (with the message) when nothing may start."""
    problem = security_problem()
    if problem is None:
        return
    fatal, message = problem
    if fatal:
        raise SecurityRefused(f"error: {message}")
    print(f"{name}: warning: {message}", file=sys.stderr, flush=True)
