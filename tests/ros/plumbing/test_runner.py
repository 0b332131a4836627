"""The nodes' common main (ros/plumbing/runner.py), in a process of its own with real rclpy."""

from __future__ import annotations

import subprocess
import sys

import pytest

pytestmark = pytest.mark.ros

INTERRUPTED_BUILD = """
import sys
from rollwing_ros.ros.plumbing.runner import run_node

def make():
    raise KeyboardInterrupt  # (SIGINT while the node builds: its rig, its endpoints)

sys.exit(run_node(make, "rollwing_test", ["rollwing_test"]))
"""


def test_an_interrupt_while_the_node_builds_is_one_line_and_exit_130() -> None:
    out = subprocess.run(
        [sys.executable, "-c", INTERRUPTED_BUILD], capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 130, out.stderr
    assert "rollwing_test: interrupted while starting" in out.stderr
    assert "Traceback" not in out.stderr, out.stderr


#: SIGINT delivered while Python code runs inside a C callback (ctypes, as numba's object cache
#: calls back into llvmlite while a kernel compiles during a node's build): the handler's
#: exception cannot leave the callback, Python swallows it ("Exception ignored on calling ctypes
#: callback function" with a traceback), and the build returns as if nothing had happened.
SWALLOWED_INTERRUPT = """
import ctypes, os, signal, sys, time
from rollwing_ros.ros.plumbing.runner import run_node

def make():
    def inside():
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.2)  # the handler runs here, inside the callback
    ctypes.CFUNCTYPE(None)(inside)()
    from rclpy.node import Node
    return Node("rollwing_test")

sys.exit(run_node(make, "rollwing_test", ["rollwing_test"]))
"""


def test_an_interrupt_swallowed_in_a_c_callback_still_stops_the_node_in_one_line() -> None:
    """The CI failure of test_sim_node's interrupted build (the traceback came from such a
    callback): the node stops, exit 130, one line, no traceback; before the fix it printed the
    traceback and ran on until killed."""
    out = subprocess.run(
        [sys.executable, "-c", SWALLOWED_INTERRUPT], capture_output=True, text=True, timeout=60
    )
    assert out.returncode == 130, out.stderr
    assert "rollwing_test: interrupted while starting" in out.stderr
    assert "Traceback" not in out.stderr and "Exception ignored" not in out.stderr, out.stderr


#: SIGINT inside a pybind11 call of the node's loop: rclpy's deserialize_message turns the
#: handler's exception into "TypeError: Unable to convert function return value to a Python
#: type!" (take_message into a RuntimeError), the _Signalled as its cause (the sweep exited 1,
#: not 130, when its interrupt fell there).
SIGNAL_IN_PYBIND = """
import os, signal, sys
from rollwing_ros.ros.plumbing.runner import PENDING, run_node

def loop(node, executor):
    os.kill(os.getpid(), signal.SIGINT)  # the handler ran: PENDING holds it
    assert PENDING
    raise TypeError("Unable to convert function return value to a Python type!")

def make():
    from rclpy.node import Node
    return Node("rollwing_test")

sys.exit(run_node(make, "rollwing_test", ["rollwing_test"], loop=loop))
"""

NO_SIGNAL = SIGNAL_IN_PYBIND.replace(
    "os.kill(os.getpid(), signal.SIGINT)  # the handler ran: PENDING holds it\n    assert PENDING\n",
    "",
)


def test_a_signal_that_comes_out_of_pybind11_as_an_error_is_the_stop_it_was() -> None:
    out = subprocess.run(
        [sys.executable, "-c", SIGNAL_IN_PYBIND], capture_output=True, text=True, timeout=60
    )
    assert out.returncode == 0 and "Traceback" not in out.stderr, out.stderr
    real = subprocess.run(
        [sys.executable, "-c", NO_SIGNAL], capture_output=True, text=True, timeout=60
    )
    assert real.returncode != 0 and "TypeError" in real.stderr  # without a signal: an error
