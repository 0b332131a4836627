"""What a twin is, as it publishes it on /rig/description (std_msgs/String, latched) and a bag
keeps it: the rig configuration, the sensor-noise seed, the time origin of its stamps and every
rig parameter's value.

The twin stamps everything ``origin + sim time``; a shadow replay or a calibration of the bag
rebuilds the same twin from this record (rig parameters by the names of
rollwing_ros.ros.nodes.rig_params, -1 meaning "derived" or "calibrated" as there). The record is YAML::

    config: experimental_rig
    seed: 0
    origin: 1797134244.2
    state_rate: 50.0
    parameters: {torsional_stiffness: 0.3138, friction.breakaway_moment: -1.0, ...}
    in_force: {friction.breakaway_moment: 0.006199, friction.sliding_moment: 0.001918}

``in_force`` gives the value the rig runs with for every parameter that ``parameters`` records
as derived (-1): the friction moments calibrated from the start and stop speeds (Eqs. 24-25), in
N m, so that the record carries exactly the values in force (issue 26). Records written before
it have no ``in_force`` and read as an empty mapping.

The twin republishes it whenever a run-time parameter change is accepted; a bag then holds one
record per change, each stamped by its log time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import yaml

TOPIC = "/rig/description"
TYPE = "std_msgs/msg/String"


class DescriptionError(ValueError):
    """A /rig/description record that cannot be read; the message says what is wrong."""


@dataclass
class RigDescription:
    """One record (see the module docstring)."""

    config: str
    seed: int
    origin: float
    state_rate: float
    parameters: dict[str, Any] = field(default_factory=dict)
    in_force: dict[str, float] = field(default_factory=dict)

    def to_yaml(self) -> str:
        return yaml.safe_dump(
            {
                "config": self.config,
                "seed": self.seed,
                "origin": self.origin,
                "state_rate": self.state_rate,
                "parameters": dict(self.parameters),
                "in_force": dict(self.in_force),
            },
            sort_keys=False,
        )

    @classmethod
    def from_yaml(cls, text: str) -> RigDescription:
        """Parse a record; DescriptionError names what is missing or wrong."""
        try:
            raw = yaml.safe_load(text)
        except yaml.YAMLError as err:
            raise DescriptionError(f"{TOPIC} is not YAML: {err}") from err
        if not isinstance(raw, dict):
            raise DescriptionError(f"{TOPIC}: expected a mapping")
        missing = [
            k for k in ("config", "seed", "origin", "state_rate", "parameters") if k not in raw
        ]
        if missing:
            raise DescriptionError(f"{TOPIC}: missing {', '.join(missing)}")
        params = raw["parameters"]
        if not isinstance(params, dict):
            raise DescriptionError(f"{TOPIC}: parameters must be a mapping")
        try:
            origin, rate, seed = float(raw["origin"]), float(raw["state_rate"]), int(raw["seed"])
        except (TypeError, ValueError) as err:
            raise DescriptionError(f"{TOPIC}: {err}") from err
        if not (math.isfinite(origin) and math.isfinite(rate) and rate > 0.0):
            raise DescriptionError(f"{TOPIC}: origin and state_rate must be finite (rate > 0)")
        in_force = raw.get("in_force") or {}
        if not isinstance(in_force, dict):
            raise DescriptionError(f"{TOPIC}: in_force must be a mapping")
        try:
            in_force = {str(k): float(v) for k, v in in_force.items()}
        except (TypeError, ValueError) as err:
            raise DescriptionError(f"{TOPIC}: in_force: {err}") from err
        return cls(str(raw["config"]), seed, origin, rate, dict(params), in_force)
