"""The ``main()`` of every node: init, build, spin, stop cleanly (ros2/examples style)."""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import TypeVar

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.exceptions import NameValidationException, ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

from rollwing_ros.ros import node_cli
from rollwing_ros.ros.discovery import rclpy_init
from rollwing_ros.ros.node_cli import NodeCli
from rollwing_ros.ros.security import check_security
from rollwing_ros.ros.supervision import ParentWatch

N = TypeVar("N", bound=Node)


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
    before ``--ros-args`` are served first, without rclpy (rollwing_ros.ros.node_cli).

    A configuration error (one of ``errors``, from building the node or from its loop) is printed
    with the node's name and exits 2; a failure of the node's work (one of ``failures``, raised
    from a callback) exits 1 with its message. SIGINT/SIGTERM stop cleanly, including when they shut the
    context down under a publish. A node started by the experiment stops when the experiment is
    gone (rollwing_ros.ros.supervision); asking for SROS2, which the wheels cannot give, is said in
    one line (rollwing_ros.ros.security).
    """
    args = argv if argv is not None else sys.argv
    done = node_cli.handle(cli, args) if cli is not None else None
    if done is not None:
        return done
    refused = check_security(name)
    if refused is not None:
        return refused
    rclpy_init(args=args)
    startup: tuple[type[Exception], ...] = (*errors, ParameterException, NameValidationException)
    try:
        node = make()
    except startup as err:
        print(f"{name}: {err}", file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    except KeyboardInterrupt:
        # stopped while it was still starting (a supervisor that gives up, Ctrl-C): no traceback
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
            executor.spin()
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
    finally:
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
