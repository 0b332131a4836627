"""Where a bag does not say which way the wing rolled: after a stop close to the R30A's peak.

The R30A is one sine-like channel (rollwing_ros.rig.r30a). Its conditioner tells a wing that
stopped short of a peak of the characteristic (+-90 deg) from one that passed it by whether the
output reached the peak (rollwing_ros.rig.rate_tracker), but a wing at rest within
``R30AChannel.ambiguous_half_width`` of the peak (1.6 deg at 1 kHz with the R30A's defaults)
cannot be placed: from there on the tracked angle may be the mirror image of the true one, and
every roll rate measured after it has the opposite sign. The tracker keeps the sign from 0.5 deg
outside that band on (tests/rig/test_rate_tracker.py, the "edge" cases), so a stuck steady point
whose R30A angle lies within the band plus MARGIN of a peak starts a new *sign group*: the
magnitudes after it are measured, their common sign is not. The distance to the peak is the same
on the true and on the mirrored track, so the recorded angle decides.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rollwing_ros.interfaces.rig_description import RigDescription
from rollwing_ros.rig.r30a import R30AChannel, R30AModel

#: Beyond the ambiguous band by this much (rad) the tracker is tested to keep the sign.
MARGIN = math.radians(0.5)


def peak_distance(angle: float) -> float:
    """Angle (rad) from ``angle`` to the nearest peak of the characteristic, pi/2 + k pi."""
    x = angle - 0.5 * math.pi
    return abs(x - math.pi * round(x / math.pi))


def r30a_model(description: RigDescription | None, stamps_ns: NDArray[np.int64]) -> R30AModel:
    """The R30A the bag was recorded with: the description's ``r30a.*`` parameters, or the
    defaults at the sample rate of the stamps when the bag has no description."""
    fields = {f.name: f.type for f in dataclasses.fields(R30AModel)}
    values: dict[str, Any] = {}
    if description is not None:
        for key, v in description.parameters.items():
            name = key.removeprefix("r30a.")
            if key.startswith("r30a.") and name in fields:
                values[name] = int(v) if name == "adc_bits" else float(v)
    elif stamps_ns.size > 1:
        step = float(np.median(np.diff(stamps_ns))) * 1e-9
        if step > 0.0:
            values["sample_rate"] = 1.0 / step
    try:
        return R30AModel(**values)
    except (TypeError, ValueError):
        return R30AModel()


def unknown_half_width(model: R30AModel) -> float:
    """Half-width (rad) about each peak within which a stop leaves the direction unknown."""
    return R30AChannel(model).ambiguous_half_width() + MARGIN
