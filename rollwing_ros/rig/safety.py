"""The tunnel's interlock chain, without ROS: command watchdog, emergency stop, trips, one
controller at a time, and an account of every command.

A real tunnel installation has an interlock chain that the control software cannot bypass.
:class:`Interlock` is that chain around a :class:`rollwing_ros.rig.rig.Rig`; the sim node only
exposes it (services, topics, parameters), so the behaviour is the same in every node and in
tests without a ROS graph.

- **Watchdog.** A tunnel setpoint above zero and a commanded surface rotation hold for a lease of
  ``command_timeout`` seconds of the rig's (sim) time, as diff_drive_controller's
  ``cmd_vel_timeout`` does. With no fresh command within it, the tunnel runs down to 0 at its
  normal rate limit and the surfaces return to neutral. Faster than real time a lease also needs
  ``wall_grace`` seconds of wall time to lapse, so that a controller the operating system stalls
  for a moment is not taken for a dead one (in real time the sim-time lease decides).
- **Emergency stop.** Latched: the fan runs down at ``estop_deceleration`` through its lag (the
  air does not stop at once), the surfaces go to neutral, every command is rejected with the
  reason until :meth:`Interlock.reset`, which is refused while the air still moves.
- **Trips** start the emergency stop by themselves: torsional divergence, |roll rate| above
  ``trip_roll_rate``, |twist| above ``trip_twist``, airspeed above the hard top speed.
- **Hard limits.** The top speed and the deflection limit of the rig configuration are the hard
  limits; at run time a limit may only be lowered.
- **Claims.** As ros2_control claims command interfaces: a controller claims the tunnel and/or
  the surfaces by name with a lease; while a claim is held, commands of any other name are
  rejected. A claim lapses like a command lease when its owner sends nothing.
- **Resetting a stop restarts nothing** (ISO 13850 / IEC 60204-1: the reset of an emergency stop
  shall not by itself restart the machine; a new, deliberate start command is needed). An
  emergency stop or a trip ends every claim and lease, and claims are refused while it is latched.
  Each stop and each reset adds one to the claim ``epoch``; in an epoch after the first stop a
  command is taken only from a controller that claimed its interface in that epoch, so a
  controller that kept sending through the stop (its commands rejected) is not obeyed after the
  reset. Unclaimed (and anonymous) commands are taken only in epoch 0, before any stop.
- **Accounting.** Every command is applied, or rejected with a reason, or counted as dropped: a
  number missing from a controller's sequence (one count over both command topics, as the
  controllers number them). A command of one topic may arrive after a later one of the other
  topic (they are separate DDS streams): it then fills its gap and is taken off the dropped
  count, so the count says at every moment how many numbers are missing. A claim may say the
  controller's next number (``first_sequence``); then a command lost before any of its commands
  arrived counts too. Without it the count starts at the first command the twin has from it:
  what a publisher sends before the twin's subscription has matched it (DDS discovery matches
  each side in its own time) never arrives and cannot be told from commands sent to an earlier
  twin. The memory this takes is bounded (:data:`MAX_GAPS` gaps per controller,
  :data:`MAX_CONTROLLERS` controllers).
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TypeVar

from rollwing_ros.rig.r30a import R30ABatch
from rollwing_ros.rig.rig import REGIME_DIVERGED, CommandRejected, Rig
from rollwing_ros.rig.twin_config import SafetyConfig

STATE_OK, STATE_WATCHDOG, STATE_ESTOP = 0, 1, 2
STATE_NAMES = ("ok", "watchdog", "emergency stop")
TUNNEL, SURFACES = "tunnel", "surfaces"
#: Gaps kept open per controller (a late command may still fill one); beyond, the oldest is
#: closed: its numbers stay counted as dropped.
MAX_GAPS = 256
#: Controllers whose sequence numbers are kept; beyond, the one heard of longest ago is forgotten
#: (anyone may send under any name: the twin's memory must not grow with the names).
MAX_CONTROLLERS = 256

T = TypeVar("T")


class SequenceGaps:
    """One controller's sequence numbers: the highest seen, and the numbers missing below it (as
    inclusive ranges, oldest first) that a late command may still fill."""

    __slots__ = ("gaps", "last")

    def __init__(self, last: int = -1) -> None:
        self.last = last  # (-1: no number yet; the first one starts the count)
        self.gaps: list[list[int]] = []

    def missing(self) -> int:
        """Numbers missing below the highest, in the open gaps."""
        return sum(hi - lo + 1 for lo, hi in self.gaps)

    def upto(self, last: int) -> int:
        """The controller has sent the numbers up to ``last`` (its claim says so); the change of
        the dropped count: those not seen are missing."""
        if self.last < 0:
            self.last = last
            return 0
        return self._gap_to(last)

    def see(self, n: int) -> int:
        """Number ``n`` arrived; the change of the dropped count: a new gap adds its size, a late
        number filling a gap takes one off, a repeat or a number from before the count is 0."""
        if self.last < 0:
            self.last = n
            return 0
        if n > self.last:
            added = self._gap_to(n - 1)
            self.last = n
            return added
        for i in range(len(self.gaps) - 1, -1, -1):
            lo, hi = self.gaps[i]
            if hi < n:
                break
            if lo <= n:
                if lo == hi:
                    del self.gaps[i]
                elif n == lo:
                    self.gaps[i][0] = n + 1
                elif n == hi:
                    self.gaps[i][1] = n - 1
                else:
                    self.gaps[i : i + 1] = [[lo, n - 1], [n + 1, hi]]
                    self._bound()
                return -1
        return 0

    def _gap_to(self, hi: int) -> int:
        """Numbers last+1 .. hi are missing: a new gap (none if empty); its size."""
        lo = self.last + 1
        if hi < lo:
            return 0
        self.gaps.append([lo, hi])
        self._bound()
        self.last = hi
        return hi - lo + 1

    def _bound(self) -> None:
        """Close the oldest gaps beyond MAX_GAPS: their numbers stay counted as dropped."""
        if len(self.gaps) > MAX_GAPS:
            del self.gaps[: len(self.gaps) - MAX_GAPS]


def in_sender_order(commands: list[T], key: Callable[[T], tuple[str, int]]) -> list[T]:
    """``commands`` (of both topics, as taken) with each controller's numbered commands in the
    order of its sequence numbers, in the places its commands had: the twin applies a
    controller's commands in the order it sent them, whichever topic they came on. ``key`` gives
    (controller, sequence) of a command; unnamed or unnumbered ones keep their places."""
    places: dict[str, list[int]] = {}
    for i, c in enumerate(commands):
        controller, sequence = key(c)
        if controller and sequence > 0:
            places.setdefault(controller, []).append(i)
    out = list(commands)
    for idx in places.values():
        if len(idx) > 1:
            ordered = sorted((commands[i] for i in idx), key=lambda c: key(c)[1])
            for i, c in zip(idx, ordered, strict=True):
                out[i] = c
    return out


@dataclass
class Lease:
    """When something was last renewed, in sim and in wall time."""

    sim: float
    wall: float

    def lapsed(self, sim_now: float, wall_now: float, timeout: float, wall_grace: float) -> bool:
        return sim_now - self.sim > timeout and wall_now - self.wall > min(timeout, wall_grace)


@dataclass
class Claim:
    """One controller's hold on an interface."""

    owner: str
    lease_time: float
    renewed: Lease


@dataclass
class Accounts:
    """What became of the commands that reached the interlock."""

    applied: int = 0
    rejected: int = 0
    dropped: int = 0
    watchdog_events: int = 0
    emergency_stops: int = 0
    trips: int = 0


class Interlock:
    """The interlock chain around ``rig`` (see the module docstring)."""

    def __init__(
        self, rig: Rig, config: SafetyConfig, wall_clock: Callable[[], float] = time.monotonic
    ):
        self.rig = rig
        self.config = config
        self.wall = wall_clock
        self.hard_max_speed = rig.twin.tunnel.max_speed
        self.hard_max_deflection = rig.twin.max_deflection
        self._normal_tunnel = rig.twin.tunnel
        self.state = STATE_OK
        self.reason = ""
        self.accounts = Accounts()
        self.claims: dict[str, Claim] = {}
        #: The claim epoch: 0 until the first emergency stop, one more at each stop and reset.
        self.epoch = 0
        #: (controller, interface) claimed in the current epoch: after a stop only these command.
        self._claimed: set[tuple[str, str]] = set()
        self._leases: dict[str, Lease] = {}
        self._sequences: dict[str, SequenceGaps] = {}
        #: Log lines of what the interlock did, oldest first; the node logs and clears them.
        self.events: deque[tuple[str, str]] = deque(maxlen=1000)
        #: Counts every change of state, claims or limits (a reporter compares it, cheaply).
        self.version = 0

    # ------------------------------------------------------------ inputs
    def command_tunnel(self, setpoint: float, controller: str = "", sequence: int = 0) -> None:
        """A tunnel setpoint (m/s) from ``controller``; raises CommandRejected with the reason."""
        self._admit(TUNNEL, controller, sequence)
        try:
            self.rig.set_airspeed(setpoint)
        except CommandRejected:
            self.accounts.rejected += 1
            raise
        self._applied(TUNNEL, controller, active=setpoint > 0.0)

    def command_surfaces(
        self, eta_te: float, eta_le: float, controller: str = "", sequence: int = 0
    ) -> None:
        """Surface rotations (rad) from ``controller``; raises CommandRejected with the reason."""
        self._admit(SURFACES, controller, sequence)
        try:
            self.rig.set_surfaces(eta_te, eta_le)
        except CommandRejected:
            self.accounts.rejected += 1
            raise
        self._applied(SURFACES, controller, active=eta_te != 0.0 or eta_le != 0.0)

    def reject(self, reason: str) -> CommandRejected:
        """Count a command refused before it reached the interlock (e.g. malformed)."""
        self.accounts.rejected += 1
        return CommandRejected(reason)

    def _admit(self, interface: str, controller: str, sequence: int) -> None:
        """Account for the sequence number; refuse when stopped, claimed by another, or (after a
        stop) not claimed in this epoch."""
        if sequence > 0 and controller:
            self.accounts.dropped += self._sequence(controller).see(sequence)
        if self.state == STATE_ESTOP:
            self.accounts.rejected += 1
            raise CommandRejected(f"emergency stop ({self.reason}): reset it first (tunnel/reset)")
        claim = self.claims.get(interface)
        who = f"'{controller}'" if controller else "an anonymous controller"
        if claim is not None and claim.owner != controller:
            self.accounts.rejected += 1
            raise CommandRejected(f"the {interface} is claimed by '{claim.owner}', not by {who}")
        if self.epoch > 0 and (controller, interface) not in self._claimed:
            self.accounts.rejected += 1
            raise CommandRejected(
                f"{who} has not claimed the {interface} since the emergency stop was reset "
                f"(claim epoch {self.epoch}): a stop voids every claim and its reset restarts "
                f"nothing; claim the {interface} again (tunnel/claim), then command it"
            )

    def _sequence(self, controller: str) -> SequenceGaps:
        """The sequence record of ``controller`` (the one heard of longest ago forgotten beyond
        MAX_CONTROLLERS)."""
        seq = self._sequences.pop(controller, None)
        if seq is None:
            seq = SequenceGaps(-1)
            if len(self._sequences) >= MAX_CONTROLLERS:
                del self._sequences[next(iter(self._sequences))]
        self._sequences[controller] = seq  # (most recent last)
        return seq

    def _applied(self, interface: str, controller: str, active: bool) -> None:
        self.accounts.applied += 1
        now = Lease(self.rig.time, self.wall())
        if active:
            self._leases[interface] = now
        else:
            self._leases.pop(interface, None)
        claim = self.claims.get(interface)
        if claim is not None and claim.owner == controller:
            claim.renewed = now
        if self.state == STATE_WATCHDOG:
            self._set_state(STATE_OK, "")

    # ------------------------------------------------------------ claims
    def claim(
        self,
        controller: str,
        interfaces: tuple[str, ...],
        lease: float = 0.0,
        first_sequence: int = 0,
    ) -> tuple[bool, str]:
        """Claim ``interfaces`` for ``controller`` (lease 0: the command timeout) in the current
        epoch; refused while an emergency stop is latched. ``first_sequence`` (0: not said) is the
        number of the controller's next command: numbers before it are taken as sent, so that
        one lost before any of its commands arrived is counted as dropped."""
        if not controller:
            return False, "a claim needs the controller's name"
        if not (math.isfinite(lease) and lease >= 0.0):
            return False, f"lease {lease} s: must be finite and >= 0"
        if self.state == STATE_ESTOP:
            return False, (
                f"emergency stop ({self.reason}): no claim while it is latched; reset it "
                "(tunnel/reset) once the air has stopped, then claim"
            )
        held = [i for i in interfaces if i in self.claims and self.claims[i].owner != controller]
        if held:
            return False, ", ".join(f"the {i} is claimed by '{self.claims[i].owner}'" for i in held)
        if first_sequence > 0:
            self.accounts.dropped += self._sequence(controller).upto(first_sequence - 1)
        now = Lease(self.rig.time, self.wall())
        for i in interfaces:
            self.claims[i] = Claim(controller, lease or self.config.command_timeout, now)
            self._claimed.add((controller, i))
        self._event("info", f"'{controller}' claims the {' and the '.join(interfaces)}")
        return True, f"'{controller}' holds the {' and the '.join(interfaces)}"

    def release(self, controller: str, interfaces: tuple[str, ...]) -> tuple[bool, str]:
        """Release the claims ``controller`` holds on ``interfaces``."""
        mine = [i for i in interfaces if i in self.claims and self.claims[i].owner == controller]
        for i in mine:
            del self.claims[i]
        if mine:
            self._event("info", f"'{controller}' releases the {' and the '.join(mine)}")
        others = [i for i in interfaces if i in self.claims]
        if others:
            return False, ", ".join(
                f"the {i} is claimed by '{self.claims[i].owner}'" for i in others
            )
        return True, f"released by '{controller}'" if mine else "nothing was claimed"

    def owner(self, interface: str) -> str:
        claim = self.claims.get(interface)
        return claim.owner if claim else ""

    # ------------------------------------------------------------ emergency stop
    def emergency_stop(self, reason: str) -> None:
        """Latch the emergency stop: fan run-down at estop_deceleration, surfaces neutral."""
        if self.state == STATE_ESTOP:
            return
        self.accounts.emergency_stops += 1
        self._new_epoch()
        self._set_state(STATE_ESTOP, reason)
        self._event("error", f"EMERGENCY STOP: {reason}: fan runs down, surfaces to neutral")
        tunnel = self.rig.twin.tunnel
        self.rig.set_tunnel(replace(tunnel, max_rate=self.config.estop_deceleration))
        self.rig.set_airspeed(0.0)
        self.rig.set_surfaces(0.0, 0.0)
        self._leases.clear()
        if self.claims:
            owners = sorted({c.owner for c in self.claims.values()})
            self.claims.clear()
            self._event("warning", f"claims ended by the emergency stop: {', '.join(owners)}")

    def reset(self) -> tuple[bool, str]:
        """Clear the emergency stop once the air has (nearly) stopped and no trip persists."""
        if self.state != STATE_ESTOP:
            return True, "no emergency stop to reset"
        s = self.rig.state()
        if s.airspeed > self.config.reset_speed:
            return False, f"the fan is still running down (U = {s.airspeed:.2f} m/s)"
        trip = self._trip_condition()
        if trip:
            return False, f"the trip condition persists: {trip}"
        self.rig.set_tunnel(replace(self.rig.twin.tunnel, max_rate=self._normal_tunnel.max_rate))
        self._new_epoch()
        self._set_state(STATE_OK, "")
        self._event(
            "warning",
            f"emergency stop reset (claim epoch {self.epoch}): nothing restarts; a controller "
            "claims again before its commands are taken",
        )
        return True, "emergency stop reset: nothing restarts; claim again to command"

    def _new_epoch(self) -> None:
        """Every claim of the epoch void: a controller must claim again to command."""
        self.epoch += 1
        self._claimed.clear()
        self.version += 1

    # ------------------------------------------------------------ limits
    def set_max_speed(self, value: float) -> None:
        """The top speed in force (m/s): at most the hard limit of the rig configuration."""
        if not (math.isfinite(value) and 0.0 < value <= self.hard_max_speed):
            raise CommandRejected(
                f"tunnel.max_speed {value} m/s: only lower than the hard limit "
                f"{self.hard_max_speed} m/s of the rig configuration"
            )
        self._normal_tunnel = replace(self._normal_tunnel, max_speed=float(value))
        self.rig.set_tunnel(replace(self.rig.twin.tunnel, max_speed=float(value)))
        self.version += 1

    def set_tunnel_dynamics(self, field: str, value: float) -> None:
        """The tunnel's lag (time_constant) or rate limit (max_rate) in normal operation."""
        self._normal_tunnel = replace(self._normal_tunnel, **{field: float(value)})
        if self.state != STATE_ESTOP or field != "max_rate":
            self.rig.set_tunnel(replace(self.rig.twin.tunnel, **{field: float(value)}))

    def set_max_deflection(self, value: float) -> None:
        """The deflection limit in force (rad): at most the hard limit of the configuration."""
        if not (math.isfinite(value) and 0.0 < value <= self.hard_max_deflection):
            raise CommandRejected(
                f"max_deflection {value} rad: only lower than the hard limit "
                f"{self.hard_max_deflection:.4f} rad of the rig configuration"
            )
        self.rig.set_max_deflection(value)
        self.version += 1
        s = self.rig.state()
        if abs(s.eta_te) > value or abs(s.eta_le) > value:
            self.rig.set_surfaces(
                math.copysign(min(abs(s.eta_te), value), s.eta_te),
                math.copysign(min(abs(s.eta_le), value), s.eta_le),
            )

    # ------------------------------------------------------------ stepping
    def advance(self, duration: float) -> R30ABatch:
        """Step the rig, then watch it: leases, claims and trips."""
        batch = self.rig.advance(duration)
        self.check()
        return batch

    def check(self) -> None:
        """Lapsed claims and commands, and trips, at the rig's time now."""
        sim, wall = self.rig.time, self.wall()
        cfg = self.config
        for interface, claim in list(self.claims.items()):
            if claim.renewed.lapsed(sim, wall, claim.lease_time, cfg.wall_grace):
                del self.claims[interface]
                self._event(
                    "warning",
                    f"claim of the {interface} by '{claim.owner}' lapsed "
                    f"({claim.lease_time:g} s without a command)",
                )
        if cfg.command_timeout > 0.0 and self.state != STATE_ESTOP:
            lapsed = [
                i
                for i, lease in self._leases.items()
                if lease.lapsed(sim, wall, cfg.command_timeout, cfg.wall_grace)
            ]
            if lapsed:
                self._watchdog(lapsed)
        if self.state != STATE_ESTOP:
            trip = self._trip_condition()
            if trip:
                self.accounts.trips += 1
                self.emergency_stop(f"trip: {trip}")

    def _watchdog(self, lapsed: list[str]) -> None:
        self.accounts.watchdog_events += 1
        done = []
        if TUNNEL in lapsed:
            self.rig.set_airspeed(0.0)
            done.append("the tunnel runs down")
        if SURFACES in lapsed:
            self.rig.set_surfaces(0.0, 0.0)
            done.append("the surfaces return to neutral")
        for i in lapsed:
            del self._leases[i]
        reason = (
            f"no fresh {' or '.join(lapsed)} command for {self.config.command_timeout:g} s: "
            + ", ".join(done)
        )
        self._set_state(STATE_WATCHDOG, reason)
        self._event("warning", f"watchdog: {reason}")

    def _trip_condition(self) -> str:
        regime, roll_rate, twist, airspeed = self.rig.watched()
        cfg = self.config
        if regime == REGIME_DIVERGED:
            lam = self.rig.cfg.lam(airspeed)
            return (
                f"torsional divergence at U = {airspeed:.2f} m/s "
                f"(lambda {lam:.3f} beyond {self.rig.lambda_divergence[0]:.3f})"
            )
        if abs(roll_rate) > cfg.trip_roll_rate:
            return f"roll rate {roll_rate:.2f} rad/s beyond +-{cfg.trip_roll_rate:g} rad/s"
        if abs(twist) > cfg.trip_twist:
            return f"twist {twist:.4f} rad beyond +-{cfg.trip_twist:g} rad"
        if airspeed > self.hard_max_speed + cfg.overspeed_margin:
            return (
                f"over-speed: U = {airspeed:.2f} m/s above {self.hard_max_speed:g} m/s "
                f"+ {cfg.overspeed_margin:g}"
            )
        return ""

    # ------------------------------------------------------------ reporting
    def _set_state(self, state: int, reason: str) -> None:
        if (state, reason) != (self.state, self.reason):
            self.version += 1
        self.state, self.reason = state, reason

    def _event(self, level: str, text: str) -> None:
        self.version += 1
        self.events.append((level, text))

    def take_events(self) -> list[tuple[str, str]]:
        """The events since the last call, as (level, text), oldest first."""
        out = list(self.events)
        self.events.clear()
        return out
