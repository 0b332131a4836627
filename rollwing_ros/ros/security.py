"""SROS2 in this environment, said honestly.

The Fast DDS in the ROS 2 wheels is built without its security libraries. With
ROS_SECURITY_ENABLE=true and ROS_SECURITY_STRATEGY=Enforce, rclpy cannot create a node ("This
Fast DDS version doesn't have the security libraries"); with Permissive it runs unsecured. The
nodes say so in one line before they start, and refuse to start under Enforce (exit 2) instead of
failing with a traceback. The claims of the interlock protect against accidents, not adversaries.
"""

from __future__ import annotations

import os
import sys


def security_problem() -> tuple[bool, str] | None:
    """(fatal, message) when security is asked for; None when it is not."""
    if os.environ.get("ROS_SECURITY_ENABLE", "").lower() != "true":
        return None
    enforce = os.environ.get("ROS_SECURITY_STRATEGY", "").lower() == "enforce"
    base = (
        "ROS_SECURITY_ENABLE=true, but the Fast DDS of the ROS 2 wheels has no security "
        "libraries (no SROS2 here)"
    )
    if enforce:
        return True, f"{base}: with ROS_SECURITY_STRATEGY=Enforce no node can start"
    return False, f"{base}: running UNSECURED (ROS_SECURITY_STRATEGY is not Enforce)"


def check_security(name: str) -> int | None:
    """Print the one-line warning; an exit code (2) when the node must not start."""
    problem = security_problem()
    if problem is None:
        return None
    fatal, message = problem
    print(f"{name}: {'error' if fatal else 'warning'}: {message}", file=sys.stderr, flush=True)
    return 2 if fatal else None
