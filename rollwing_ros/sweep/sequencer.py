"""The sweep's state machine, without ROS: ramp the tunnel through a profile's points and judge
from the roll-rate samples when each point is steady.

Its clock is the samples' stamps, so it runs unchanged in real time and in sim time. It is driven
by two inputs, :meth:`SweepSequencer.tunnel_state` (the measured airspeed) and :meth:`SweepSequencer.sample` (one roll-rate sample), and answers with actions
for its adapter to carry out, in order: claim the tunnel (and the surfaces), set the airspeed,
set the surfaces, lock or free the spring, report a status, finish with the result and release
the claim. The tunnel's watchdog (rollwing_ros.rig.safety) lets a command hold only for a lease,
so the sequencer sends the current setpoint again every KEEPALIVE s of stamp time while a point
runs. The sweep node (rollwing_ros.ros.nodes.sweep_node) is its adapter over ROS 2.
"""

from __future__ import annotations

import bisect
import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from rollwing_ros.sweep.profile import RampProfile
from rollwing_ros.sweep.summary import SteadyPoint, SweepSummary, summarise


def is_steady(times: list[float], rates: list[float], tolerance: float, horizon: float) -> bool:
    """Steady when the scatter (std) is within ``tolerance`` and so is the change the current
    trend would still make over ``horizon`` seconds (least-squares slope times horizon): an
    exponential approach with a time constant up to about ``horizon`` is then within tolerance
    of its end value. Low airspeeds, where roll damping is weak, take longer to pass.

    The slope is the least-squares line's, in closed form (the covariance of time and rate over
    the variance of time: what numpy.polyfit(t, r, 1) gives, at a twentieth of its cost; the
    sweep judges a window ten times a second of stamp time)."""
    n = len(rates)
    if n < 4:
        return False
    t = np.asarray(times, float)
    r = np.asarray(rates, float)
    if t[-1] - t[0] <= 0.0:
        return False
    tc = t - t.mean()
    rc = r - r.mean()
    slope = float(tc @ rc) / float(tc @ tc)
    return math.sqrt(float(rc @ rc) / n) <= tolerance and abs(slope) * horizon <= tolerance


@dataclass(frozen=True)
class SetAirspeed:
    """Command the tunnel to this airspeed setpoint (m/s)."""

    airspeed: float


@dataclass(frozen=True)
class SetSurfaces:
    """Command the control surfaces (rad)."""

    eta_te: float
    eta_le: float


@dataclass(frozen=True)
class LockSpring:
    """Lock (rigid) or free (flexible) the torsion spring."""

    locked: bool


@dataclass(frozen=True)
class Claim:
    """Claim (or release) the tunnel and, if ``surfaces``, the surfaces for this controller."""

    surfaces: bool
    release: bool = False


@dataclass(frozen=True)
class Status:
    """Where the sweep is, at stamp ``time``."""

    time: float
    phase: str
    point_index: int
    point_count: int
    branch: int
    airspeed_setpoint: float
    airspeed: float
    roll_rate: float
    steady: bool


@dataclass(frozen=True)
class Finished:
    """The sweep is done: its points and the speeds they show."""

    time: float
    summary: SweepSummary
    points: tuple[SteadyPoint, ...]


Action = Claim | SetAirspeed | SetSurfaces | LockSpring | Status | Finished

#: The current setpoint (and surfaces) are sent again this often (stamp time, s): it renews the
#: command's lease at the tunnel, and repairs a setpoint lost or not taken (a rig restarted).
KEEPALIVE = 0.5
#: Steadiness is judged at most this often (stamp time, s), not at every sample.
CHECK_PERIOD = 0.1


class SweepSequencer:
    """Runs one ramp profile: rising then falling through its points, one steady point each."""

    def __init__(self, profile: RampProfile):
        self.profile = profile
        self.points = profile.points()
        self.phase = "waiting for the rig"
        self.index = -1
        self.airspeed = math.nan
        self.t_arrived = math.nan
        self.t_sent = math.nan
        self.t_check = -math.inf
        self.window: deque[tuple[float, float]] = deque()
        self.results: list[SteadyPoint] = []
        self.last_rate = math.nan
        self.done = False

    @property
    def started(self) -> bool:
        """The sweep has begun (the rig listened)."""
        return self.index >= 0

    # -------------------------------------------------------------- inputs
    def tunnel_state(self, airspeed: float) -> None:
        """The tunnel's measured airspeed."""
        self.airspeed = airspeed

    def sample(self, t: float, roll_rate: float, rig_listening: bool) -> list[Action]:
        """One roll-rate sample at stamp ``t``; ``rig_listening``: the rig takes commands now
        (commands are volatile, so the sweep starts only then)."""
        if self.index < 0:
            if not rig_listening:
                return []
            return [*self._start(), *self._next_point(t)]
        if self.done:
            return []
        branch, target = self.points[self.index]
        rule = self.profile.settle
        out: list[Action] = []
        if t >= self.t_sent + KEEPALIVE:
            out.append(SetAirspeed(target))
            if self.profile.command_surfaces:
                out.append(SetSurfaces(self.profile.eta_te, self.profile.eta_le))
            self.t_sent = t
        if math.isnan(self.t_arrived):
            if abs(self.airspeed - target) <= rule.speed_tolerance:
                self.t_arrived = t
                self.phase = "dwell"
            return out
        if t < self.t_arrived + rule.dwell:
            return out
        self.phase = "measuring"
        self.window.append((t, roll_rate))
        while self.window and self.window[0][0] < t - rule.window:
            self.window.popleft()
        if t - self.window[0][0] < 0.95 * rule.window or t < self.t_check + CHECK_PERIOD:
            return out
        self.t_check = t
        rates = [r for _, r in self.window]
        steady = is_steady([s for s, _ in self.window], rates, rule.tolerance, rule.horizon)
        self.last_rate = sum(rates) / len(rates)
        if not (steady or t > self.t_arrived + rule.max_wait):
            return out
        mean = self.last_rate
        std = math.sqrt(sum((r - mean) ** 2 for r in rates) / len(rates))
        self.results.append(
            SteadyPoint(
                self.airspeed,
                mean,
                std,
                branch,
                abs(mean) < self.profile.stuck_threshold,
                t,
                steady,
            )
        )
        return [*out, self.status(t, steady), *self._next_point(t)]

    def sample_many(self, samples: list[tuple[float, float]], rig_listening: bool) -> list[Action]:
        """:meth:`sample` for each (stamp, roll rate) of ``samples`` in stamp order, with the
        same actions: samples before the next thing that can happen (a keep-alive, the end of the
        dwell, a steadiness check) only join the window, which is trimmed when it is next read,
        so that a batch of a few hundred samples costs a few calls of :meth:`sample`."""
        out: list[Action] = []
        times = [t for t, _ in samples]
        i, n = 0, len(samples)
        while i < n:
            due = self._next_due()
            if due is not None:
                j = bisect.bisect_left(times, due, lo=i)
                if self.phase == "measuring":
                    self.window.extend(samples[i:j])
                i = j
                if i >= n:
                    break
            out += self.sample(samples[i][0], samples[i][1], rig_listening)
            i += 1
        return out

    def _next_due(self) -> float | None:
        """The stamp before which a sample can change nothing but the window (None: any can)."""
        if self.index < 0 or self.done:
            return None
        rule = self.profile.settle
        keepalive = self.t_sent + KEEPALIVE
        if math.isnan(self.t_arrived):
            # arrival is judged on the tunnel's airspeed, which does not change within a batch
            _, target = self.points[self.index]
            far = not abs(self.airspeed - target) <= rule.speed_tolerance
            return keepalive if far else None
        if self.phase != "measuring":
            return min(keepalive, self.t_arrived + rule.dwell)
        check = self.t_check + CHECK_PERIOD
        if self.window:  # (a check needs 0.95 of a window after its oldest sample)
            check = max(check, self.window[0][0] + 0.95 * rule.window)
        return min(keepalive, check)

    # -------------------------------------------------------------- sequence
    def _start(self) -> list[Action]:
        p = self.profile
        out: list[Action] = [Claim(surfaces=p.command_surfaces)]
        if p.command_surfaces:
            out.append(SetSurfaces(p.eta_te, p.eta_le))
        out.append(LockSpring(p.spring_locked))
        return out

    def _next_point(self, t: float) -> list[Action]:
        self.index += 1
        self.window.clear()
        self.t_arrived = math.nan
        if self.index >= len(self.points):
            return self._finish(t)
        branch, target = self.points[self.index]
        self.t_sent = t
        self.phase = "rising" if branch == 0 else "falling"
        return [SetAirspeed(target), self.status(t, False)]

    def _finish(self, t: float) -> list[Action]:
        self.done = True
        self.phase = "done"
        neutral: list[Action] = [SetSurfaces(0.0, 0.0)] if self.profile.command_surfaces else []
        return [
            SetAirspeed(0.0),
            *neutral,
            Claim(surfaces=self.profile.command_surfaces, release=True),
            Finished(t, summarise(self.results), tuple(self.results)),
            self.status(t, True),
        ]

    def status(self, t: float, steady: bool) -> Status:
        """A snapshot of where the sweep is."""
        inside = 0 <= self.index < len(self.points)
        branch, setpoint = self.points[self.index] if inside else (0, 0.0)
        return Status(
            time=t,
            phase=self.phase,
            point_index=max(self.index, 0),
            point_count=len(self.points),
            branch=branch,
            airspeed_setpoint=setpoint,
            airspeed=self.airspeed if math.isfinite(self.airspeed) else 0.0,
            roll_rate=self.last_rate if math.isfinite(self.last_rate) else 0.0,
            steady=steady,
        )
