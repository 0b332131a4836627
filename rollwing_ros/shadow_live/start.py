"""The twin a live shadow starts from, and where its time starts.

* **Parameters.** The nominal twin (the default configuration, the sim node's defaults), with a
  ROS 2 params file on top when given (``--params-file``: the calibration.yaml that
  ``rollwing-calibrate`` writes, or any rollwing_sim params file; names and ranges checked as the
  sim node checks them, rollwing_ros.shadow_replay.params). The rig's physics is *not* taken
  from what the rig says of itself (its /rig/description): a shadow that took a changed
  friction from the rig would follow the change instead of seeing it.
* **The instrument.** The R30A's settings (``r30a.*``: sample rate, noise, ranges) are the
  instrument's, not the physics': they come from the rig's /rig/description when it has one
  (and the params file does not set them), else the sample rate from the measured stream
  (a block's ``sample_period``, or the spacing of the first samples).
* **Time origin.** The rig's stamp of twin time 0: the description's ``origin`` when there is one
  (the sim node's R30A samples are stamped ``origin + k / rate``, so the twin samples at the very
  instants), else one sample period before the first R30A sample (the twin starts from rest
  there; a shadow started while the rig already runs shows a departure until the rig rests).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rollwing_ros.shadow_replay.params import (
    Description,
    ShadowInputError,
    TwinSetup,
    parse_description,
    read_params_file,
    setup,
)


def twin_setup(
    params_file: str | Path | None,
    description: Description | None,
    sample_rate: float | None,
) -> TwinSetup:
    """The shadow's twin (module docstring). Raises ShadowInputError for a bad params file."""
    overrides: dict[str, Any] = dict(read_params_file(params_file)) if params_file else {}
    if description is not None:
        for name, v in description.parameters.items():
            if name.startswith("r30a.") and name not in overrides:
                overrides[name] = v
    if "r30a.sample_rate" not in overrides and sample_rate is not None:
        overrides["r30a.sample_rate"] = float(sample_rate)
    config = description.config if description is not None else None
    base = Description(config=config) if config is not None else None
    return setup(base, overrides, seed=0)


def origin_of(description: Description | None, first_stamp: float, period: float) -> float:
    """The rig's stamp (s) of twin time 0 (module docstring)."""
    if description is not None and description.origin is not None:
        return float(description.origin)
    return float(first_stamp) - float(period)


def read_description(text: str) -> Description | None:
    """A /rig/description's YAML, or None when it does not parse (a real rig's own text)."""
    try:
        return parse_description(text)
    except ShadowInputError:
        return None
