"""How far a run of counted steps is, and the time it has left at the pace so far.

The experiment counts the sweep's points, compare its bags. The estimate is the mean pace of the
finished steps times the steps left: points differ (a point in the friction band settles later
than one on a steady branch), so it is an estimate, shown as one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass
class Progress:
    """``total`` steps; ``update(done, now)`` with the steps finished and a monotonic time."""

    total: int
    started: float | None = None
    done: int = 0
    _now: float = field(default=0.0, repr=False)

    def update(self, done: int, now: float) -> None:
        if self.started is None:
            self.started = now
        self.done = max(0, min(done, self.total))
        self._now = now

    def time_left(self) -> float | None:
        """Seconds left at the mean pace so far; None before the first step is done."""
        if self.started is None or self.done == 0:
            return None
        pace = (self._now - self.started) / self.done
        return pace * (self.total - self.done)

    def text(self) -> str:
        """``"57/115, about 1 min 05 s left"`` (or ``"0/115"`` before there is a pace)."""
        left = self.time_left()
        head = f"{self.done}/{self.total}"
        return head if left is None else f"{head}, about {duration_text(left)} left"


def duration_text(seconds: float) -> str:
    """``"8 s"``, ``"1 min 05 s"``, ``"2 h 03 min"``; ``"?"`` for what is not a finite time."""
    if not math.isfinite(seconds) or seconds < 0:
        return "?"
    s = round(seconds)
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {s % 3600 // 60:02d} min"
