"""Dry friction of the spindle with stiction: exact stick/slip for implicit rolling dynamics."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class DryFriction:
    """Coulomb friction with a breakaway moment above the sliding moment (N m)."""

    breakaway: float
    sliding: float

    def __post_init__(self) -> None:
        if not (0.0 <= self.sliding <= self.breakaway < float("inf")):
            raise ValueError(
                f"friction needs 0 <= sliding <= breakaway (got {self.sliding}, {self.breakaway})"
            )


def roll_step(
    p: float, stuck: bool, m0: float, m1: float, inertia: float, dt: float, friction: DryFriction
) -> tuple[float, bool, float]:
    """Implicit Euler step of I dp/dt = M_aero(p') - M_f with exact stick and slip.

    M_aero(p') = m0 + m1 p' is the aerodynamic moment at the end of the step (affine in the new
    roll rate; m1 < 0 is the roll damping). A stuck wing breaks away only when |m0| exceeds the
    breakaway moment; a rolling wing that would reverse within the step stops (p' = 0) instead,
    so the rate never chatters through zero. Returns (p', stuck', friction moment applied).
    """
    a = inertia / dt
    if stuck:
        if abs(m0) <= friction.breakaway:
            return 0.0, True, m0
        direction = 1.0 if m0 > 0.0 else -1.0
    else:
        direction = 1.0 if p > 0.0 else -1.0
    f = friction.sliding * direction
    denom = a - m1
    p_new = (a * p + m0 - f) / denom
    if p_new * direction <= 0.0:
        # The wing stops within the step; it stays stuck if friction can hold it there.
        return roll_step(0.0, True, m0, m1, inertia, dt, friction)
    return p_new, False, f
