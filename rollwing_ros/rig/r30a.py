"""The R30A channel: an AC-excited RVDT angle sensor and the conditioner that derives roll rate.

One channel, sampled at given instants with given true angles, is the sensor and the front end of
the conditioner (:mod:`rollwing_ros.rig.rvdt`: the characteristic g = s + s^3/6, gain, noise,
ADC, the filtered excitation reference and the ratiometric reading) followed by the roll-rate
tracker (:mod:`rollwing_ros.rig.rate_tracker`: an alpha-beta filter on the unwrapped angle through
both branches of the characteristic, full turns and stops in its flat zones). Those modules
describe the models; this one holds the parameters (:class:`R30AModel`), the batch of samples the
DAQ sees (:class:`R30ABatch`) and the channel that joins the two (:class:`R30AChannel`). Angles are
REP 103 (positive right wing down).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rollwing_ros.rig.r30a_model import R30AModel
from rollwing_ros.rig.rate_tracker import (
    STATUS_OK,
    STATUS_OUT_OF_LINEAR_RANGE,
    STATUS_SATURATED,
    RateTracker,
)
from rollwing_ros.rig.rvdt import RatiometricConditioner, sigma_sin

__all__ = [
    "STATUS_OK",
    "STATUS_OUT_OF_LINEAR_RANGE",
    "STATUS_SATURATED",
    "R30ABatch",
    "R30AChannel",
    "R30AModel",
]


@dataclass(frozen=True)
class R30ABatch:
    """Consecutive samples as the DAQ sees them (arrays of equal length; SI, REP 103)."""

    stamp: NDArray[np.floating[Any]]
    output_voltage: NDArray[np.floating[Any]]
    excitation_voltage: NDArray[np.floating[Any]]
    adc_code: NDArray[np.integer[Any]]
    angle: NDArray[np.floating[Any]]
    roll_rate: NDArray[np.floating[Any]]
    status: NDArray[np.integer[Any]]

    def __len__(self) -> int:
        return int(self.stamp.shape[0])


class R30AChannel:
    """The sensor, ADC and conditioner, sampled at given instants with given true angles."""

    def __init__(self, model: R30AModel, seed: int | None = 0):
        self.model = model
        self.rng = np.random.default_rng(seed)
        self.period = 1.0 / model.sample_rate
        self.sigma_s = sigma_sin(model)
        self.front_end = RatiometricConditioner(model)
        self.tracker = RateTracker(
            self.period, model.rate_bandwidth, model.linear_range, self.sigma_s
        )
        self.reset()

    @property
    def angle(self) -> float:
        """The conditioner's unwrapped angle (rad, REP 103)."""
        return self.tracker.angle

    @property
    def rate(self) -> float:
        """The conditioner's roll rate (rad/s, REP 103)."""
        return self.tracker.rate

    def ambiguous_half_width(self) -> float:
        """Half-width (rad) of the band about each extreme within which a wing that stops and
        starts again may be given the wrong side (RateTracker.ambiguous_half_width)."""
        return self.tracker.ambiguous_half_width()

    def reset(self, angle: float = 0.0) -> None:
        """Start tracking at rest at ``angle`` (rad), the excitation reference at its nominal."""
        self.tracker.reset(angle)
        self.front_end.reset()

    def sample_batch(
        self, stamps: NDArray[np.floating[Any]], true_angles: NDArray[np.floating[Any]]
    ) -> R30ABatch:
        """Digitise the output for the true angles (REP 103, rad) and run the conditioner.

        The noise is drawn sample by sample (two values each), so that one seed gives the same
        samples however the stream is cut into batches (a shadow replay cuts it elsewhere)."""
        noise = self.rng.standard_normal((stamps.shape[0], 2)).T
        r = self.front_end.read(true_angles, noise)
        angle, rate, status = self.tracker.run(r.angle, r.saturated)
        return R30ABatch(
            stamps.copy(), r.output_voltage, r.excitation_voltage, r.adc_code, angle, rate, status
        )
