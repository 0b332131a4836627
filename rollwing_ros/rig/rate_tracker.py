"""The R30A conditioner's roll-rate tracker: the unwrapped angle and the roll rate from a sine-like
channel's readings (rollwing_ros.rig.rvdt), through full turns and stops.

The wing rolls through full turns, where one sine-like channel is ambiguous (phi or pi - phi). The
conditioner tracks the unwrapped angle with an alpha-beta filter: it predicts phi + p T, picks the
candidate of the inverse characteristic (either branch, any turn) nearest the prediction, and
corrects angle and rate with critically damped fading-memory gains alpha = 1 - theta^2,
beta = (1 - theta)^2, theta = exp(-2 pi f_b T) for a bandwidth f_b. It has no steady error on a
constant roll rate.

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
(RateTracker.ambiguous_half_width: 1.6 deg at 1 kHz, 2.7 deg at 100 Hz with the R30A's defaults;
2 to 3 % of stops at random angles).

Near the peak the characteristic is flat: the reading carries almost nothing about the angle, and
while the tracker coasts its rate is only the one it came in with. A wing at rest there must not
read as rolling (issue 26: at rest at 90.06 deg the channel read a constant 0.066 rad/s for
seconds, through two sweep points, because the track coasted until its prediction was twice the
zone's half-width, 28 deg, past the extreme). What the measurement does say is that the wing is
still within the near-peak band (half-width h = acos(1 - RELEASE margin), the ambiguous band at
rest); a wing moving at the coasting rate would have left it, by the level, once one h past the
extreme. So once the prediction is RESTART_BANDS h past the extreme while the level is still at
the peak, the wing has slowed down or stopped there and the track restarts at rest, on the
reading on the side the count gives. A wing that entered the band at |p| reads at rest within
(RESTART_BANDS + 1) h / |p| of entering it (about 0.8 s at 0.1 rad/s at 1 kHz, where h is 1.6 deg;
1.4 s at 100 Hz, 2.7 deg): the rate cannot be told from rest sooner, since a wing that slow would
itself take about that long to cross the band. (One h is too few: a wing accelerating hard through
its first extreme, with its track still lagging, would be restarted.) The tracker acquires a wing that
accelerates from rest to 200 rad/s in 2 s at 1 kHz (tested: the first extreme, passed at 18 rad/s
with the track still lagging, gives the rate the wrong sign for two samples). Started at rest on a
wing already spinning, it can take the mirror track (the opposite rate) if the wing reaches an
extreme before the rate has settled (at 1 kHz: from 5 rad/s when started in the flat zone, from
about 30 rad/s when started 25 deg short of an extreme), and above about 50 rad/s it may lock on a
wrong rate. Angles are REP 103 (positive right wing down).

The compiled loop (:func:`track`) keeps everything it carries over batches in one float64 array,
the state, and takes its constants in another, the parameters, each indexed by the names below:

======================  ==============================================================
state slot              meaning
======================  ==============================================================
``S_ANGLE``             the tracked unwrapped angle, rad
``S_RATE``              the tracked roll rate, rad/s
``S_IN_VISIT``          1 during a visit to the flat zone, else 0
``S_EXTREME``           the visit's extreme, rad (pi/2 + k pi, on the track's turn)
``S_ENTRY_SIDE``        the side of the extreme the visit began on: +1 beyond, -1 before
``S_PASSAGES``          passages through the peak counted during the visit
``S_AT_PEAK``           1 while the level is at the peak (until it falls RELEASE margins below)
``S_LEVEL``             the smoothed |sin(phi)| the peak test compares with 1
======================  ==============================================================

======================  ==============================================================
parameter               meaning
======================  ==============================================================
``P_PERIOD``            the sample period T, s
``P_ALPHA``             the angle gain alpha = 1 - theta^2
``P_BETA``              the rate gain beta = (1 - theta)^2 (times 1/T on the rate)
``P_LINEAR_RANGE``      the characteristic's linear range about each null, rad (status)
``P_SIGMA_S``           one reading's standard deviation of |sin(phi)| (rvdt.sigma_sin)
``P_SLOW_GAIN``         the peak level's exponential-mean gain for a slow wing (LEVEL_TIME)
======================  ==============================================================
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from rollwing_ros.rig.ema import ema_gain, ema_sigma

#: Status of a sample (the R30AChannel message's constants).
STATUS_OK = 0
STATUS_OUT_OF_LINEAR_RANGE = 1
STATUS_SATURATED = 2

#: |sin(phi)| above which the tracker coasts (within about 14 deg of the extremes at +-90 deg).
DEAD_ZONE = 0.97
ZONE_HALF_WIDTH = math.acos(DEAD_ZONE)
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

#: A wing still at the peak while the coasting prediction is this many near-peak half-bands past
#: the extreme has slowed down or stopped there, and the track restarts at rest (a wing moving at
#: the coasting rate is out of the band, by the level, once it is one half-band past).
RESTART_BANDS = 2.0

#: State slots (see the module's table).
S_ANGLE, S_RATE, S_IN_VISIT, S_EXTREME, S_ENTRY_SIDE, S_PASSAGES, S_AT_PEAK, S_LEVEL = range(8)
N_STATE = 8
#: Parameter slots (see the module's table).
P_PERIOD, P_ALPHA, P_BETA, P_LINEAR_RANGE, P_SIGMA_S, P_SLOW_GAIN = range(6)
N_PAR = 6


@njit(cache=True)
def _wrap(x: float, period: float) -> float:
    """x reduced to [-period/2, period/2]."""
    return x - period * round(x / period)


@njit(cache=True)
def _peak_margin(step: float, sigma_s: float, slow_gain: float) -> tuple[float, float]:
    """The peak test's smoothing gain and margin for a wing moving ``step`` rad per sample (see
    _peak_test)."""
    band = math.sqrt(2.0 * PEAK_SIGMAS * ema_sigma(sigma_s, slow_gain))
    gain = min(1.0, max(slow_gain, step / band)) if band > 0.0 else 1.0
    # What the smoothing's lag takes off a peak passed at `step` per sample: half the square of
    # the spread of its kernel, (1 - gain) / gain^2 samples squared, in angle.
    lag = 0.5 * step * step * (1.0 - gain) / (gain * gain)
    margin = min(
        max(PEAK_SIGMAS * ema_sigma(sigma_s, gain), 1e-9) + 1.0 - math.cos(0.5 * step) + lag,
        (1.0 - DEAD_ZONE) / 3.0,
    )
    return gain, margin


@njit(cache=True)
def _peak_test(state: Any, s_abs: float, step: float, sigma_s: float, slow_gain: float) -> float:
    """Count the passages through the characteristic's extreme during a visit to the flat zone.

    A passage brings |sin(phi)| up to 1; a wing that stops short of the extreme and turns back
    never reaches it. The level is |sin(phi)| smoothed (gain ``slow_gain``, from LEVEL_TIME, for
    a slow wing, rising to 1, no smoothing, when the step per sample ``step`` is as wide as the
    near-peak band); it counts as at the peak within PEAK_SIGMAS of its noise plus what the
    sampling step leaves (1 - cos(step / 2)) and what the smoothing's lag takes off; it must fall
    RELEASE times that margin below 1 before another passage counts. A wing that stops within
    that band of the extreme (RateTracker.ambiguous_half_width) may be given the wrong side.
    Returns the margin.
    """
    gain, margin = _peak_margin(step, sigma_s, slow_gain)
    state[S_LEVEL] += gain * (s_abs - state[S_LEVEL])
    if state[S_AT_PEAK] == 0.0 and state[S_LEVEL] >= 1.0 - margin:
        state[S_AT_PEAK] = 1.0
        state[S_PASSAGES] += 1.0
    elif state[S_AT_PEAK] != 0.0 and state[S_LEVEL] < 1.0 - RELEASE * margin:
        state[S_AT_PEAK] = 0.0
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
def track(
    base: Any,
    saturated: Any,
    state: Any,
    par: Any,
    out_angle: Any,
    out_rate: Any,
    out_status: Any,
) -> None:
    """Alpha-beta tracking of the unwrapped angle through the two branches of the characteristic.

    ``base``: the readings (rad in [-pi/2, pi/2]); ``saturated``: the ADC's flags; ``state``
    (slots S_*) carries the track and the current visit to the flat zone over batches; ``par``
    (slots P_*). Writes the batch's angle, rate and status into the ``out_*`` arrays (of the
    batch's length; allocated by the caller, which is faster than returning them).
    """
    period, alpha, beta = par[P_PERIOD], par[P_ALPHA], par[P_BETA]
    linear_range, sigma_s, slow_gain = par[P_LINEAR_RANGE], par[P_SIGMA_S], par[P_SLOW_GAIN]
    two_pi = 2.0 * math.pi
    angle, rate = state[S_ANGLE], state[S_RATE]
    for i in range(base.shape[0]):
        predicted = angle + rate * period
        s_abs = abs(math.sin(base[i]))
        in_zone = s_abs > DEAD_ZONE
        forced = math.nan  # a reading the peak test has chosen, if any
        if in_zone and state[S_IN_VISIT] == 0.0:
            # A visit to the flat zone begins: which extreme, and from which side.
            ext0 = 0.5 * math.pi if base[i] > 0.0 else -0.5 * math.pi
            ext = ext0 + two_pi * round((predicted - ext0) / two_pi)
            side = (
                math.copysign(1.0, predicted - ext)
                if predicted != ext
                else -math.copysign(1.0, rate)
            )
            state[S_IN_VISIT], state[S_EXTREME], state[S_ENTRY_SIDE] = 1.0, ext, side
            state[S_PASSAGES], state[S_AT_PEAK], state[S_LEVEL] = 0.0, 0.0, s_abs
        coast = saturated[i]
        if state[S_IN_VISIT] != 0.0:
            ext = state[S_EXTREME]
            near_peak = False
            margin = 0.0
            if in_zone and not saturated[i]:
                margin = _peak_test(state, s_abs, abs(rate) * period, sigma_s, slow_gain)
                near_peak = state[S_AT_PEAK] != 0.0 or state[S_LEVEL] >= 1.0 - RELEASE * margin
            # The side the wing is on: the entry side after an even number of passages through
            # the peak, the far side after an odd one.
            entry = state[S_ENTRY_SIDE]
            want = entry if state[S_PASSAGES] % 2.0 == 0.0 else -entry
            if not in_zone:
                state[S_IN_VISIT] = 0.0  # the measurement has left the zone: the visit ends
            if abs(rate) * period > FAST_STEP:
                # A fast wing crosses the zone in a few samples, too few for the peak test, and
                # cannot stop and turn back within it (that would take a deceleration of
                # hundreds of rad/s^2 against the rig's few): trust the prediction, as outside.
                coast = coast or in_zone
            elif near_peak:
                # At the peak the two readings meet and noise swamps the angle: coast. A wing
                # moving at the coasting rate leaves the near-peak band (half-width h, where the
                # level is within RELEASE margins of 1) once it is h past the extreme; if the
                # prediction has gone RESTART_BANDS h past it while the measurement is still at
                # the peak, the wing slowed down or stopped there, and coasting on would invent
                # motion (issue 26: a wing at rest at 90.06 deg read a constant 0.066 rad/s for
                # seconds): restart the track at rest on the reading on the side the peak test
                # gives.
                coast = True
                if abs(predicted - ext) > RESTART_BANDS * math.acos(1.0 - RELEASE * margin):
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


class RateTracker:
    """The tracker's parameters and state (float64 arrays, slots P_* and S_*) for a channel sampled
    every ``period`` s with rate bandwidth ``bandwidth`` Hz; ``sigma_s`` is one reading's standard
    deviation of |sin(phi)| near the extremes (rvdt.sigma_sin)."""

    def __init__(self, period: float, bandwidth: float, linear_range: float, sigma_s: float):
        theta = math.exp(-2.0 * math.pi * bandwidth * period)
        par = np.zeros(N_PAR)
        par[P_PERIOD] = period
        par[P_ALPHA] = 1.0 - theta**2
        par[P_BETA] = (1.0 - theta) ** 2
        par[P_LINEAR_RANGE] = linear_range
        par[P_SIGMA_S] = sigma_s
        par[P_SLOW_GAIN] = ema_gain(period, LEVEL_TIME)
        self.par = par
        self.state = np.zeros(N_STATE)

    @property
    def angle(self) -> float:
        """The tracked unwrapped angle (rad)."""
        return float(self.state[S_ANGLE])

    @property
    def rate(self) -> float:
        """The tracked roll rate (rad/s)."""
        return float(self.state[S_RATE])

    def reset(self, angle: float = 0.0) -> None:
        """Start tracking at rest at ``angle`` (rad), outside any visit to the flat zone."""
        self.state[:] = 0.0
        self.state[S_ANGLE] = angle

    def ambiguous_half_width(self) -> float:
        """Half-width (rad) of the band about each extreme within which a wing that stops and
        starts again may be given the wrong side: where the smoothed level of a wing at rest can
        lie between the peak test's two thresholds (within 1 - RELEASE margin)."""
        _, margin = _peak_margin(0.0, self.par[P_SIGMA_S], self.par[P_SLOW_GAIN])
        return math.acos(1.0 - RELEASE * margin)

    def run(
        self, base: NDArray[np.floating[Any]], saturated: NDArray[np.bool_]
    ) -> tuple[NDArray[np.floating[Any]], NDArray[np.floating[Any]], NDArray[np.integer[Any]]]:
        """Track a batch of readings: (angle, rate, status) arrays; the state carries over."""
        n = base.shape[0]
        angle, rate, status = np.empty(n), np.empty(n), np.empty(n, dtype=np.int64)
        track(base, saturated, self.state, self.par, angle, rate, status)
        return angle, rate, status
