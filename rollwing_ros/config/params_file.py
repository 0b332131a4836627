"""ROS 2 parameter files (``node: {ros__parameters: {...}}``, or ``/**`` for every node) read
without ROS, for the tools that build a twin themselves (experiment, calibrate, shadow)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rollwing_ros.config.yamlfile import read_mapping


class ParamsFileError(ValueError):
    """A params file that cannot be used; the message names the file and the problem."""


def read_params_file(path: str | Path, node: str = "rollwing_sim") -> dict[str, Any]:
    """The parameters a params file gives ``node`` (its own section over ``/**``)."""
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
        out.update(section["ros__parameters"])
        found = True
    if not found:
        raise ParamsFileError(
            f"{p}: no parameters for {node} (expected a '{node}:' or '/**:' section with "
            "ros__parameters)"
        )
    return out
