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
from numba import njit
from numpy.typing import NDArray

from rollwing_ros.rig.ema import ema_gain, ema_sigma, low_pass

if TYPE_CHECKING:
    from rollwing_ros.rig.r30a_model import R30AModel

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


@njit(cache=True)
def read_samples(  # type: ignore[no-untyped-def]
    true_angles,
    noise,
    full_scale,
    gain,
    noise_rms,
    lsb,
    code_min,
    code_max,
    excitation,
    excitation_noise_rms,
    exc_gain,
    exc_state,
    sensitivity,
    out_voltage,
    out_excitation,
    out_code,
    out_saturated,
    out_angle,
):
    """The front end, sample by sample, compiled (:meth:`RatiometricConditioner.read` gives its
    arguments): the output ``full_scale`` g(phi) (full_scale = V_exc S), amplified, with its
    noise, digitised; the excitation reference low-passed (ema.low_pass, gain ``exc_gain``,
    carried in ``exc_state[0]``); the ratiometric value through the inverse characteristic. The
    same operations in the same order as :func:`characteristic` and
    :func:`inverse_characteristic` on arrays (tests/rig/test_rvdt.py holds the two together), in
    one pass instead of a dozen array passes per batch."""
    exc = low_pass(excitation + excitation_noise_rms * noise[1], exc_gain, exc_state)
    for i in range(true_angles.shape[0]):
        s = math.sin(true_angles[i])
        v_out = full_scale * (s + s**3.0 / 6.0)
        code = np.rint((gain * v_out + noise_rms * noise[0, i]) / lsb)
        out_saturated[i] = code <= code_min or code >= code_max
        code = min(max(code, code_min), code_max)
        out_code[i] = np.int64(code)
        v_meas = np.float64(out_code[i]) * lsb / gain
        out_voltage[i] = v_meas
        out_excitation[i] = exc[i]
        v = min(max(v_meas / (exc[i] * sensitivity), -G_MAX), G_MAX)
        w = math.sqrt(9.0 * v * v + 8.0)
        r = np.cbrt(3.0 * v + w) + np.cbrt(3.0 * v - w)
        out_angle[i] = math.asin(min(max(r, -1.0), 1.0))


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
        n = true_angles.shape[0]
        out = Reading(
            np.empty(n),
            np.empty(n),
            np.empty(n, dtype=np.int64),
            np.empty(n, dtype=np.bool_),
            np.empty(n),
        )
        read_samples(
            np.asarray(true_angles, dtype=np.float64),
            noise,
            m.excitation_voltage * m.sensitivity,
            float(m.gain),
            float(m.noise_rms),
            self.lsb,
            float(self.code_min),
            float(self.code_max),
            float(m.excitation_voltage),
            float(m.excitation_noise_rms),
            self.exc_gain,
            self.exc_state,
            float(m.sensitivity),
            out.output_voltage,
            out.excitation_voltage,
            out.adc_code,
            out.saturated,
            out.angle,
        )
        return out
