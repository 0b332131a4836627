"""A node's parameters as data: one table that the node declares from and that ``--help`` and
``--dump-params`` (rollwing_ros.ros.plumbing.node_cli) read, so the two cannot drift apart."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.node import Node


@dataclass(frozen=True)
class NodeParam:
    """One node parameter: its default, description, unit, range and whether it may change at
    run time (otherwise it is read-only once declared).

    ``dynamic_typing``: any type is accepted at declaration and the node checks the value itself
    (the range is then the node's check, not the descriptor's).
    """

    name: str
    default: Any
    description: str
    lo: float | None = None
    hi: float | None = None
    runtime: bool = False
    unit: str = ""
    dynamic_typing: bool = False


def describe(param: NodeParam) -> str:
    """The description with its unit, as ``ros2 param describe`` shows it."""
    return f"{param.description} [{param.unit}]" if param.unit else param.description


def descriptor(param: NodeParam) -> ParameterDescriptor:
    """The ROS descriptor: description, read-only unless runtime, and the range for numbers."""
    d = ParameterDescriptor(
        description=describe(param),
        read_only=not param.runtime,
        dynamic_typing=param.dynamic_typing,
    )
    value = param.default
    if param.lo is None or param.hi is None or param.dynamic_typing or isinstance(value, bool):
        return d
    if isinstance(value, int):
        d.integer_range = [IntegerRange(from_value=int(param.lo), to_value=int(param.hi), step=0)]
    elif isinstance(value, float):
        d.floating_point_range = [
            FloatingPointRange(from_value=float(param.lo), to_value=float(param.hi), step=0.0)
        ]
    return d


def declare(node: Node, params: Iterable[NodeParam]) -> dict[str, Any]:
    """Declare each parameter on ``node``; returns the values in force (defaults or overrides)."""
    values = {}
    for p in params:
        node.declare_parameter(p.name, p.default, descriptor(p))
        values[p.name] = node.get_parameter(p.name).value
    return values
