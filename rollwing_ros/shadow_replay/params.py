"""The twin a shadow replay runs: the rig configuration and parameters the bag was recorded with.

A bag from the sim node carries them on the latched topic ``/rig/description`` (std_msgs/String,
YAML)::

    {config: experimental_rig, seed: 0, origin: 0.0, state_rate: 100.0,
     parameters: {torsional_stiffness: 0.3138, r30a.sample_rate: 1000.0, ...}}

The twin is built as the sim node builds it (rollwing_ros.ros.nodes.sim_node.SimNode.__init__):
``cfg = load_config(config)``, ``twin = twin_from_dict(cfg.extra.get("twin"))``, then every
parameter in force applied with ``rig_params.apply``. A ROS 2 params file (``--params-file``)
overrides on top; its names are checked as the node checks its overrides: an unknown name is an
error naming the nearest valid one, a value outside the parameter's range (rig_params.SPECS,
NODE_PARAMS) or of the wrong type is an error naming both.

A bag without a description (recorded before the node published one) is shadowed with the
default configuration and the params file; its parameters are then *assumed*, and the caller
says so in every output.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from rollwing_ros.aeroelastic.config import ConfigError, RigConfig, load_config
from rollwing_ros.config import params_file
from rollwing_ros.rig.twin_config import TwinConfig, twin_from_dict
from rollwing_ros.ros.nodes import rig_params
from rollwing_ros.ros.plumbing.node_params import NodeParam

#: The configuration of a bag without a description (the sim node's default ``config``).
DEFAULT_CONFIG = next(str(p.default) for p in rig_params.NODE_PARAMS if p.name == "config")
#: The node's name: the key of its section in a params file (or ``/**`` for every node).
NODE_NAME = "rollwing_sim"
#: Parameters rclpy declares on every node: accepted in a params file, meaningless here.
RCLPY_PARAMETERS = ("use_sim_time", "start_type_description_service")


class ShadowInputError(Exception):
    """Bad input to a shadow replay (exit 2): the message names what is wrong."""


@dataclass(frozen=True)
class Description:
    """What ``/rig/description`` says (None where it says nothing)."""

    config: str = DEFAULT_CONFIG
    seed: int | None = None
    origin: float | None = None
    state_rate: float | None = None
    parameters: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class TwinSetup:
    """The twin to run: configuration, twin section, seed, and every rig parameter in force."""

    cfg: RigConfig
    twin: TwinConfig
    config: str
    seed: int
    values: dict[str, Any]
    #: True when the bag had no description: configuration and parameters are assumed.
    assumed: bool
    #: Where each value set on top of the configuration came from: "description", "params file"
    #: or "bag" (the R30A rate from the sample spacing).
    sources: dict[str, str] = field(default_factory=dict)


def parse_description(text: str) -> Description:
    """The description's YAML; ShadowInputError names what is wrong with it."""
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise ShadowInputError(f"/rig/description is not valid YAML: {err}") from err
    if not isinstance(raw, dict):
        raise ShadowInputError("/rig/description: expected a YAML mapping")
    params = raw.get("parameters") or {}
    if not isinstance(params, dict):
        raise ShadowInputError("/rig/description: 'parameters' is not a mapping")

    def number(key: str, kind: type) -> Any:
        v = raw.get(key)
        if v is None:
            return None
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise ShadowInputError(f"/rig/description: {key} = {v!r} is not a finite number")
        return kind(v)

    return Description(
        config=str(raw.get("config") or DEFAULT_CONFIG),
        seed=number("seed", int),
        origin=number("origin", float),
        state_rate=number("state_rate", float),
        parameters=params_file.flatten(params),
    )


def read_params_file(path: str | Path) -> dict[str, Any]:
    """The sim node's parameters in a ROS 2 params file (rollwing_ros.config.params_file), its
    errors as ShadowInputError."""
    try:
        return params_file.read_params_file(path, NODE_NAME)
    except params_file.ParamsFileError as err:
        raise ShadowInputError(f"params file {err}") from err


def _declared(cfg: RigConfig, twin: TwinConfig) -> dict[str, NodeParam]:
    """Every parameter the node declares, by name, defaulting to this configuration."""
    return {p.name: p for p in (*rig_params.NODE_PARAMS, *rig_params.rig_node_params(cfg, twin))}


def check_values(values: dict[str, Any], declared: dict[str, NodeParam], source: str) -> None:
    """Unknown names, wrong types and out-of-range values, as the node refuses them."""
    for name, v in values.items():
        if name in RCLPY_PARAMETERS:
            continue
        spec = declared.get(name)
        if spec is None:
            near = difflib.get_close_matches(name, list(declared), n=1)
            hint = f"; did you mean '{near[0]}'?" if near else ""
            raise ShadowInputError(f"{source}: unknown parameter '{name}'{hint}")
        default = spec.default
        if isinstance(default, bool):
            ok = isinstance(v, bool)
        elif isinstance(default, int):
            ok = isinstance(v, int) and not isinstance(v, bool)
        elif isinstance(default, float):
            ok = isinstance(v, int | float) and not isinstance(v, bool)
        else:
            ok = isinstance(v, str)
        if not ok:
            raise ShadowInputError(
                f"{source}: parameter '{name}' = {v!r}: expected a {type(default).__name__}"
            )
        if isinstance(v, int | float) and not isinstance(v, bool):
            if not math.isfinite(v):
                raise ShadowInputError(f"{source}: parameter '{name}' = {v} is not finite")
            if spec.lo is not None and spec.hi is not None and not (spec.lo <= v <= spec.hi):
                unit = f" {spec.unit}" if spec.unit else ""
                raise ShadowInputError(
                    f"{source}: parameter '{name}' = {v}{unit} is outside its range "
                    f"[{spec.lo:g}, {spec.hi:g}]"
                )


def _load(config: str, source: str) -> tuple[RigConfig, TwinConfig]:
    try:
        cfg = load_config(config)
        return cfg, twin_from_dict(cfg.extra.get("twin"))
    except ConfigError as err:
        raise ShadowInputError(f"{source} names rig configuration '{config}': {err}") from err


def setup(
    description: Description | None,
    overrides: dict[str, Any] | None = None,
    seed: int | None = None,
    r30a_rate: float | None = None,
) -> TwinSetup:
    """The twin for a bag: ``description`` (None: an old bag, parameters assumed), the params
    file's ``overrides`` on top, ``seed`` over both; ``r30a_rate`` (Hz, from the bag's sample
    spacing) stands for the R30A rate of an old bag unless the params file gives one."""
    overrides = dict(overrides or {})
    assumed = description is None
    desc = description or Description()
    config = str(overrides.get("config", desc.config))
    cfg, twin = _load(config, "the params file" if "config" in overrides else "/rig/description")
    declared = _declared(cfg, twin)
    check_values(desc.parameters, declared, "/rig/description")
    check_values(overrides, declared, "params file")
    values = rig_params.defaults(cfg, twin)
    sources: dict[str, str] = {}
    rig_names = set(rig_params.BY_NAME)
    for name, v in desc.parameters.items():
        if name in rig_names and values.get(name) != v:
            sources[name] = "description"
        values[name] = v
    if assumed and r30a_rate is not None and "r30a.sample_rate" not in overrides:
        values["r30a.sample_rate"] = float(r30a_rate)
        sources["r30a.sample_rate"] = "bag"
    for name, v in overrides.items():
        values[name] = v
        sources[name] = "params file"
    rig_values = {k: v for k, v in values.items() if k in rig_names}
    try:
        cfg, twin = rig_params.apply(cfg, twin, rig_values)
    except (ConfigError, ValueError, TypeError) as err:
        raise ShadowInputError(f"the rig parameters are not valid together: {err}") from err
    if seed is None:
        raw_seed = overrides.get("seed", desc.seed)
        seed = int(raw_seed) if raw_seed is not None else 0
    return TwinSetup(cfg, twin, config, int(seed), rig_values, assumed, sources)


def description_dict(
    cfg: RigConfig,
    twin: TwinConfig,
    seed: int,
    origin: float,
    state_rate: float,
    config: str | None = None,
) -> dict[str, Any]:
    """The ``/rig/description`` mapping the sim node publishes, for this twin (``config``: the
    configuration's name or path; default: ``cfg.name``)."""
    return {
        "config": config or cfg.name,
        "seed": int(seed),
        "origin": float(origin),
        "state_rate": float(state_rate),
        "parameters": rig_params.defaults(cfg, twin),
    }
