"""The twin beside the rig: driven by the rig's measured airspeed and surfaces, sampled at the
rig's R30A instants, so that its roll rate is a prediction of each measured sample.

The twin is the sim node's :class:`rollwing_ros.rig.rig.Rig` (the paper's unsteady vortex
lattice, Eqs. 9-10 and 16, the stick rule of Eqs. 24-25, the roll inertia and the R30A chain),
in-process, with three differences that make it a shadow rather than a simulation:

* **The tunnel is the rig's.** Each measured /tunnel/state sets the twin's setpoint to the
  measured setpoint and puts its airspeed at the measured airspeed
  (:meth:`Rig.set_measured_airspeed`); between samples the twin's own tunnel law (lag and rate
  limit) carries it on. A twin bag's airspeed is then followed exactly; a real tunnel's is
  corrected at every state sample (20-100 Hz).
* **The surfaces are the rig's**, from /wing/state's eta_te and eta_le (or the surface
  commands). The spring is *not* taken from the measurement: a spring that locks without
  being commanded is one of the departures the shadow is there to see (``follow_spring``
  takes it from the measurement, for runs that lock it on purpose).
* **The R30A is noise-free**: the same RVDT, ADC, excitation reference and rate tracker with
  both noise levels 0, so that the prediction is what the transducer would read without
  noise; the residual (measured minus predicted) then carries the rig's noise once, not twice.

Times are the twin's (s since its reset, ``stamp - origin``). Lock-step: the twin advances to
each measured sample instant and takes its own R30A sample there (the rig samples at k / rate
since its reset, the sim node's R30A at ``origin + k / rate``: for a twin bag with its
/rig/description origin the instants coincide); measured and predicted samples pair by the
nearest instant within half a period. Events (tunnel and surface samples) are applied at their
instants when they arrive before the twin gets there, at once when they arrive late; a late
airspeed corrects the twin's by what it was off at the sample's instant (the twin's airspeed
then, from its recent history), not by putting back the airspeed of an instant past.
"""

from __future__ import annotations

import collections
import heapq
import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rollwing_ros.aeroelastic.config import RigConfig
from rollwing_ros.rig.rig import CommandRejected, Rig
from rollwing_ros.rig.twin_config import TwinConfig
from rollwing_ros.shadow_replay.run import BatchedChannel

FloatArray = NDArray[np.floating[Any]]

#: A target is reached at the first step boundary at or after ``target - TOLERANCE`` (s), as in
#: rollwing_ros.shadow_replay.run.
TOLERANCE = 1e-6

#: Advances kept in the airspeed history (for late tunnel samples).
HISTORY = 2048
#: Below this (s) an advance is not made: the instant is taken as reached (see _advance_to).
SLACK = 1e-9

_TUNNEL, _SURFACES, _SPRING = 0, 1, 2


@dataclass(frozen=True)
class Predicted:
    """The twin's samples paired with measured ones (arrays of equal length)."""

    time: FloatArray  # s, twin time of the measured sample
    measured: FloatArray  # rad/s, REP 103
    predicted: FloatArray  # rad/s, REP 103
    angle: FloatArray  # rad, REP 103: the twin's R30A angle
    code: NDArray[np.int64]  # the twin's ADC code
    index: NDArray[np.intp]  # index of each pair in the measured batch given to predict()
    regime: int  # the twin's regime at the end (WingState REGIME_*)
    airspeed: float  # the twin's (the measured) airspeed at the end, m/s


def quiet_twin(twin: TwinConfig) -> TwinConfig:
    """The twin section with the R30A's noise levels 0 (the chain otherwise the same)."""
    return replace(twin, r30a=replace(twin.r30a, noise_rms=0.0, excitation_noise_rms=0.0))


class LiveTwin:
    """The twin driven by a rig's measurements (module docstring)."""

    def __init__(self, cfg: RigConfig, twin: TwinConfig, follow_spring: bool = False):
        self.rig = Rig(cfg, quiet_twin(twin), seed=0)
        # The channel digitises once per predict() (a call costs ~0.3 ms whatever its length).
        self.channel = BatchedChannel(self.rig.sensor)
        self.rig.sensor = self.channel  # type: ignore[assignment]
        self.period = self.channel.period
        self.follow_spring = follow_spring
        self._events: list[tuple[float, int, int, tuple[float, ...]]] = []
        self._n = 0
        self._pending_t: list[FloatArray] = []
        self._pending_p: list[FloatArray] = []
        self._pending_a: list[FloatArray] = []
        self._pending_c: list[NDArray[np.int64]] = []
        self.setpoint = 0.0
        self.airspeed = 0.0
        self.late_events = 0
        #: (twin time, airspeed) after recent advances, for late tunnel samples.
        self._history: collections.deque[tuple[float, float]] = collections.deque(maxlen=HISTORY)

    # ------------------------------------------------------------------ inputs
    def tunnel(self, t: float, setpoint: float, airspeed: float) -> None:
        """A measured /tunnel/state at twin time ``t`` (s): setpoint and airspeed, m/s."""
        self._push(t, _TUNNEL, (setpoint, airspeed))

    def surfaces(self, t: float, eta_te: float, eta_le: float) -> None:
        """Measured surface rotations (rad) at twin time ``t``."""
        self._push(t, _SURFACES, (eta_te, eta_le))

    def spring(self, t: float, locked: bool) -> None:
        """The measured spring state at ``t``: applied only with ``follow_spring``."""
        if self.follow_spring:
            self._push(t, _SPRING, (1.0 if locked else 0.0,))

    def _push(self, t: float, kind: int, values: tuple[float, ...]) -> None:
        if not all(math.isfinite(v) for v in (t, *values)):
            return  # a non-finite measurement is not a command; the node counts it
        heapq.heappush(self._events, (float(t), self._n, kind, values))
        self._n += 1

    @property
    def time(self) -> float:
        return self.rig.time

    # ------------------------------------------------------------------ stepping
    def _airspeed_at(self, t: float) -> float | None:
        """The twin's airspeed at a past instant ``t`` (its history, linear), or None."""
        h = self._history
        if not h or t < h[0][0]:
            return None
        ts = np.fromiter((x[0] for x in h), float, len(h))
        us = np.fromiter((x[1] for x in h), float, len(h))
        return float(np.interp(t, ts, us))

    def _apply(
        self, kind: int, values: tuple[float, ...], late: bool = False, at: float = 0.0
    ) -> None:
        """Apply an event now (module docstring: a late airspeed corrects by its offset)."""
        rig = self.rig
        try:
            if kind == _TUNNEL:
                top = rig.twin.tunnel.max_speed
                self.setpoint = min(max(values[0], 0.0), top)
                rig.set_airspeed(self.setpoint)
                if not late:
                    rig.set_measured_airspeed(values[1])
                else:
                    then = self._airspeed_at(at)
                    if then is not None:
                        rig.set_measured_airspeed(rig.state().airspeed + values[1] - then)
                self.airspeed = min(max(values[1], 0.0), top)
            elif kind == _SURFACES:
                lim = rig.twin.max_deflection
                rig.set_surfaces(min(max(values[0], -lim), lim), min(max(values[1], -lim), lim))
            else:
                rig.set_spring_locked(values[0] > 0.5)
        except CommandRejected:
            pass  # clipped above: cannot happen with finite values

    def _advance_to(self, target: float) -> None:
        """Advance to ``target`` (twin time, s), applying the events due on the way.

        An instant within :data:`TOLERANCE` + :data:`SLACK` of the twin's time counts as
        reached: a smaller advance would not move the rig's clock (float rounding at hundreds
        of seconds), and the loop would not end."""
        ev = self._events
        reach = TOLERANCE + SLACK
        while True:
            now = self.rig.time
            while ev and ev[0][0] <= now + reach:
                t, _, kind, values = heapq.heappop(ev)
                late = t < now - self.period
                if late:
                    self.late_events += 1
                self._apply(kind, values, late, t)
            if now >= target - reach:
                return
            nxt = min(ev[0][0] if ev else math.inf, target)
            self.rig.advance(max(nxt - TOLERANCE - now, SLACK))
            if self.rig.time <= now:  # (cannot happen with SLACK; never loop on it)
                return
            self._history.append((self.rig.time, self.rig.state().airspeed))

    def predict(self, t: FloatArray, measured: FloatArray) -> Predicted:
        """Advance to the last of the measured instants ``t`` (twin time, s, ascending) and pair
        each measured roll rate (REP 103) with the twin's sample at the same instant."""
        t = np.asarray(t, dtype=float)
        measured = np.asarray(measured, dtype=float)
        if t.shape[0]:
            self._advance_to(float(t[-1]) + TOLERANCE)
        batch = self.channel.flush()
        if len(batch):
            self._pending_t.append(batch.stamp)
            self._pending_p.append(batch.roll_rate)
            self._pending_a.append(batch.angle)
            self._pending_c.append(np.asarray(batch.adc_code, dtype=np.int64))
        if self._pending_t:
            tp, pp = np.concatenate(self._pending_t), np.concatenate(self._pending_p)
            ap, cp = np.concatenate(self._pending_a), np.concatenate(self._pending_c)
        else:
            tp = pp = ap = np.zeros(0)
            cp = np.zeros(0, dtype=np.int64)
        half = 0.5 * self.period
        if tp.shape[0] and t.shape[0]:
            j = np.clip(np.searchsorted(tp, t), 1, tp.shape[0]) if tp.shape[0] > 1 else None
            if j is None:
                nearest = np.zeros(t.shape[0], dtype=np.intp)
            else:
                left = j - 1
                right = np.minimum(j, tp.shape[0] - 1)
                nearest = np.where(np.abs(tp[left] - t) <= np.abs(tp[right] - t), left, right)
            ok = np.abs(tp[nearest] - t) <= half
            idx = np.nonzero(ok)[0]
            pred = pp[nearest[idx]]
            ang, code = ap[nearest[idx]], cp[nearest[idx]]
            used = int(nearest[idx].max()) + 1 if idx.shape[0] else 0
        else:
            idx = np.zeros(0, dtype=np.intp)
            pred = ang = np.zeros(0)
            code = np.zeros(0, dtype=np.int64)
            used = 0
        # Keep the twin's samples after the last measured instant for the next batch.
        keep = tp > (float(t[-1]) + half if t.shape[0] else -math.inf)
        keep[:used] = False
        any_kept = bool(np.any(keep))
        self._pending_t = [tp[keep]] if any_kept else []
        self._pending_p = [pp[keep]] if any_kept else []
        self._pending_a = [ap[keep]] if any_kept else []
        self._pending_c = [cp[keep]] if any_kept else []
        return Predicted(
            t[idx],
            measured[idx],
            pred,
            ang,
            code,
            idx,
            self.rig.regime,
            float(self.rig.state().airspeed),
        )
