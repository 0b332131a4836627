"""The R30A channel: an AC-excited RVDT angle sensor and the conditioner that derives roll rate.

Sensor. An RVDT's demodulated output, referred to its excitation, is an odd, sine-like function of
the shaft angle with two nulls 180 deg apart. We use ratio = S g(phi), g = s + s^3/6 with
s = sin(phi): g is phi to third order (the Taylor series of arcsin), so within +-30 deg it is
linear to about 0.25 % of full range about the best straight line (0.53 % of reading at 30 deg
against the tangent), 7 % low at 60 deg, with extremes at +-90 deg and nulls at 0 and 180 deg:
the behaviour the R30A family's data sheets describe (linear range +-30 deg). The sensitivity
S (V/V per rad), the excitation (3 V rms) and the conditioner gain are typical values for such a
sensor and DAQ, not values from the paper; all are parameters.

Signal chain, per sample (sample_rate Hz): output V_out = V_exc S g(phi); the conditioner
amplifies it by ``gain``, adds white noise (noise_rms, V at the ADC) and digitises it (adc_bits
over +-adc_range, with saturation); it measures the excitation on a second channel (with
excitation_noise_rms) and forms the ratiometric value, which rejects excitation drift.

Roll rate. The wing rolls through full turns, where one sine-like channel is ambiguous (phi or
pi - phi). The conditioner tracks the unwrapped angle with an alpha-beta filter: it predicts
phi + p T, picks the candidate of the inverse characteristic (either branch, any turn) nearest the
prediction, and corrects angle and rate with critically damped fading-memory gains
alpha = 1 - theta^2, beta = (1 - theta)^2, theta = exp(-2 pi f_b T) for a bandwidth f_b. It
has no steady error on a constant roll rate. Within about 14 deg of the characteristic's extremes
(|sin phi| > 0.97) the output is flat, noise swamps the angle and the two branches meet, so a slow
wing could be tracked onto the mirror branch and its rate sign flipped: there the tracker coasts
on its prediction, until the prediction leaves the zone while the measurement stays (a wing that
stopped there), when the measurement takes over again. Angles are REP 103 (positive right wing down).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

STATUS_OK = 0
STATUS_OUT_OF_LINEAR_RANGE = 1
STATUS_SATURATED = 2

#: |sin(phi)| above which the tracker coasts (within about 14 deg of the extremes at +-90 deg).
DEAD_ZONE = 0.97
ZONE_HALF_WIDTH = math.acos(DEAD_ZONE)


def characteristic(phi: NDArray[np.floating[Any]] | float) -> Any:
    """g(phi) = s + s^3/6, s = sin(phi): the sensor's normalised output (1 rad slope at 0)."""
    s = np.sin(phi)
    return s + s**3 / 6.0


def inverse_characteristic(value: NDArray[np.floating[Any]] | float) -> Any:
    """The angle in [-pi/2, pi/2] with g = value (clipped to g's range +-7/6), Newton on s."""
    v = np.clip(value, -7.0 / 6.0, 7.0 / 6.0)
    s = np.clip(v, -1.0, 1.0)
    for _ in range(8):
        s = np.clip(s - (s + s**3 / 6.0 - v) / (1.0 + 0.5 * s * s), -1.0, 1.0)
    return np.arcsin(s)


@njit(cache=True)
def _wrap(x: float, period: float) -> float:
    """x reduced to [-period/2, period/2]."""
    return x - period * round(x / period)


@njit(cache=True)
def _track(
    base: Any,
    saturated: Any,
    angle: float,
    rate: float,
    period: float,
    alpha: float,
    beta: float,
    linear_range: float,
    out_angle: Any,
    out_rate: Any,
    out_status: Any,
) -> tuple[float, float]:
    """Alpha-beta tracking of the unwrapped angle through the two branches of the characteristic."""
    two_pi = 2.0 * math.pi
    for i in range(base.shape[0]):
        predicted = angle + rate * period
        in_zone = abs(math.sin(base[i])) > DEAD_ZONE
        # Distance of the prediction from the nearest extreme of the characteristic.
        from_extreme = abs(_wrap(predicted - 0.5 * math.pi, math.pi))
        if in_zone and from_extreme > 2.0 * ZONE_HALF_WIDTH:
            # The prediction has gone well past the flat zone but the wing has not left it: the
            # wing slowed down or stopped there. Restart the track on the measurement, at rest.
            rate = 0.0
            mirror = math.pi - base[i]
            near_base = abs(_wrap(angle - base[i], two_pi)) < abs(_wrap(angle - mirror, two_pi))
            c = base[i] if near_base else mirror
            angle = c + two_pi * round((angle - c) / two_pi)
            predicted = angle
        if saturated[i] or (in_zone and from_extreme <= 2.0 * ZONE_HALF_WIDTH):
            # Saturated, or near an extreme of the characteristic, where one channel cannot tell
            # phi from pi - phi (nor the direction of motion): coast on the prediction. Once the
            # prediction has left the dead zone but the measurement has not, the wing has slowed
            # or stopped there, and the measurement corrects the track again.
            angle = predicted
        else:
            best = predicted
            best_err = 1e300
            for branch in range(2):
                cand = base[i] if branch == 0 else math.pi - base[i]
                c = cand + two_pi * round((predicted - cand) / two_pi)
                if abs(c - predicted) < best_err:
                    best, best_err = c, abs(c - predicted)
            resid = best - predicted
            angle = predicted + alpha * resid
            rate += beta / period * resid
        from_null = abs(angle - math.pi * round(angle / math.pi))
        out_angle[i] = angle
        out_rate[i] = rate
        if saturated[i]:
            out_status[i] = STATUS_SATURATED
        elif from_null > linear_range:
            out_status[i] = STATUS_OUT_OF_LINEAR_RANGE
        else:
            out_status[i] = STATUS_OK
    return angle, rate


@dataclass(frozen=True)
class R30AModel:
    """Parameters of the sensor and its conditioner (SI)."""

    sample_rate: float = 1000.0
    excitation_voltage: float = 3.0
    sensitivity: float = 0.131  # V/V per rad: 2.29 mV/V/deg
    gain: float = 20.0
    adc_bits: int = 16
    adc_range: float = 10.0
    noise_rms: float = 1.0e-3
    excitation_noise_rms: float = 1.0e-3
    rate_bandwidth: float = 10.0
    linear_range: float = math.radians(30.0)

    def __post_init__(self) -> None:
        for name in (
            "sample_rate",
            "excitation_voltage",
            "sensitivity",
            "gain",
            "adc_range",
            "rate_bandwidth",
            "linear_range",
        ):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"R30A {name} must be positive and finite (got {v})")
        for name in ("noise_rms", "excitation_noise_rms"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"R30A {name} must be >= 0 (got {v})")
        if not (4 <= self.adc_bits <= 32):
            raise ValueError(f"R30A adc_bits must lie in 4..32 (got {self.adc_bits})")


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
        theta = math.exp(-2.0 * math.pi * model.rate_bandwidth * self.period)
        self.alpha = 1.0 - theta**2
        self.beta = (1.0 - theta) ** 2
        half = 2 ** (model.adc_bits - 1)
        self.code_min, self.code_max = -half, half - 1
        self.lsb = model.adc_range / half
        self.reset()

    def reset(self, angle: float = 0.0) -> None:
        """Start tracking at rest at ``angle`` (rad)."""
        self.angle = angle
        self.rate = 0.0

    def sample_batch(
        self, stamps: NDArray[np.floating[Any]], true_angles: NDArray[np.floating[Any]]
    ) -> R30ABatch:
        """Digitise the output for the true angles (REP 103, rad) and run the conditioner."""
        m = self.model
        n = stamps.shape[0]
        noise = self.rng.standard_normal((2, n))
        v_out = m.excitation_voltage * m.sensitivity * characteristic(true_angles)
        code = np.rint((m.gain * v_out + m.noise_rms * noise[0]) / self.lsb)
        saturated = (code <= self.code_min) | (code >= self.code_max)
        code = np.clip(code, self.code_min, self.code_max).astype(np.int64)
        v_meas = code * self.lsb / m.gain
        exc = m.excitation_voltage + m.excitation_noise_rms * noise[1]
        base = inverse_characteristic(v_meas / (exc * m.sensitivity))
        angle, rate = np.empty(n), np.empty(n)
        status = np.empty(n, dtype=np.int64)
        self.angle, self.rate = _track(
            base,
            saturated,
            self.angle,
            self.rate,
            self.period,
            self.alpha,
            self.beta,
            m.linear_range,
            angle,
            rate,
            status,
        )
        return R30ABatch(stamps.copy(), v_meas, exc, code, angle, rate, status)
