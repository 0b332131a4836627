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
excitation_noise_rms), low-passes that reference (first order, excitation_filter_time, 0.1 s:
the excitation is a steady carrier, and an unfiltered reference would put its noise on every
reading, worst at the extremes of the characteristic) and forms the ratiometric value, which
rejects excitation drift slower than the filter. The published excitation is that filtered
reference.

Roll rate. The wing rolls through full turns, where one sine-like channel is ambiguous (phi or
pi - phi). The conditioner tracks the unwrapped angle with an alpha-beta filter: it predicts
phi + p T, picks the candidate of the inverse characteristic (either branch, any turn) nearest the
prediction, and corrects angle and rate with critically damped fading-memory gains
alpha = 1 - theta^2, beta = (1 - theta)^2, theta = exp(-2 pi f_b T) for a bandwidth f_b. It
has no steady error on a constant roll rate.

Within about 14 deg of the characteristic's extremes (|sin phi| > 0.97, the flat zone) the two
branches meet: one channel reads the same for phi and pi - phi, and a prediction cannot tell a
wing that passed the extreme from one that stopped short of it and turned back. The measurement
can: a wing that passes the extreme brings |sin phi| up to 1, one that turns back does not. During
each visit to the zone the tracker counts the passages through the peak (the smoothed |sin phi|
reaching 1 within four standard deviations of its noise and the sampling step's allowance, with
hysteresis; _peak_test), and takes the reading on the side of entry after an even count, on the
far side after an odd one, reflecting its track about the extreme if it coasted to the other side.
It coasts only close to the peak; elsewhere in the zone it corrects on that reading with gains
weighted by the squared slope of the characteristic (the reading's angle noise grows as 1/cos phi).
So a wing that slows down, stops in the zone (the friction band around reversal) and starts again,
either way, keeps the sign of its roll rate, and a wing at rest there reads at rest. Only a stop
close to an extreme, where the level cannot be told from the peak, remains ambiguous
(R30AChannel.ambiguous_half_width: 1.6 deg at 1 kHz, 2.7 deg at 100 Hz with the defaults; 2 to 3 %
of stops at random angles). A wing that stays at the peak while the prediction runs well beyond
the zone is restarted at rest on the side the count gives. The tracker acquires a wing that
accelerates from rest to 200 rad/s (tested); started at rest on a wing already spinning faster
than about 45 rad/s at 1 kHz it may lock on a wrong rate. Angles are REP 103 (positive right wing
down).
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


#: Indices into the tracker's state (one float64 array, kept across batches).
S_ANGLE, S_RATE, S_VISIT, S_EXT, S_SIDE, S_TOUCHES, S_NEAR, S_LEVEL = range(8)
#: Smoothing of |sin(phi)| for the peak test when the wing moves slowly: an exponential mean with
#: this time constant, s (none when a sample's step is as wide as the near-peak band).
LEVEL_TIME = 0.004
#: The peak test's margin, in standard deviations of the smoothed |sin(phi)|.
PEAK_SIGMAS = 4.0
#: From this angular step per sample (rad) on, a visit to the flat zone is judged by the prediction
#: (a third of the zone's half-width: 8 rad/s at 100 Hz, 82 rad/s at 1 kHz).
FAST_STEP = ZONE_HALF_WIDTH / 3.0
#: After a passage, the level must fall this many margins below 1 before the next one counts
#: (a gap of 2 margins, 8 standard deviations, so that noise on a lingering wing does not count).
RELEASE = 3.0


def ema_gain(period: float, time_constant: float) -> float:
    """Gain of the exponential mean that approximates a first-order low-pass of ``time_constant``
    sampled every ``period`` (1, no filtering, for a time constant of 0)."""
    return 1.0 - math.exp(-period / time_constant) if time_constant > 0.0 else 1.0


@njit(cache=True)
def _ema_sigma(sigma: float, gain: float) -> float:
    """Standard deviation of an exponential mean of gain ``gain`` over white noise of ``sigma``."""
    return sigma * math.sqrt(gain / (2.0 - gain))


@njit(cache=True)
def _peak_margin(step: float, sigma_s: float, slow_gain: float) -> tuple[float, float]:
    """The peak test's smoothing gain and margin for a wing moving ``step`` rad per sample (see
    _peak_test)."""
    band = math.sqrt(2.0 * PEAK_SIGMAS * _ema_sigma(sigma_s, slow_gain))
    gain = min(1.0, max(slow_gain, step / band)) if band > 0.0 else 1.0
    # What the smoothing's lag takes off a peak passed at `step` per sample: half the square of
    # the spread of its kernel, (1 - gain) / gain^2 samples squared, in angle.
    lag = 0.5 * step * step * (1.0 - gain) / (gain * gain)
    margin = min(
        max(PEAK_SIGMAS * _ema_sigma(sigma_s, gain), 1e-9) + 1.0 - math.cos(0.5 * step) + lag,
        (1.0 - DEAD_ZONE) / 3.0,
    )
    return gain, margin


@njit(cache=True)
def _low_pass(x: Any, gain: float, state: Any) -> Any:
    """First-order low-pass of the samples ``x`` (exponential mean of gain ``gain``); ``state[0]``
    carries the filter's output over batches."""
    out = np.empty_like(x)
    y = state[0]
    for i in range(x.shape[0]):
        y += gain * (x[i] - y)
        out[i] = y
    state[0] = y
    return out


@njit(cache=True)
def _peak_test(state: Any, s_abs: float, step: float, sigma_s: float, slow_gain: float) -> float:
    """Count the passages through the characteristic's extreme during a visit to the flat zone.

    A passage brings |sin(phi)| up to 1; a wing that stops short of the extreme and turns back
    never reaches it. The level is |sin(phi)| smoothed (gain ``slow_gain``, from LEVEL_TIME, for
    a slow wing, rising to 1, no smoothing, when the step per sample ``step`` is as wide as the
    near-peak band); it counts as at the peak within PEAK_SIGMAS of its noise plus what the
    sampling step leaves (1 - cos(step / 2)) and what the smoothing's lag takes off; it must fall
    RELEASE times that margin below 1 before another passage counts. A wing that stops within
    that band of the extreme (R30AChannel.ambiguous_half_width) may be given the wrong side.
    """
    gain, margin = _peak_margin(step, sigma_s, slow_gain)
    state[S_LEVEL] += gain * (s_abs - state[S_LEVEL])
    if state[S_NEAR] == 0.0 and state[S_LEVEL] >= 1.0 - margin:
        state[S_NEAR] = 1.0
        state[S_TOUCHES] += 1.0
    elif state[S_NEAR] != 0.0 and state[S_LEVEL] < 1.0 - RELEASE * margin:
        state[S_NEAR] = 0.0
    return margin


@njit(cache=True)
def _candidate_on_side(base: float, ext: float, side: float) -> float:
    """The reading of the measurement (``base`` or ``pi - base``, any turn) on ``side`` (+1 beyond,
    -1 before) of the extreme at ``ext``: the two readings are mirror images about it."""
    two_pi = 2.0 * math.pi
    best = ext
    for branch in range(2):
        cand = base if branch == 0 else math.pi - base
        c = cand + two_pi * round((ext - cand) / two_pi)
        if (c - ext) * side >= 0.0:
            best = c
    return best


@njit(cache=True)
def _track(
    base: Any,
    saturated: Any,
    state: Any,
    period: float,
    alpha: float,
    beta: float,
    linear_range: float,
    sigma_s: float,
    slow_gain: float,
    out_angle: Any,
    out_rate: Any,
    out_status: Any,
) -> None:
    """Alpha-beta tracking of the unwrapped angle through the two branches of the characteristic.

    ``state`` (indices S_*) carries the track and the current visit to the flat zone over batches.
    """
    two_pi = 2.0 * math.pi
    angle, rate = state[S_ANGLE], state[S_RATE]
    for i in range(base.shape[0]):
        predicted = angle + rate * period
        s_abs = abs(math.sin(base[i]))
        in_zone = s_abs > DEAD_ZONE
        forced = math.nan  # a reading the peak test has chosen, if any
        if in_zone and state[S_VISIT] == 0.0:
            # A visit to the flat zone begins: which extreme, and from which side.
            ext0 = 0.5 * math.pi if base[i] > 0.0 else -0.5 * math.pi
            ext = ext0 + two_pi * round((predicted - ext0) / two_pi)
            side = (
                math.copysign(1.0, predicted - ext)
                if predicted != ext
                else -math.copysign(1.0, rate)
            )
            state[S_VISIT], state[S_EXT], state[S_SIDE] = 1.0, ext, side
            state[S_TOUCHES], state[S_NEAR], state[S_LEVEL] = 0.0, 0.0, s_abs
        coast = saturated[i]
        if state[S_VISIT] != 0.0:
            ext = state[S_EXT]
            near_peak = False
            if in_zone and not saturated[i]:
                margin = _peak_test(state, s_abs, abs(rate) * period, sigma_s, slow_gain)
                near_peak = state[S_NEAR] != 0.0 or state[S_LEVEL] >= 1.0 - RELEASE * margin
            # The side the wing is on: the entry side after an even number of passages through
            # the peak, the far side after an odd one.
            want = state[S_SIDE] if state[S_TOUCHES] % 2.0 == 0.0 else -state[S_SIDE]
            if not in_zone:
                state[S_VISIT] = 0.0  # the measurement has left the zone: the visit ends
            if abs(rate) * period > FAST_STEP:
                # A fast wing crosses the zone in a few samples, too few for the peak test, and
                # cannot stop and turn back within it (that would take a deceleration of
                # hundreds of rad/s^2 against the rig's few): trust the prediction, as outside.
                coast = coast or in_zone
            elif near_peak:
                # At the peak the two readings meet and noise swamps the angle: coast. If the
                # prediction has gone well past the flat zone but the wing has not left the
                # peak, the wing slowed down or stopped there: restart the track at rest on the
                # reading on the side the peak test gives.
                coast = True
                if abs(_wrap(predicted - 0.5 * math.pi, math.pi)) > 2.0 * ZONE_HALF_WIDTH:
                    rate = 0.0
                    angle = _candidate_on_side(base[i], ext, want)
                    predicted = angle
            elif not saturated[i]:
                # Away from the peak (in the zone or just out of it) the reading on the side the
                # peak test gives is the measurement. If the coasting track is on the other side,
                # reflect it about the extreme.
                forced = _candidate_on_side(base[i], ext, want)
                if (predicted - ext) * want < 0.0:
                    angle, rate = 2.0 * ext - angle, -rate
                    predicted = 2.0 * ext - predicted
        if coast:
            angle = predicted
        else:
            best = forced
            if math.isnan(best):
                best_err = 1e300
                for branch in range(2):
                    cand = base[i] if branch == 0 else math.pi - base[i]
                    c = cand + two_pi * round((predicted - cand) / two_pi)
                    if abs(c - predicted) < best_err:
                        best, best_err = c, abs(c - predicted)
            resid = best - predicted
            # In the flat zone a reading's angle is noisier as the slope of the characteristic
            # falls (by 1/|cos phi|): weight the correction by the squared slope relative to
            # the zone's edge, where the full gains apply.
            w = 1.0
            if in_zone:
                w = min(1.0, (1.0 - s_abs * s_abs) / (1.0 - DEAD_ZONE * DEAD_ZONE))
            angle = predicted + w * alpha * resid
            rate += w * beta / period * resid
        from_null = abs(angle - math.pi * round(angle / math.pi))
        out_angle[i] = angle
        out_rate[i] = rate
        if saturated[i]:
            out_status[i] = STATUS_SATURATED
        elif from_null > linear_range:
            out_status[i] = STATUS_OUT_OF_LINEAR_RANGE
        else:
            out_status[i] = STATUS_OK
    state[S_ANGLE], state[S_RATE] = angle, rate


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
    excitation_filter_time: float = 0.1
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
        for name in ("noise_rms", "excitation_noise_rms", "excitation_filter_time"):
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


def sigma_sin(model: R30AModel) -> float:
    """Standard deviation of one sample's |sin(phi)| near the characteristic's extremes: the
    output noise and the ADC's quantisation referred to the sensor, and the excitation noise left
    by the reference's filter (an exponential mean of gain a: variance a / (2 - a)), through g = s + s^3/6 (dg/ds = 1.5 at s = 1)."""
    lsb = model.adc_range / 2 ** (model.adc_bits - 1)
    v_noise = math.hypot(model.noise_rms, lsb / math.sqrt(12.0)) / model.gain
    full = model.excitation_voltage * model.sensitivity
    a = ema_gain(1.0 / model.sample_rate, model.excitation_filter_time)
    exc = _ema_sigma(7.0 / 6.0 * model.excitation_noise_rms / model.excitation_voltage, a)
    return math.hypot(v_noise / full, exc) / 1.5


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
        self.sigma_s = sigma_sin(model)
        self.exc_gain = ema_gain(self.period, model.excitation_filter_time)
        self.exc_state = np.array([model.excitation_voltage])
        self.slow_gain = ema_gain(self.period, LEVEL_TIME)
        self.state = np.zeros(8)
        self.reset()

    @property
    def angle(self) -> float:
        """The conditioner's unwrapped angle (rad, REP 103)."""
        return float(self.state[S_ANGLE])

    @property
    def rate(self) -> float:
        """The conditioner's roll rate (rad/s, REP 103)."""
        return float(self.state[S_RATE])

    def ambiguous_half_width(self) -> float:
        """Half-width (rad) of the band about each extreme within which a wing that stops and
        starts again may be given the wrong side: where the smoothed level of a wing at rest can
        lie between the peak test's two thresholds (within 1 - RELEASE margin)."""
        _, margin = _peak_margin(0.0, self.sigma_s, self.slow_gain)
        return math.acos(1.0 - RELEASE * margin)

    def reset(self, angle: float = 0.0) -> None:
        """Start tracking at rest at ``angle`` (rad)."""
        self.state[:] = 0.0
        self.state[S_ANGLE] = angle
        self.exc_state[0] = self.model.excitation_voltage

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
        exc = _low_pass(
            m.excitation_voltage + m.excitation_noise_rms * noise[1], self.exc_gain, self.exc_state
        )
        base = inverse_characteristic(v_meas / (exc * m.sensitivity))
        angle, rate = np.empty(n), np.empty(n)
        status = np.empty(n, dtype=np.int64)
        _track(
            base,
            saturated,
            self.state,
            self.period,
            self.alpha,
            self.beta,
            m.linear_range,
            self.sigma_s,
            self.slow_gain,
            angle,
            rate,
            status,
        )
        return R30ABatch(stamps.copy(), v_meas, exc, code, angle, rate, status)
