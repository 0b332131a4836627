"""The live shadow without ROS: measured streams in, residual blocks and a verdict out.

:class:`ShadowCore` takes the rig's measurements as they come (stamps in s; the node converts
messages to arrays, a benchmark reads a bag): /tunnel/state drives the twin's tunnel, /wing/state
its surfaces (rollwing_ros.shadow_live.twin), and each batch of R30A samples is predicted by the
twin and, beside it, by the same twin with the spring locked (for the cause). The paired samples
are cut into blocks of :data:`BLOCK` s of sim time; each block gives

* the median residual (measured minus predicted roll rate, REP 103; the median so that a single
  sample where one rate tracker coasts through a flat zone of the RVDT's characteristic and the
  other does not leaves the block alone) and its normalised value z (rollwing_ros.shadow_live.
  scales), fed to the CUSUM (rollwing_ros.shadow_live.cusum);
* the sensor checks (rollwing_ros.shadow_live.sensor);
* the evidence the cause is told from (rollwing_ros.shadow_live.causes).

**Sign.** After the twin comes to rest within the R30A's ambiguous band about a peak of its
characteristic (rollwing_ros.calibration.direction), the sign of the measured track is not
known: until the next stop outside the band the measured rates are compared with the sign that
agrees with the twin (chosen on the first rolling block, then kept).

**Spring.** A spring state measured while the tunnel is at rest (below :data:`AT_REST` m/s) is
the test's configuration and followed; a change while the tunnel runs is not (unless
``follow_spring``): a spring that locks mid-run is a departure.

**Verdict** (latched: once raised it stays until :meth:`reset`): OK; WARN when the CUSUM has
alarmed and the pattern does not tell the cause yet (``pending``); ERROR with the cause when it
does, or at once for a sensor finding.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rollwing_ros.aeroelastic.config import RigConfig
from rollwing_ros.calibration import direction
from rollwing_ros.rig.twin_config import TwinConfig
from rollwing_ros.shadow_live.causes import Evidence, classify
from rollwing_ros.shadow_live.cusum import Cusum, false_alarm_rate
from rollwing_ros.shadow_live.scales import Scales, diff_noise_at
from rollwing_ros.shadow_live.sensor import JUMP_AGREE, SensorChecks
from rollwing_ros.shadow_live.twin import LiveTwin

FloatArray = NDArray[np.floating[Any]]

#: Sim time of a residual block, s.
BLOCK = 0.25
#: Below this measured airspeed (m/s) the spring's measured state is the test's configuration.
AT_REST = 1.0
#: A block mean roll rate beyond this (rad/s) is rolling (the sweep's stuck threshold).
STUCK_THRESHOLD = 0.05
#: A block is steady when its mean measured and predicted rates moved by less than this many
#: scales since the block before (a start, a stop or a speed step in between is not).
STEADY = 1.0
#: Past this many blocks of evidence the cause is judged again every CLASSIFY_EVERY blocks only.
CLASSIFY_EVERY_FROM = 40
CLASSIFY_EVERY = 8
#: Evidence kept since the onset, blocks (the oldest are dropped).
EVIDENCE_MAX = 4000

OK, WARN, ERROR = 0, 1, 2
LEVEL_NAMES = ("OK", "WARN", "ERROR")


@dataclass
class Verdict:
    level: int = OK
    cause: str = ""
    message: str = "the rig follows the twin"
    alarm_time: float = 0.0
    stamp: float = 0.0

    def key(self) -> tuple[int, str]:
        return self.level, self.cause


@dataclass(frozen=True)
class BlockResult:
    """One residual block (the fields of rollwing_msgs/ShadowState)."""

    stamp: float  # s, the block's last measured sample (the rig's stamp)
    time: float  # s, twin time
    samples: int
    airspeed: float
    measured: float
    predicted: float
    residual: float
    z: float
    scale: float
    cusum_high: float
    cusum_low: float
    threshold: float
    regime: int
    #: The verdict as this block left it.
    verdict: Verdict


@dataclass
class _Open:
    index: int
    t: list[FloatArray] = field(default_factory=list)
    m: list[FloatArray] = field(default_factory=list)
    p: list[FloatArray] = field(default_factory=list)
    r: list[FloatArray] = field(default_factory=list)
    da: list[FloatArray] = field(default_factory=list)
    code: list[NDArray[np.int64]] = field(default_factory=list)
    tcode: list[NDArray[np.int64]] = field(default_factory=list)


class ShadowCore:
    """The shadow (module docstring). ``origin``: the rig's stamp (s) of twin time 0."""

    def __init__(
        self,
        cfg: RigConfig,
        twin: TwinConfig,
        origin: float,
        scales: Scales,
        rigid_check: bool = True,
        follow_spring: bool = False,
    ):
        self.origin = float(origin)
        self.scales = scales
        self.twin = LiveTwin(cfg, twin, follow_spring=True)
        self.follow_spring = follow_spring
        self.rigid: LiveTwin | None = None
        if rigid_check and not cfg.spring_locked:
            self.rigid = LiveTwin(cfg, twin)
            self.rigid.rig.set_spring_locked(True)
        self.cusum = Cusum()
        rate = twin.r30a.sample_rate
        self.r30a_model = twin.r30a
        self.sensor = SensorChecks(scales.same_code, scales.diff_noise, rate)
        self.half = direction.unknown_half_width(twin.r30a)
        self.false_alarm_rate = false_alarm_rate(BLOCK, self.cusum.k, self.cusum.h)
        self.verdict = Verdict()
        self.evidence: list[Evidence] = []
        self.blocks = 0
        self.samples = 0
        self.unpaired = 0
        self.rejected = 0
        self.airspeed = 0.0
        self.max_cusum = 0.0
        self._open: _Open | None = None
        self._sign_free = False
        self._sign: float | None = None
        self._spring: bool | None = None
        self._last: tuple[float, float] | None = None

    # ------------------------------------------------------------------ inputs
    def _times(self, stamps: FloatArray) -> FloatArray:
        return np.asarray(stamps, dtype=float) - self.origin

    def tunnel(self, stamps: FloatArray, setpoint: FloatArray, airspeed: FloatArray) -> None:
        """Measured /tunnel/state samples (stamps s, m/s)."""
        t = self._times(stamps)
        for i in range(t.shape[0]):
            sp, u = float(setpoint[i]), float(airspeed[i])
            if not (math.isfinite(sp) and math.isfinite(u)):
                self.rejected += 1
                continue
            self.twin.tunnel(float(t[i]), sp, u)
            if self.rigid is not None:
                self.rigid.tunnel(float(t[i]), sp, u)
            self.airspeed = u

    def wing(
        self,
        stamps: FloatArray,
        eta_te: FloatArray,
        eta_le: FloatArray,
        spring_locked: NDArray[Any] | None = None,
    ) -> None:
        """Measured surface rotations (rad) and, if given, the spring's measured state."""
        t = self._times(stamps)
        for i in range(t.shape[0]):
            a, b = float(eta_te[i]), float(eta_le[i])
            if not (math.isfinite(a) and math.isfinite(b)):
                self.rejected += 1
                continue
            self.twin.surfaces(float(t[i]), a, b)
            if self.rigid is not None:
                self.rigid.surfaces(float(t[i]), a, b)
            if spring_locked is not None:
                locked = bool(spring_locked[i])
                if locked != self._spring and (self.follow_spring or self.airspeed < AT_REST):
                    self.twin.spring(float(t[i]), locked)
                    self._spring = locked

    # ------------------------------------------------------------------ R30A
    def r30a(
        self,
        stamps: FloatArray,
        roll_rate: FloatArray,
        angle: FloatArray,
        adc_code: NDArray[Any],
    ) -> list[BlockResult]:
        """Measured R30A samples (stamps s ascending, rad/s and rad REP 103, codes); the blocks
        they closed."""
        t = self._times(stamps)
        rate = np.asarray(roll_rate, dtype=float)
        good = np.isfinite(t) & np.isfinite(rate) & np.isfinite(np.asarray(angle, dtype=float))
        if not np.all(good):
            self.rejected += int(np.sum(~good))
        t, rate = t[good], rate[good]
        ang = np.asarray(angle, dtype=float)[good]
        code = np.asarray(adc_code, dtype=np.int64)[good]
        if t.shape[0] == 0:
            return []
        back = t < self.twin.time - 0.5 * self.twin.period
        if np.any(back):  # behind the twin: already past (a repeated or reordered sample)
            self.rejected += int(np.sum(back))
            t, rate, ang, code = t[~back], rate[~back], ang[~back], code[~back]
            if t.shape[0] == 0:
                return []
        pr = self.twin.predict(t, rate)
        self.samples += t.shape[0]
        self.unpaired += t.shape[0] - pr.index.shape[0]
        rigid = self.rigid.predict(t, rate).predicted if self.rigid is not None else None
        if rigid is not None and rigid.shape[0] != pr.index.shape[0]:
            rigid = None
        out: list[BlockResult] = []
        idx = np.floor(pr.time / BLOCK).astype(np.int64)
        da = np.angle(np.exp(1j * (ang[pr.index] - pr.angle)))
        bounds = np.nonzero(np.diff(idx))[0] + 1
        for lo, hi in zip(np.r_[0, bounds], np.r_[bounds, idx.shape[0]], strict=True):
            if lo == hi:
                continue
            k = int(idx[lo])
            if self._open is not None and self._open.index != k:
                out.append(self._close())
            if self._open is None:
                self._open = _Open(k)
            o = self._open
            o.t.append(pr.time[lo:hi])
            o.m.append(pr.measured[lo:hi])
            o.p.append(pr.predicted[lo:hi])
            o.r.append(rigid[lo:hi] if rigid is not None else np.full(hi - lo, np.nan))
            o.da.append(da[lo:hi])
            o.code.append(code[pr.index[lo:hi]])
            o.tcode.append(pr.code[lo:hi])
            # a block whose last sample is in is closed now, not when the next one comes
            if pr.time[hi - 1] >= (k + 1) * BLOCK - 0.5 * self.twin.period:
                out.append(self._close())
        return out

    def flush(self) -> list[BlockResult]:
        """Close the open block (the end of a stream)."""
        return [self._close()] if self._open is not None else []

    # ------------------------------------------------------------------ blocks
    def _close(self) -> BlockResult:
        o = self._open
        assert o is not None
        self._open = None
        t, m, p = np.concatenate(o.t), np.concatenate(o.m), np.concatenate(o.p)
        rig_state = self.twin.rig.state()
        twin_rolling = bool(abs(float(np.median(p))) > STUCK_THRESHOLD)
        if not twin_rolling:
            if direction.peak_distance(rig_state.roll_angle) < self.half:
                if not self._sign_free:
                    self.sensor.forget_offset()
                self._sign_free, self._sign = True, None
            else:
                self._sign_free, self._sign = False, None
        sign = 1.0
        if self._sign_free and twin_rolling:
            if self._sign is None:
                self._sign = -1.0 if float(m @ p) < 0.0 else 1.0
            sign = self._sign
        m = sign * m
        res = m - p
        resid = float(np.median(res))
        pbar = float(np.mean(p))
        scale = self.scales.scale(pbar)
        z = resid / scale
        self.cusum.update(z)
        self.max_cusum = max(self.max_cusum, self.cusum.high, self.cusum.low)
        stamp = float(t[-1]) + self.origin
        mbar = float(np.mean(m))
        rig_rolling = bool(abs(float(np.median(m))) > STUCK_THRESHOLD)
        # sensor checks
        self.sensor.stuck(np.concatenate(o.code), np.concatenate(o.tcode), float(t[-1]))
        if not self._sign_free:
            agrees = abs(z) < JUMP_AGREE
            drift = resid * (float(t[-1]) - float(t[0]) + self.twin.period)
            self.sensor.jump(float(np.median(np.concatenate(o.da))), agrees, float(t[-1]), drift)
        diff = float(np.std(np.diff(res))) if res.shape[0] > 2 else math.nan
        at_rest = not twin_rolling and not rig_rolling and self.twin.rig.regime == 0
        expected = diff_noise_at(self.r30a_model, rig_state.roll_angle) if at_rest else 0.0
        self.sensor.noise(diff, expected, at_rest, float(t[-1]))
        # evidence since the onset
        r = np.concatenate(o.r)
        rigid = float(np.mean(r)) if np.all(np.isfinite(r)) else None
        if self.cusum.run == 0 and self.verdict.level == OK:
            self.evidence.clear()
        else:
            steady = (
                self._last is not None
                and abs(mbar - self._last[0]) < STEADY * scale
                and abs(pbar - self._last[1]) < STEADY * scale
            )
            self.evidence.append(
                Evidence(mbar, pbar, rigid, scale, twin_rolling, rig_rolling, steady)
            )
            if len(self.evidence) > EVIDENCE_MAX:
                del self.evidence[0]
        self._last = (mbar, pbar)
        self._judge(stamp, float(t[-1]))
        self.blocks += 1
        return BlockResult(
            stamp,
            float(t[-1]),
            int(t.shape[0]),
            self.airspeed,
            mbar,
            pbar,
            resid,
            z,
            scale,
            self.cusum.high,
            self.cusum.low,
            self.cusum.h,
            self.twin.rig.regime,
            replace(self.verdict),
        )

    def _judge(self, stamp: float, now: float) -> None:
        v = self.verdict
        if self.sensor.found:
            f = self.sensor.found[0]
            if v.level == OK:
                v.alarm_time = now
            if v.key() != (ERROR, f.cause):
                v.stamp = stamp  # (the instant of the decision, kept while it stands)
            v.level, v.cause, v.message = ERROR, f.cause, f.message
            return
        if v.level == OK and not self.cusum.alarm:
            return
        if v.level == OK:
            v.alarm_time, v.stamp = now, stamp
        n = len(self.evidence)
        if v.level != OK and n > CLASSIFY_EVERY_FROM and self.blocks % CLASSIFY_EVERY:
            return  # (a long departure is judged again every CLASSIFY_EVERY blocks)
        c = classify(self.evidence)
        side = "above" if self.cusum.high > self.cusum.low else "below"
        head = (
            f"the rig's roll rate departs {side} the twin's from t = {v.alarm_time:.2f} s "
            f"(CUSUM {max(self.cusum.high, self.cusum.low):.1f} > {self.cusum.h:g})"
        )
        if c.cause is None:
            level, cause = WARN, "pending"
        else:
            level, cause = ERROR, c.cause
        if (level, cause) != v.key() or v.level == OK:
            v.stamp = stamp
        v.level, v.cause, v.message = level, cause, f"{head}: {c.message}"

    def reset(self) -> None:
        """Clear the verdict and the CUSUM (the twin keeps running)."""
        self.verdict = Verdict()
        self.cusum.reset()
        self.evidence.clear()
        self.sensor = SensorChecks(
            self.scales.same_code, self.scales.diff_noise, self.twin.rig.twin.r30a.sample_rate
        )
