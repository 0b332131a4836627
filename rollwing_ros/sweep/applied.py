"""What the rig applied during a sweep, from its own state: the labels of a sweep result.

A result is labelled with the surfaces and the spring as the rig reported them (its /wing/state)
while the points were measured, never with what the profile asked: a command the rig refused, or
a limit it clipped, would otherwise label a result with a setting it never had.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

NAN = float("nan")


@dataclass
class AppliedState:
    """The surface rotations (rad) and the spring seen while the points were measured."""

    eta_te: tuple[float, float] | None = None  # (lowest, highest)
    eta_le: tuple[float, float] | None = None
    spring_locked: set[bool] | None = None
    samples: int = 0

    def update(self, eta_te: float, eta_le: float, spring_locked: bool) -> None:
        """One report of the rig's state."""
        self.eta_te = _span(self.eta_te, eta_te)
        self.eta_le = _span(self.eta_le, eta_le)
        self.spring_locked = (self.spring_locked or set()) | {bool(spring_locked)}
        self.samples += 1

    def label(self, tolerance: float = 1e-9) -> tuple[float, float, bool | None]:
        """(eta_te rad, gearing ratio eta_le / eta_te, spring locked) as applied: NaN (None for
        the spring) where nothing was seen or the value varied by more than ``tolerance``."""
        te = _steady(self.eta_te, tolerance)
        le = _steady(self.eta_le, tolerance)
        ratio = le / te if math.isfinite(te) and math.isfinite(le) and abs(te) > tolerance else NAN
        locked = (
            next(iter(self.spring_locked))
            if self.spring_locked and len(self.spring_locked) == 1
            else None
        )
        return te, round(ratio, 9) if math.isfinite(ratio) else NAN, locked


def _span(span: tuple[float, float] | None, v: float) -> tuple[float, float]:
    return (v, v) if span is None else (min(span[0], v), max(span[1], v))


def _steady(span: tuple[float, float] | None, tolerance: float) -> float:
    if span is None or span[1] - span[0] > tolerance:
        return NAN
    return 0.5 * (span[0] + span[1])
