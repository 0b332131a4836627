"""Scheduled faults of the rig: departures from the twin on purpose, for rehearsing a test and for
testing a shadow that must see them (rollwing_ros.shadow_live).

A :class:`FaultSchedule` (the ``twin: faults:`` section of a rig file, the sim node's ``faults.*``
parameters) gives each fault a time, s of sim time since the rig's reset (``Rig.time``: the
node's stamps are ``origin + Rig.time``); **0 (or a negative time) means off**, and every fault
is off by default:

* ``spring_lock_at``: the torsion spring locks (``Rig.set_spring_locked(True)``), uncommanded:
  a lock that slipped in;
* ``r30a_stuck_at``: the R30A's ADC code and its output voltage freeze at the last sample's
  before the fault (the first sample's if there was none): the conditioner after it reads a
  constant output (its excitation reference stays live, so the reading varies only by the
  filtered reference's noise, about 1e-5 of it), its rate tracker's angle stops and the roll
  rate it reports decays to 0;
* ``r30a_jump_at`` with ``r30a_jump_angle`` (rad, default 0.05): from then the sensor reads the
  true angle plus this offset (a coupling that slipped: a step in the reading, which the
  tracker follows with a spike of rate);
* ``r30a_noise_at`` with ``r30a_noise_factor`` (default 4): from then both noise levels of the
  channel (the output's and the excitation's) are this factor times the configured ones.

**When a fault takes effect.** Between chunks: at the first chunk boundary ``t`` (a step boundary
of the rig) with ``t >= at - TOLERANCE``, applied by :meth:`FaultInjector.apply_due` after each
advance, once per fault after each reset. A caller that ends its chunks at the next fault's time
(:meth:`FaultInjector.clip`, as the sim node and the lock-step replay do) applies it at the first
aerodynamic step boundary at or after its time (within one step: at most one R30A sample
period); an R30A sample taken at an instant before that boundary is read without it, one after
with it. A caller that does not clip applies it at the end of the chunk it falls in.

The rig itself never applies a schedule: only a caller that asks (the sim node, the lock-step
replay) does, so a twin built from a faulted bag's description (a live shadow) stays healthy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from rollwing_ros.rig.rig import Rig

#: A fault is due at the first chunk boundary at or after its time less this (s), as a command
#: is in rollwing_ros.shadow_replay.run (below the shortest aerodynamic step).
TOLERANCE = 1e-6

SPRING_LOCK = "spring_lock"
R30A_STUCK = "r30a_stuck"
R30A_JUMP = "r30a_jump"
R30A_NOISE = "r30a_noise"
#: The faults, in the order they are applied when due at one boundary.
FAULTS = (SPRING_LOCK, R30A_STUCK, R30A_JUMP, R30A_NOISE)
#: The faults of the R30A channel (a caller that batches the digitising flushes before these).
R30A_FAULTS = (R30A_STUCK, R30A_JUMP, R30A_NOISE)

#: Bounds of the node parameters (rollwing_ros.ros.nodes.rig_params): a fault's time, s; the
#: jump, rad (half a turn either way); the noise factor.
MAX_TIME = 1.0e6
MAX_JUMP_ANGLE = math.pi
MIN_NOISE_FACTOR = 1.0e-3
MAX_NOISE_FACTOR = 1.0e3

#: What each fault does, for a log line.
WHAT = {
    SPRING_LOCK: "the torsion spring locks (uncommanded)",
    R30A_STUCK: "the R30A's ADC code sticks",
    R30A_JUMP: "the R30A's reading jumps",
    R30A_NOISE: "the R30A's noise changes",
}


def _real(name: str, v: object) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise ValueError(f"faults.{name} must be a finite number (got {v!r})")
    return float(v)


@dataclass(frozen=True)
class FaultSchedule:
    """When each fault of the rig takes effect, s of sim time since the rig's reset (0 or a
    negative time: never; all off by default), and the size of the jump and the noise change
    (module docstring)."""

    spring_lock_at: float = 0.0
    r30a_stuck_at: float = 0.0
    r30a_jump_at: float = 0.0
    r30a_jump_angle: float = 0.05
    r30a_noise_at: float = 0.0
    r30a_noise_factor: float = 4.0

    def __post_init__(self) -> None:
        """Every value a finite number; |r30a_jump_angle| <= pi rad; 0 < r30a_noise_factor <=
        1000. ValueError names the field (``faults.<field>``)."""
        for f in fields(self):
            object.__setattr__(self, f.name, _real(f.name, getattr(self, f.name)))
        if abs(self.r30a_jump_angle) > MAX_JUMP_ANGLE:
            raise ValueError(
                f"faults.r30a_jump_angle must lie within +-pi rad (got {self.r30a_jump_angle})"
            )
        if not 0.0 < self.r30a_noise_factor <= MAX_NOISE_FACTOR:
            raise ValueError(
                f"faults.r30a_noise_factor must be > 0 and <= {MAX_NOISE_FACTOR:g} "
                f"(got {self.r30a_noise_factor})"
            )

    def times(self) -> dict[str, float]:
        """The faults that are on, by name (:data:`FAULTS`), with their times (s)."""
        out = {name: float(getattr(self, f"{name}_at")) for name in FAULTS}
        return {name: t for name, t in out.items() if t > 0.0}

    @property
    def active(self) -> bool:
        """Whether any fault is on."""
        return bool(self.times())

    def due(self, t_before: float, t_after: float) -> tuple[str, ...]:
        """The faults that take effect at the end of a chunk from ``t_before`` to ``t_after`` (s
        since the reset): those with ``t_before < at - TOLERANCE <= t_after``, in the order
        they are applied. (A fault within TOLERANCE of the reset is due after the first chunk;
        :meth:`FaultInjector.apply_due` applies it then.)"""
        return tuple(
            name for name, at in self.times().items() if t_before < at - TOLERANCE <= t_after
        )

    def parameters(self) -> dict[str, float]:
        """The schedule as the sim node's parameters (``faults.<field>``)."""
        return {f"faults.{f.name}": float(getattr(self, f.name)) for f in fields(self)}

    def describe(self, name: str) -> str:
        """One fault as a log line says it (``name`` one of :data:`FAULTS`)."""
        what = WHAT[name]
        if name == R30A_JUMP:
            return f"{what} by {self.r30a_jump_angle:+g} rad"
        if name == R30A_NOISE:
            return f"{what}: both noise levels x {self.r30a_noise_factor:g}"
        return what

    def summary(self) -> str:
        """The faults that are on, in one line ("" when none)."""
        return "; ".join(f"{self.describe(n)} at {t:g} s" for n, t in self.times().items())


def apply_fault(rig: Rig, schedule: FaultSchedule, name: str) -> None:
    """Put fault ``name`` (one of :data:`FAULTS`) into ``rig`` now."""
    if name == SPRING_LOCK:
        rig.set_spring_locked(True)
    elif name == R30A_STUCK:
        rig.sensor.set_stuck(True)
    elif name == R30A_JUMP:
        rig.sensor.set_angle_offset(schedule.r30a_jump_angle)
    elif name == R30A_NOISE:
        rig.sensor.set_noise_factor(schedule.r30a_noise_factor)
    else:
        raise ValueError(f"unknown fault {name!r}: one of {', '.join(FAULTS)}")


@dataclass
class FaultInjector:
    """A schedule being run: which faults have taken effect since the reset, and when.

    Call :meth:`apply_due` after each advance of the rig and :meth:`reset` with the rig's
    reset (``Rig.reset`` releases the spring to its configured state and heals the R30A;
    the faults are then due again at their times since that reset)."""

    schedule: FaultSchedule
    #: The faults applied since the reset, by name, with the rig time they took effect at.
    applied: dict[str, float] = field(default_factory=dict)

    def reset(self) -> None:
        """None applied: each is due again at its time after the rig's reset."""
        self.applied.clear()

    def pending(self, now: float) -> tuple[str, ...]:
        """The faults due at rig time ``now`` that have not taken effect yet."""
        return tuple(
            name
            for name, at in self.schedule.times().items()
            if name not in self.applied and at - TOLERANCE <= now
        )

    def next_time(self) -> float:
        """The time (s) of the earliest fault not yet applied (inf: none)."""
        left = [at for name, at in self.schedule.times().items() if name not in self.applied]
        return min(left, default=math.inf)

    def clip(self, now: float, duration: float) -> float:
        """``duration`` (s), shortened so that an advance from ``now`` ends at the first step
        boundary at or after the next fault's time (less TOLERANCE)."""
        return min(duration, max(self.next_time() - TOLERANCE - now, 0.0))

    def apply_due(self, rig: Rig) -> list[tuple[str, float]]:
        """Apply every fault due at the rig's time that has not taken effect since the reset;
        returns each applied as (name, rig time), in the order applied."""
        now = rig.time
        out = []
        for name in self.pending(now):
            apply_fault(rig, self.schedule, name)
            self.applied[name] = now
            out.append((name, now))
        return out
