"""The R30A's sensor and the conditioner's front end: an AC-excited RVDT, gain, noise, ADC and the
ratiometric reading (what the rate tracker, rollwing_ros.rig.rate_tracker, is given).

Sensor. An RVDT's demodulated output, referred to its excitation, is an odd, sine-like function of
the shaft angle with two nulls 180 deg apart. We use ratio = S g(phi), g = s + s^3/6 with
s = sin(phi): g is phi to third order (the Taylor series of arcsin), so within +-30 deg it is
linear to about 0.25 % of full range about the best straight line (0.53 % of reading at 30 deg
against the tangent), 7 % low at 60 deg, with extremes at +-90 deg and nulls at 0 and 180 deg:
the behaviour the R30A family's data sheets describe (linear range +-30 deg). The sensitivity
S (V/V per rad), the excitation (3 V rms) and the conditioner gain are typical values for such a
sensor and DAQ, not values from the paper; all are parameters (rollwing_ros.rig.r30a.R30AModel).

Signal chain, per sample (sample_rate Hz): output V_out = V_exc S g(phi); the conditioner
amplifies it by ``gain``, adds white noise (noise_rms, V at the ADC) and digitises it (adc_bits
over +-adc_range, with saturation); it measures the excitation on a second channel (with
excitation_noise_rms), low-passes that reference (first order, excitation_filter_time, 0.1 s:
the excitation is a steady carrier, and an unfiltered reference would put its noise on every
reading, worst at the extremes of the characteristic) and forms the ratiometric value, which
rejects excitation drift slower than the filter. The published excitation is that filtered
reference. The ratiometric value through the inverse characteristic is the reading: an angle in
[-90, 90] deg, ambiguous between phi and 180 deg - phi and by whole turns.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from rollwing_ros.rig.ema import ema_gain, ema_sigma, low_pass

if TYPE_CHECKING:
    from rollwing_ros.rig.r30a import R30AModel

#: The range of g = s + s^3/6 over s in [-1, 1]: +-7/6 at the extremes phi = +-90 deg.
G_MAX = 7.0 / 6.0


def characteristic(phi: NDArray[np.floating[Any]] | float) -> Any:
    """g(phi) = s + s^3/6, s = sin(phi): the sensor's normalised output (1 rad slope at 0)."""
    s = np.sin(phi)
    return s + s**3 / 6.0


def inverse_characteristic(value: NDArray[np.floating[Any]] | float) -> Any:
    """The angle in [-pi/2, pi/2] with g = value (clipped to g's range +-7/6).

    s + s^3/6 = v is the depressed cubic s^3 + 6 s - 6 v = 0, whose one real root is Cardano's
    s = cbrt(3 v + w) + cbrt(3 v - w), w = sqrt(9 v^2 + 8): exact, with no iteration (a
    Newton iteration to the same root took as long as the aeroelastic step of a chunk).
    """
    v = np.clip(value, -G_MAX, G_MAX)
    w = np.sqrt(9.0 * v * v + 8.0)
    s = np.cbrt(3.0 * v + w) + np.cbrt(3.0 * v - w)
    return np.arcsin(np.clip(s, -1.0, 1.0))


def sigma_sin(model: R30AModel) -> float:
    """Standard deviation of one reading's |sin(phi)| near the characteristic's extremes: the
    output noise and the ADC's quantisation referred to the sensor, and the excitation noise left
    by the reference's filter (an exponential mean of gain a: variance a / (2 - a)), through
    g = s + s^3/6 (dg/ds = 1.5 at s = 1)."""
    lsb = model.adc_range / 2 ** (model.adc_bits - 1)
    v_noise = math.hypot(model.noise_rms, lsb / math.sqrt(12.0)) / model.gain
    full = model.excitation_voltage * model.sensitivity
    a = ema_gain(1.0 / model.sample_rate, model.excitation_filter_time)
    exc = ema_sigma(G_MAX * model.excitation_noise_rms / model.excitation_voltage, a)
    return math.hypot(v_noise / full, exc) / 1.5


class Reading(NamedTuple):
    """One batch through the front end (arrays of the batch's length; SI)."""

    output_voltage: NDArray[np.floating[Any]]  # the digitised output referred to the sensor, V
    excitation_voltage: NDArray[np.floating[Any]]  # the filtered excitation reference, V
    adc_code: NDArray[np.integer[Any]]
    saturated: NDArray[np.bool_]  # the ADC at either end of its range
    angle: NDArray[np.floating[Any]]  # the reading, rad in [-pi/2, pi/2] (one of two branches)


class RatiometricConditioner:
    """Gain, noise, ADC and excitation reference of one channel; the reference filter's state is
    kept across batches."""

    def __init__(self, model: R30AModel):
        self.model = model
        half = 2 ** (model.adc_bits - 1)
        self.code_min, self.code_max = -half, half - 1
        self.lsb = model.adc_range / half
        self.exc_gain = ema_gain(1.0 / model.sample_rate, model.excitation_filter_time)
        self.exc_state = np.array([model.excitation_voltage])

    def reset(self) -> None:
        """The excitation reference at its nominal value."""
        self.exc_state[0] = self.model.excitation_voltage

    def read(
        self, true_angles: NDArray[np.floating[Any]], noise: NDArray[np.floating[Any]]
    ) -> Reading:
        """Digitise the output for the true angles (rad) with unit white noise ``noise`` (shape
        (2, n): row 0 the output channel's, row 1 the excitation channel's)."""
        m = self.model
        v_out = m.excitation_voltage * m.sensitivity * characteristic(true_angles)
        code = np.rint((m.gain * v_out + m.noise_rms * noise[0]) / self.lsb)
        saturated = (code <= self.code_min) | (code >= self.code_max)
        code = np.clip(code, self.code_min, self.code_max).astype(np.int64)
        v_meas = code * self.lsb / m.gain
        exc = low_pass(
            m.excitation_voltage + m.excitation_noise_rms * noise[1], self.exc_gain, self.exc_state
        )
        angle = inverse_characteristic(v_meas / (exc * m.sensitivity))
        return Reading(v_meas, exc, code, saturated, angle)
