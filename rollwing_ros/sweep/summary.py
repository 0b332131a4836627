"""Start, stop, friction-band and reversal speeds from the steady points of a sweep.

Definitions (per branch, points in the order taken):
  * start speed (rising): the first speed at which the wing rolls after being stuck at low speed;
  * stop speed (falling): the first speed at which the wing is stuck after rolling, at the low end;
  * friction band: the stuck points between rolling points (friction holds the wing still around
    reversal), as [lowest, highest] speed. The signs on either side are not compared: the R30A is
    one sine-like channel, which cannot tell on which side of its peak a wing at rest within a
    degree or two of it lies (rollwing_ros.rig.rate_tracker), so the roll rate measured after such
    a stop may have the wrong sign;
  * reversal speed: with a friction band, the middle of the band; otherwise where the roll rate
    changes sign, by linear interpolation between the two rolling points of opposite sign (with
    no stop between them the sign is not in doubt).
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
    # Reversal: the first two consecutive rolling points with stuck points between them (the
    # band), or else of opposite sign with nothing between them.
    band = (NAN, NAN)
    reversal = NAN
    for i, j in itertools.pairwise(rolling_idx):
        a, b = pts[i], pts[j]
        if j > i + 1:
            band = (
                min(p.airspeed for p in pts[i + 1 : j]),
                max(p.airspeed for p in pts[i + 1 : j]),
            )
            reversal = 0.5 * (band[0] + band[1])
            break
        if a.roll_rate * b.roll_rate < 0.0:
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
