"""The R30A channel: an AC-excited RVDT angle sensor and the conditioner that derives roll rate.

One channel, sampled at given instants with given true angles, is the sensor and the front end of
the conditioner (:mod:`rollwing_ros.rig.rvdt`: the characteristic g = s + s^3/6, gain, noise,
ADC, the filtered excitation reference and the ratiometric reading) followed by the roll-rate
tracker (:mod:`rollwing_ros.rig.rate_tracker`: an alpha-beta filter on the unwrapped angle through
both branches of the characteristic, full turns and stops in its flat zones). Those modules
describe the models; this one holds the parameters (:class:`R30AModel`), the batch of samples the
DAQ sees (:class:`R30ABatch`) and the channel that joins the two (:class:`R30AChannel`). Angles are
REP 103 (positive right wing down).

The channel can be given faults (rollwing_ros.rig.faults schedules them): a stuck ADC code
(:meth:`R30AChannel.set_stuck`), an offset of the angle it reads (:meth:`set_angle_offset`) and a
factor on both its noise levels (:meth:`set_noise_factor`). Each takes effect from the next
sample; :meth:`R30AChannel.reset` clears them. Without a fault the samples are bit for bit what
they are without the fault machinery (the same draws, the same arithmetic).
"""

from __future__ import annotations

import math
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
from rollwing_ros.rig.rvdt import G_MAX, RatiometricConditioner, Reading, sigma_sin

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
        # faults (set_stuck, set_angle_offset, set_noise_factor): none until one is set
        self.stuck = False
        self.angle_offset = 0.0
        self.noise_factor = 1.0
        self._held: tuple[int, float] | None = None  # the stuck (code, output voltage)
        self._last: tuple[int, float] | None = None  # the last sample's (code, output voltage)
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
        """Start tracking at rest at ``angle`` (rad), the excitation reference at its nominal,
        the channel without faults."""
        self.tracker.reset(angle)
        self.front_end.reset()
        self.clear_faults()
        self._last = None

    # ---------------------------------------------------------------- faults
    def set_stuck(self, stuck: bool = True) -> None:
        """Freeze the ADC code and the output voltage at the last sample's (the next sample's
        if none has been taken since the reset), from the next sample on; the conditioner then
        reads that constant output against its live excitation reference. False releases it."""
        self.stuck = bool(stuck)
        self._held = self._last if self.stuck else None

    def set_angle_offset(self, offset: float) -> None:
        """From the next sample the sensor reads the true angle plus ``offset`` (rad, REP 103):
        a coupling that slipped (0: none)."""
        if not math.isfinite(offset):
            raise ValueError(f"R30A angle offset must be finite (got {offset})")
        self.angle_offset = float(offset)

    def set_noise_factor(self, factor: float) -> None:
        """From the next sample both noise levels (output and excitation) are ``factor`` times
        the model's (1: as configured)."""
        if not (math.isfinite(factor) and factor > 0.0):
            raise ValueError(f"R30A noise factor must be positive and finite (got {factor})")
        self.noise_factor = float(factor)

    def clear_faults(self) -> None:
        """No fault: the channel as configured."""
        self.stuck, self._held = False, None
        self.angle_offset, self.noise_factor = 0.0, 1.0

    def sample_batch(
        self, stamps: NDArray[np.floating[Any]], true_angles: NDArray[np.floating[Any]]
    ) -> R30ABatch:
        """Digitise the output for the true angles (REP 103, rad) and run the conditioner.

        The noise is drawn sample by sample (two values each), so that one seed gives the same
        samples however the stream is cut into batches (a shadow replay cuts it elsewhere)."""
        noise = self.rng.standard_normal((stamps.shape[0], 2))
        if self.noise_factor != 1.0:
            noise *= self.noise_factor  # (in place: the layout the compiled reader was built for)
        if self.angle_offset != 0.0:
            true_angles = true_angles + self.angle_offset
        r = self.front_end.read(true_angles, noise.T)
        if self.stuck and len(r.adc_code):
            self._hold(r)
        if len(r.adc_code):
            self._last = (int(r.adc_code[-1]), float(r.output_voltage[-1]))
        angle, rate, status = self.tracker.run(r.angle, r.saturated)
        return R30ABatch(
            stamps.copy(), r.output_voltage, r.excitation_voltage, r.adc_code, angle, rate, status
        )

    def _hold(self, r: Reading) -> None:
        """The stuck code and output voltage in every sample of ``r``, and the reading the
        ratiometric front end forms of them against its (live) excitation reference: the same
        operations as rollwing_ros.rig.rvdt.read_samples, on arrays."""
        if self._held is None:
            self._held = (int(r.adc_code[0]), float(r.output_voltage[0]))
        code, voltage = self._held
        fe = self.front_end
        r.adc_code[:] = code
        r.output_voltage[:] = voltage
        r.saturated[:] = code <= fe.code_min or code >= fe.code_max
        v = np.clip(voltage / (r.excitation_voltage * self.model.sensitivity), -G_MAX, G_MAX)
        w = np.sqrt(9.0 * v * v + 8.0)
        s = np.cbrt(3.0 * v + w) + np.cbrt(3.0 * v - w)
        r.angle[:] = np.arcsin(np.clip(s, -1.0, 1.0))
