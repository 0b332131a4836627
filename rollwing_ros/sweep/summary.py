"""Start, stop, friction-band and reversal speeds from the steady points of a sweep.

Definitions (per branch, points in the order taken):
  * start speed (rising): the first speed at which the wing rolls after being stuck at low speed;
  * stop speed (falling): the first speed at which the wing is stuck after rolling, at the low end;
  * friction band: the stuck points between rolling points of opposite sign (friction holds the
    wing still around reversal), as [lowest, highest] speed;
  * reversal speed: where the roll rate changes sign; with a friction band, the middle of the band,
    otherwise the linear interpolation between the two points of opposite sign.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

RISING, FALLING = 0, 1


@dataclass(frozen=True)
class SteadyPoint:
    """One steady point: airspeed (m/s), mean and std of the roll rate (rad/s), branch, stuck."""

    airspeed: float
    roll_rate: float
    roll_rate_std: float
    branch: int
    stuck: bool
    stamp: float = 0.0
    steady: bool = True


@dataclass(frozen=True)
class BranchSpeeds:
    """The speeds of one branch (NaN where the branch does not show them)."""

    start_or_stop: float
    band: tuple[float, float]
    reversal: float


@dataclass(frozen=True)
class SweepSummary:
    """Both branches."""

    start_speed: float
    stop_speed: float
    band_rising: tuple[float, float]
    band_falling: tuple[float, float]
    reversal_rising: float
    reversal_falling: float
    points: list[SteadyPoint] = field(default_factory=list)


NAN = float("nan")


def _branch(points: list[SteadyPoint], rising: bool) -> BranchSpeeds:
    pts = (
        sorted(points, key=lambda p: p.airspeed)
        if rising
        else sorted(points, key=lambda p: -p.airspeed)
    )
    # Start (rising) or stop (falling): the low-speed edge of the rolling range.
    transition = NAN
    rolling_idx = [i for i, p in enumerate(pts) if not p.stuck]
    if rolling_idx:
        if rising and rolling_idx[0] > 0:
            transition = pts[rolling_idx[0]].airspeed
        elif not rising and rolling_idx[-1] + 1 < len(pts):
            transition = pts[rolling_idx[-1] + 1].airspeed
    # Reversal: rolling points of opposite sign with stuck points (or nothing) between them.
    rolling = [p for p in pts if not p.stuck]
    band = (NAN, NAN)
    reversal = NAN
    for a, b in itertools.pairwise(rolling):
        if a.roll_rate * b.roll_rate < 0.0:
            between = [
                p.airspeed
                for p in pts
                if p.stuck
                and min(a.airspeed, b.airspeed) < p.airspeed < max(a.airspeed, b.airspeed)
            ]
            if between:
                band = (min(between), max(between))
                reversal = 0.5 * (band[0] + band[1])
            else:
                reversal = a.airspeed + (b.airspeed - a.airspeed) * a.roll_rate / (
                    a.roll_rate - b.roll_rate
                )
            break
    return BranchSpeeds(transition, band, reversal)


def summarise(points: list[SteadyPoint]) -> SweepSummary:
    """The sweep's speeds from its steady points."""
    up = _branch([p for p in points if p.branch == RISING], rising=True)
    down = _branch([p for p in points if p.branch == FALLING], rising=False)
    return SweepSummary(
        up.start_or_stop,
        down.start_or_stop,
        up.band,
        down.band,
        up.reversal,
        down.reversal,
        list(points),
    )
