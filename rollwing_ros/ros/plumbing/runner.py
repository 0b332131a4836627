"""The ``main()`` of every node: init, build, spin, stop cleanly (ros2/examples style)."""

from __future__ import annotations

import signal
import sys
from collections.abc import Callable
from types import FrameType
from typing import TypeVar

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.exceptions import NameValidationException, ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from rollwing_ros.ros.plumbing import node_cli
from rollwing_ros.ros.plumbing.node_cli import NodeCli
from rollwing_ros.ros.plumbing.security import check_security
from rollwing_ros.ros.plumbing.supervision import ParentWatch

N = TypeVar("N", bound=Node)

#: Wall seconds the executor waits at most in one spin of a node without a loop of its own, so that
#: SIGINT/SIGTERM (handled in Python, below) are seen within this time.
SIGNAL_POLL = 0.1


class _Signalled(KeyboardInterrupt):
    """SIGINT or SIGTERM arrived (raised by :func:`_on_signal` in the main thread)."""


#: The signals that arrived, in order: raising from the handler does not always reach the main
#: code. Inside a C callback (a ctypes callback: numba's object cache notifying llvmlite while a
#: kernel compiles, which a node's build can do) the exception is swallowed and printed as
#: "Exception ignored ...", and the build went on as if no signal had come. run_node checks this
#: list after the build and in its loop, and _quiet_unraisable keeps the swallowed one quiet.
PENDING: list[str] = []


def _on_signal(signum: int, _frame: FrameType | None) -> None:
    PENDING.append(signal.Signals(signum).name)
    raise _Signalled(PENDING[-1])


def _quiet_unraisable(hook: Callable[..., None]) -> Callable[..., None]:
    """sys.unraisablehook that says nothing of a _Signalled swallowed in a C callback (it is
    in PENDING, and run_node stops on it) and passes everything else to ``hook``."""

    def quiet(unraisable: object) -> None:
        if isinstance(getattr(unraisable, "exc_value", None), _Signalled):
            return
        hook(unraisable)

    return quiet


def _handle_signals(handler: Callable[[int, FrameType | None], None] | int) -> None:
    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)


def run_node(
    make: Callable[[], N],
    name: str,
    argv: list[str] | None,
    errors: tuple[type[Exception], ...] = (ValueError,),
    failures: tuple[type[Exception], ...] = (),
    loop: Callable[[N, SingleThreadedExecutor], None] | None = None,
    cli: NodeCli | None = None,
) -> int:
    """Build the node with ``make`` and spin it (or run ``loop``) until SIGINT/SIGTERM.

    ``argv`` is sys.argv-style. With ``cli``, ``-h``/``--help`` and ``--dump-params FILE``
    before ``--ros-args`` are served first, without rclpy (rollwing_ros.ros.plumbing.node_cli).

    A configuration error (one of ``errors``, from building the node or from its loop) is printed
    with the node's name and exits 2, as does a malformed ``--ros-args`` (one line,
    rollwing_ros.ros.plumbing.node_cli.init_ros); a failure of the node's work (one of ``failures``,
    raised from a callback) exits 1 with its message. SIGINT/SIGTERM stop cleanly (exit 0): they
    are handled in this thread, which alone shuts the context down. A node started by the experiment stops when the experiment is
    gone (rollwing_ros.ros.plumbing.supervision); asking for SROS2, which the wheels cannot give, is said in
    one line (rollwing_ros.ros.plumbing.security).
    """
    args = argv if argv is not None else sys.argv
    done = node_cli.handle(cli, args) if cli is not None else None
    if done is not None:
        return done
    refused = check_security(name)
    if refused is not None:
        return refused
    # SIGINT and SIGTERM are this thread's to handle, not rclpy's: rclpy's handler shuts the
    # context down from a thread of its own, and when that fell between this thread's
    # ``context.ok()`` and its ``rcl_shutdown`` in try_shutdown (about one stop in 20), the
    # second shutdown raised "RCLError: rcl_shutdown already called". Here the main thread is the
    # only one that shuts the context down.
    _handle_signals(_on_signal)
    sys.unraisablehook = _quiet_unraisable(sys.unraisablehook)
    failed = node_cli.init_ros(name, args, signal_handler_options=SignalHandlerOptions.NO)
    if failed is not None:
        return failed
    startup: tuple[type[Exception], ...] = (*errors, ParameterException, NameValidationException)
    try:
        node = make()
    except startup as err:
        print(f"{name}: {err}", file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    except KeyboardInterrupt:
        PENDING.append("interrupt")
    if PENDING:
        # stopped while it was still starting (a supervisor that gives up, Ctrl-C), whether the
        # interrupt reached make() or was swallowed in a C callback on the way: no traceback
        print(f"{name}: interrupted while starting", file=sys.stderr)
        rclpy.try_shutdown()
        return 130
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    parent = ParentWatch()
    if parent.supervised and loop is None:
        node.create_timer(0.1, lambda: _stop_if_orphaned(node, parent))
    code = 0
    try:
        if loop is None:
            while not PENDING:
                executor.spin_once(timeout_sec=SIGNAL_POLL)
        else:
            loop(node, executor)
    except (KeyboardInterrupt, ExternalShutdownException, _Orphaned):
        pass
    except failures as err:
        print(f"{name}: failed: {err}", file=sys.stderr)
        code = 1
    except errors as err:
        print(f"{name}: {err}", file=sys.stderr)
        code = 2
    except RCLError:
        if node.context.ok():
            raise
    except (RuntimeError, TypeError):
        # A signal that arrives inside a pybind11 call (take_message, deserialize_message)
        # comes out of it as RuntimeError or TypeError ("Unable to convert ..."), its
        # _Signalled as the cause: the stop it was, not a failure (a sweep interrupted there
        # exited 1, not 130, about once in a CI with a busy core).
        if not PENDING:
            raise
    finally:
        _handle_signals(signal.SIG_IGN)  # a second Ctrl-C does not interrupt the clean stop
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return code


class _Orphaned(Exception):
    """The supervising process is gone."""


def _stop_if_orphaned(node: Node, parent: ParentWatch) -> None:
    if parent.gone():
        node.get_logger().warning(f"the supervising process (pid {parent.pid}) is gone: stopping")
        raise _Orphaned
