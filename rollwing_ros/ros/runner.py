"""The ``main()`` of every node: init, build, spin, stop cleanly (ros2/examples style)."""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import TypeVar

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

N = TypeVar("N", bound=Node)


def run_node(
    make: Callable[[], N],
    name: str,
    argv: list[str] | None,
    errors: tuple[type[Exception], ...] = (ValueError,),
    loop: Callable[[N, SingleThreadedExecutor], None] | None = None,
) -> int:
    """Build the node with ``make`` and spin it (or run ``loop``) until SIGINT/SIGTERM.

    A configuration error (one of ``errors``) is printed with the node's name and exits 2.
    SIGINT/SIGTERM stop cleanly, including when they shut the context down under a publish.
    """
    rclpy.init(args=argv if argv is not None else sys.argv)
    try:
        node = make()
    except errors as err:
        print(f"{name}: {err}", file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        if loop is None:
            executor.spin()
        else:
            loop(node, executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RCLError:
        if node.context.ok():
            raise
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
