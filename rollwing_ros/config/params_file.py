"""ROS 2 parameter files (``node: {ros__parameters: {...}}``, or ``/**`` for every node) read
without ROS, for the tools that build a twin themselves (experiment, calibrate, shadow)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rollwing_ros.config.yamlfile import read_mapping


class ParamsFileError(ValueError):
    """A params file that cannot be used; the message names the file and the problem."""


def flatten(tree: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """Dotted names from nested mappings, as a ROS 2 params file may nest them
    (``tunnel: {max_speed: 40}`` is ``tunnel.max_speed``)."""
    out: dict[str, Any] = {}
    for k, v in tree.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, name + "."))
        else:
            out[name] = v
    return out


def read_params_file(path: str | Path, node: str = "rollwing_sim") -> dict[str, Any]:
    """The parameters a params file gives ``node`` (its own section over ``/**``), dotted names
    flattened, rclpy's ``qos_overrides.*`` left out."""
    p = Path(path)
    raw = read_mapping(p, ParamsFileError)
    out: dict[str, Any] = {}
    found = False
    for key in ("/**", node, f"/{node}"):
        section = raw.get(key)
        if section is None:
            continue
        if not isinstance(section, dict) or not isinstance(section.get("ros__parameters"), dict):
            raise ParamsFileError(f"{p}: {key}: expected a mapping with ros__parameters")
        out.update(flatten(section["ros__parameters"]))
        found = True
    if not found:
        raise ParamsFileError(
            f"{p}: no parameters for {node} (expected a '{node}:' or '/**:' section with "
            "ros__parameters)"
        )
    return {k: v for k, v in out.items() if not k.startswith("qos_overrides.")}
