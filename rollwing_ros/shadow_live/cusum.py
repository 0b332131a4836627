"""The departure alarm: a two-sided CUSUM on the normalised residual of each block, and its
false-alarm rate.

Each block of R30A samples (:data:`rollwing_ros.shadow_live.blocks.BLOCK` s of sim time) gives
one normalised residual z = (median of measured minus predicted roll rate) / scale, the scale
being what the calibration the shadow starts from says a roll rate of the rig scatters by
(rollwing_ros.shadow_live.scales). Page's CUSUM (Page 1954; Montgomery, *Introduction to
Statistical Quality Control*, ch. 9) on z::

    S+ = max(0, S+ + z - k),   S- = max(0, S- - z - k),   alarm when S+ > h or S- > h

with reference value k (half the shift in z it is tuned to see quickly) and decision interval h.

**False-alarm rate.** Where z is N(0, 1) and independent from block to block (a rig exactly as
scattered as its calibration says, the least favourable case the calibration admits), the mean
number of blocks to a false alarm of one side is given by Siegmund's approximation
(Siegmund 1985, *Sequential Analysis*, Eq. 2.18; Montgomery Eq. 9.24)::

    ARL0 = (exp(2 k b) - 2 k b - 1) / (2 k^2),   b = h + 1.166

and of the two-sided scheme by 1/ARL = 1/ARL+ + 1/ARL-. :func:`false_alarm_rate` turns it into
alarms per hour of test; ``scripts/bench/bench_shadow_alarms.py`` checks it by simulating the
scheme on N(0, 1) streams and measures the rate on the nominal twin's own runs, where the
residuals scatter far less than the calibration's scale and the rate is lower still.

**Detection delay.** A departure that shifts z by delta > k is found after about
(h + 1.166) / (delta - k) blocks (Siegmund's approximation for the out-of-control ARL).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: Reference value k (in units of the scale): the scheme is tuned for shifts of 2 k = 1 scale.
REFERENCE = 0.5
#: Decision interval h: ARL0 ~ 5e5 blocks of one side under N(0, 1), see false_alarm_rate.
THRESHOLD = 12.0
#: The correction of Siegmund's approximation to the decision interval.
_SIEGMUND = 1.166


def arl_one_sided(k: float, h: float, delta: float = 0.0) -> float:
    """Mean blocks to an alarm of one side for z ~ N(delta, 1) (Siegmund's approximation)."""
    b = h + _SIEGMUND
    d = delta - k
    if abs(d) < 1e-9:
        return b * b
    return (math.exp(-2.0 * d * b) + 2.0 * d * b - 1.0) / (2.0 * d * d)


def arl_two_sided(k: float, h: float) -> float:
    """Mean blocks to a false alarm of either side for z ~ N(0, 1)."""
    one = arl_one_sided(k, h)
    return one / 2.0


def false_alarm_rate(block: float, k: float = REFERENCE, h: float = THRESHOLD) -> float:
    """Designed false alarms per hour of test for blocks of ``block`` s of sim time."""
    return 3600.0 / (block * arl_two_sided(k, h))


def detection_blocks(delta: float, k: float = REFERENCE, h: float = THRESHOLD) -> float:
    """Mean blocks to an alarm after z shifts by ``delta`` (> k) scales."""
    return arl_one_sided(k, h, abs(delta))


@dataclass
class Cusum:
    """Page's two-sided CUSUM (module docstring)."""

    k: float = REFERENCE
    h: float = THRESHOLD
    high: float = 0.0
    low: float = 0.0
    #: Blocks since both sums were last 0: the alarm's onset is that many blocks back.
    run: int = 0

    def update(self, z: float) -> bool:
        """Take one normalised residual; True while either sum is beyond the threshold."""
        if not math.isfinite(z):
            return self.alarm
        self.high = max(0.0, self.high + z - self.k)
        self.low = max(0.0, self.low - z - self.k)
        self.run = 0 if self.high == 0.0 and self.low == 0.0 else self.run + 1
        return self.alarm

    @property
    def alarm(self) -> bool:
        return self.high > self.h or self.low > self.h

    def reset(self) -> None:
        self.high = self.low = 0.0
        self.run = 0
