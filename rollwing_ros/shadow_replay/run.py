"""The twin run in-process, in lock-step with a schedule of commands: no ROS graph, no clock.

The twin is the sim node's: a :class:`rollwing_ros.rig.rig.Rig` inside the same
:class:`rollwing_ros.rig.safety.Interlock`, so a command is admitted or rejected exactly as the
node does it (``command_tunnel(setpoint, controller, sequence)``, ``command_surfaces``, claims,
the sequence accounting, the watchdog). The interlock's wall clock is the rig's own time, so a
lease lapses after ``command_timeout`` s of sim time as in real time, and no wall-grace effect
appears at any speed-up.

**Lock-step.** The rig steps by whole aerodynamic steps (dt = dx c / U, at most the sensor
period; rollwing_ros.rig.loop.run_until), and a step never depends on where a chunk ends; so the
sequence of step instants is the same however the run is chunked, given the same commands at the
same steps. The loop advances exactly to each target (a command's time, a state sample, or at
most :data:`MAX_CHUNK` on): to the first step boundary at or after ``target - TOLERANCE``
(:data:`TOLERANCE` = 1 us, below the shortest step, about 63 us at 40 m/s, and above the
rounding of a stamp on a wall-clock origin, about 0.24 us), then applies what is due. The sim
node applies commands between chunks at the rig's time then; a bag's application time is such a
step boundary, so the replay applies each command at the very step the recorded twin did, and the
state stamps coincide. The node's interlock checks leases and trips after each of its chunks,
the replay's after each of its own: where the bag shows the watchdog or a trip, the replay checks
at that very instant (``checks`` of :meth:`LockStep.run`). The R30A samples (at k / sample_rate)
are digitised a second of sim time at a time (:class:`BatchedChannel`); nothing runs per sample
in Python.

**Scheduled faults** (``twin.faults``, rollwing_ros.rig.faults: a description's ``faults.*``
parameters) are applied as the sim node applies them: a chunk ends at the first step boundary at
or after the next fault's time (less TOLERANCE), the fault takes effect there, once, before the
state and the commands of that instant; an R30A fault digitises the samples kept so far first,
so that those before it are read without it; a spring lock records a /wing/state at once. So the
shadow of a faulted bag reproduces its faults (give ``faults.*: 0`` in a params file for a
healthy shadow), and ``run_twin`` makes faulted runs without ROS.

**What is recorded**, as the sim node publishes it: the R30A samples (REP 103 as published), a
/tunnel/state and a /wing/state at every state time (taken before the commands due at that
instant, as the node publishes state at the end of a chunk and polls commands before the next),
and, when a command changes the setpoint (the rotations, the spring lock), a /tunnel/state (a
/wing/state) at once, stamped with the step it was applied at. Stamps are ``origin + t`` rounded to
the nanosecond as rollwing_ros.interfaces.stamps.to_time rounds them.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from rollwing_ros.aeroelastic.config import RigConfig
from rollwing_ros.bag.columns import BULK_FIELDS, Stream
from rollwing_ros.interfaces.rig_states import tunnel_values, wing_values
from rollwing_ros.rig.faults import R30A_FAULTS, SPRING_LOCK, FaultInjector
from rollwing_ros.rig.r30a import R30ABatch
from rollwing_ros.rig.rig import CommandRejected, Rig
from rollwing_ros.rig.safety import Interlock
from rollwing_ros.rig.twin_config import TwinConfig
from rollwing_ros.shadow_replay import commands as ck
from rollwing_ros.shadow_replay.commands import Command

#: Longest advance, s of sim time (the interlock checks leases and trips after each).
MAX_CHUNK = 0.1
#: A target is reached at the first step boundary at or after ``target - TOLERANCE`` (s).
TOLERANCE = 1e-6
#: Up to the start of the record the rig runs unrecorded, in chunks of up to this many s.
PREROLL_CHUNK = 10.0
#: The R30A channel digitises what the rig sampled once per this many s of sim time.
SENSOR_FLUSH = 1.0
#: Before a recorded interlock check (``checks`` of LockStep.run) the replay does not check for
#: this many s (longer than the node's longest chunk, 0.1 s).
CHECK_HOLD = 0.2

R30A_FIELDS = BULK_FIELDS["/r30a"]
TUNNEL_FIELDS = BULK_FIELDS["/tunnel/state"]
WING_FIELDS = BULK_FIELDS["/wing/state"]


def stamp_ns(seconds: NDArray[np.floating[Any]] | float) -> NDArray[np.int64]:
    """Nanosecond stamps of ``origin + t`` seconds, rounded as to_time and R30ACdr round them."""
    x = np.atleast_1d(np.asarray(seconds, dtype=float))
    sec = np.floor(x)
    nsec = np.minimum(np.rint((x - sec) * 1e9), 999_999_999)
    return sec.astype(np.int64) * 1_000_000_000 + nsec.astype(np.int64)


@dataclass(frozen=True)
class Applied:
    """A command as the twin took it: at which rig time, and with what outcome."""

    command: Command
    time: float
    outcome: str  # "applied", or "rejected: <reason>"
    changed: bool


@dataclass
class TwinRecord:
    """What one twin run produced (streams as a bag has them, with integer ns stamps)."""

    origin: float
    seed: int
    streams: dict[str, Stream]
    applied: list[Applied]
    accounts: dict[str, int]
    #: (rig time, SafetyStatus fields) at the start and at every change of the interlock.
    safety: list[tuple[float, dict[str, Any]]]
    sim_seconds: float
    wall_seconds: float
    description: str | None = None
    notes: list[str] = field(default_factory=list)

    def stream(self, topic: str) -> Stream:
        return self.streams[topic]

    @property
    def ratio(self) -> float:
        """Sim time per wall time of the run."""
        return self.sim_seconds / self.wall_seconds if self.wall_seconds > 0 else math.inf

    def counts(self) -> dict[str, int]:
        """Commands applied and rejected, by kind and outcome (``tunnel.applied``, ...)."""
        out: dict[str, int] = {}
        for a in self.applied:
            key = f"{a.command.kind}.{'applied' if a.outcome == 'applied' else 'rejected'}"
            out[key] = out.get(key, 0) + 1
        return out


@dataclass
class Segment:
    """What a run produced since the previous segment, for writing a bag while it runs."""

    origin: float
    streams: dict[str, Stream]
    applied: list[Applied]
    safety: list[tuple[float, dict[str, Any]]]


class Sink(Protocol):
    """Takes a run's segments in time order (rollwing_ros.shadow_replay.twin_bag)."""

    def write_segment(self, segment: Segment) -> None: ...


class BatchedChannel:
    """The rig's R30A channel, called once per :data:`SENSOR_FLUSH` s instead of once per advance.

    The channel costs some 0.3 ms a call whatever the number of samples (the RVDT's inverse
    characteristic is a Newton iteration over the batch), so a run that stops at every command and
    state sample would spend most of its time there. The rig hands its channel the sample instants
    and true angles of each advance (``sample_batch``); this keeps them and digitises them all at
    :meth:`flush`, through the very same channel in the same order, so the conditioner's filters
    and tracker see the same samples. Only the order in which the noise is drawn differs, which
    no two runs of the node share either. Everything else is the channel's own.
    """

    def __init__(self, channel: Any):
        self.channel = channel
        self.period = channel.period
        self._t: list[NDArray[np.floating[Any]]] = []
        self._phi: list[NDArray[np.floating[Any]]] = []
        empty = np.zeros(0)
        self._empty = channel.sample_batch(empty, empty)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.channel, name)

    def sample_batch(
        self, stamps: NDArray[np.floating[Any]], true_angles: NDArray[np.floating[Any]]
    ) -> R30ABatch:
        if stamps.shape[0]:
            self._t.append(np.array(stamps, dtype=float))
            self._phi.append(np.array(true_angles, dtype=float))
        return self._empty

    def flush(self) -> R30ABatch:
        """Digitise every sample kept so far; the batch (empty if none)."""
        if not self._t:
            return self._empty
        t, phi = np.concatenate(self._t), np.concatenate(self._phi)
        self._t.clear()
        self._phi.clear()
        batch: R30ABatch = self.channel.sample_batch(t, phi)
        return batch


class LockStep:
    """A rig and its interlock, driven through a schedule in lock-step (module docstring)."""

    def __init__(self, cfg: RigConfig, twin: TwinConfig, seed: int = 0, origin: float = 0.0):
        self.rig = Rig(cfg, twin, seed=seed)
        self.channel = BatchedChannel(self.rig.sensor)
        self.rig.sensor = self.channel  # type: ignore[assignment]
        self.lock = Interlock(self.rig, twin.safety, wall_clock=lambda: self.rig.time)
        self.faults = FaultInjector(twin.faults)
        self.seed = seed
        self.origin = float(origin)
        self._tunnel: list[tuple[float, ...]] = []
        self._wing: list[tuple[float, ...]] = []
        self._batches: list[R30ABatch] = []
        self._safety: list[tuple[float, dict[str, Any]]] = []
        self._version = -1
        self.applied: list[Applied] = []
        #: How much of each list the last segment took (batches, tunnel, wing, applied, safety).
        self._sent = [0, 0, 0, 0, 0]

    # ------------------------------------------------------------ recording
    def _state(self, tunnel: bool, wing: bool) -> None:
        s = self.rig.state()
        if tunnel:
            self._tunnel.append((s.time, *tunnel_values(s, self.rig.cfg.air_density)))
        if wing:
            self._wing.append((s.time, *(float(v) for v in wing_values(s))))

    def _watch_safety(self) -> None:
        lock = self.lock
        if lock.version == self._version:
            return
        self._version = lock.version
        a = lock.accounts
        self._safety.append(
            (
                self.rig.time,
                {
                    "state": lock.state,
                    "reason": lock.reason,
                    "tunnel_owner": lock.owner(ck.TUNNEL),
                    "surfaces_owner": lock.owner(ck.SURFACES),
                    "command_timeout": lock.config.command_timeout,
                    "hard_max_speed": lock.hard_max_speed,
                    "max_speed": self.rig.twin.tunnel.max_speed,
                    "hard_max_deflection": lock.hard_max_deflection,
                    "max_deflection": self.rig.twin.max_deflection,
                    "trip_roll_rate": lock.config.trip_roll_rate,
                    "trip_twist": lock.config.trip_twist,
                    "watchdog_events": a.watchdog_events,
                    "emergency_stops": a.emergency_stops,
                    "trips": a.trips,
                    "commands_applied": a.applied,
                    "commands_rejected": a.rejected,
                    "commands_dropped": a.dropped,
                },
            )
        )

    # ------------------------------------------------------------ commands
    def apply(self, c: Command, recording: bool) -> Applied:
        """Hand ``c`` to the interlock (or the rig, for the spring); record a state at once if
        it changed the setpoint, the rotations or the spring lock."""
        rig, lock = self.rig, self.lock
        before = rig.state()
        outcome = "applied"
        try:
            if c.kind == ck.TUNNEL:
                lock.command_tunnel(float(c.values[0]), c.controller, c.sequence)
            elif c.kind == ck.SURFACES:
                lock.command_surfaces(
                    float(c.values[0]), float(c.values[1]), c.controller, c.sequence
                )
            elif c.kind == ck.SPRING:
                rig.set_spring_locked(bool(c.values[0]))
            elif c.kind == ck.CLAIM:
                ok, why = lock.claim(c.controller, (str(c.values[0]),), float(c.values[1]))
                outcome = "applied" if ok else f"rejected: {why}"
            elif c.kind == ck.RELEASE:
                lock.release(c.controller, (str(c.values[0]),))
            elif c.kind == ck.ESTOP:
                lock.emergency_stop(str(c.values[0]))
            elif c.kind == ck.RESET:
                ok, why = lock.reset()
                outcome = "applied" if ok else f"rejected: {why}"
        except CommandRejected as err:
            outcome = f"rejected: {err}"
        after = rig.state()
        tunnel = after.airspeed_setpoint != before.airspeed_setpoint
        wing = (after.eta_te, after.eta_le, after.spring_locked) != (
            before.eta_te,
            before.eta_le,
            before.spring_locked,
        )
        if recording and (tunnel or wing):
            self._state(tunnel, wing)
        done = Applied(c, rig.time, outcome, tunnel or wing)
        self.applied.append(done)
        return done

    def _apply_faults(self, recording: bool) -> None:
        """The scheduled faults due at the rig's time now (module docstring), after an advance."""
        due = self.faults.pending(self.rig.time)
        if not due:
            return
        if any(name in R30A_FAULTS for name in due):
            batch = self.channel.flush()  # the samples before the fault, read without it
            if recording:
                self._batches.append(batch)
        for name, _ in self.faults.apply_due(self.rig):
            if recording and name == SPRING_LOCK:
                self._state(False, True)

    # ------------------------------------------------------------ the loop
    def preroll(self, until: float, schedule: Sequence[Command]) -> int:
        """Run unrecorded up to ``until`` (s), applying the commands due before it; returns how
        many were applied."""
        cmds = sorted(schedule, key=lambda c: c.time)
        i = 0
        while True:
            now = self.rig.time
            while i < len(cmds) and cmds[i].time <= now + TOLERANCE:
                self.apply(cmds[i], recording=False)
                i += 1
            if now >= until - TOLERANCE:
                return i
            nxt = cmds[i].time if i < len(cmds) else math.inf
            target = min(nxt, until, now + PREROLL_CHUNK, self.faults.next_time())
            self.lock.advance(max(target - TOLERANCE - now, 0.0))
            self.channel.flush()
            self._apply_faults(recording=False)

    def run(
        self,
        schedule: Iterable[Command],
        state_times: NDArray[np.floating[Any]] | Sequence[float],
        until: float,
        record_from: float = 0.0,
        checks: Sequence[float] = (),
        sink: Sink | None = None,
    ) -> TwinRecord:
        """Advance to ``until`` (s of sim time) through ``schedule``, recording from
        ``record_from``: state at each of ``state_times`` and on every change, every R30A sample.

        ``checks``: times at which the recorded twin's interlock found a lapsed lease or a trip
        (its /safety/status). The node checks after each of its chunks, the replay after each of
        its own; so that a lease lapses at the recorded step, the replay stops at each of these
        times and does not check in the :data:`CHECK_HOLD` s before it (the rig is advanced
        without the interlock's check there, as the node advanced it within a chunk).

        ``sink``: given every :data:`SENSOR_FLUSH` s what was recorded meanwhile (a bag written
        by another process while the twin runs).
        """
        wall0 = time.perf_counter()
        sim0 = self.rig.time
        cmds = sorted(schedule, key=lambda c: c.time)
        i_cmd = 0
        if record_from > self.rig.time + TOLERANCE:
            i_cmd = self.preroll(record_from, [c for c in cmds if c.time < record_from])
            cmds = cmds[i_cmd:]
            i_cmd = 0
        states = np.sort(np.asarray(state_times, dtype=float))
        states = states[states >= self.rig.time - TOLERANCE]
        i_st = 0
        n_cmd, n_st = len(cmds), int(states.shape[0])
        held = np.sort(np.asarray(checks, dtype=float))
        held = held[held > self.rig.time + TOLERANCE]
        i_ck, n_ck = 0, int(held.shape[0])
        lock = self.lock
        batches = self._batches
        channel = self.channel
        self.channel.flush()
        self._sent = [0, len(self._tunnel), len(self._wing), len(self.applied), len(self._safety)]
        next_flush = self.rig.time + SENSOR_FLUSH
        while True:
            now = self.rig.time
            if i_st < n_st and states[i_st] <= now + TOLERANCE:
                self._state(True, True)
                while i_st < n_st and states[i_st] <= now + TOLERANCE:
                    i_st += 1
            while i_cmd < n_cmd and cmds[i_cmd].time <= now + TOLERANCE:
                self.apply(cmds[i_cmd], recording=True)
                i_cmd += 1
            self._watch_safety()
            if now >= until - TOLERANCE:
                break
            while i_ck < n_ck and held[i_ck] <= now + TOLERANCE:
                i_ck += 1
            check_at = float(held[i_ck]) if i_ck < n_ck else math.inf
            target = min(
                cmds[i_cmd].time if i_cmd < n_cmd else math.inf,
                float(states[i_st]) if i_st < n_st else math.inf,
                now + MAX_CHUNK,
                until,
                check_at,
                self.faults.next_time(),
            )
            duration = max(target - TOLERANCE - now, 0.0)
            if check_at - CHECK_HOLD < target < check_at - TOLERANCE:
                self.rig.advance(duration)
            else:
                lock.advance(duration)
            self._apply_faults(recording=True)
            if self.rig.time >= next_flush:
                batches.append(channel.flush())
                next_flush = self.rig.time + SENSOR_FLUSH
                if sink is not None:
                    sink.write_segment(self._segment(record_from))
        batches.append(channel.flush())
        if sink is not None:
            sink.write_segment(self._segment(record_from))
        wall = time.perf_counter() - wall0
        return self._record(self.rig.time - sim0, wall, record_from)

    def _segment(self, record_from: float) -> Segment:
        """What was recorded since the previous segment."""
        b, nt, nw, na, ns = self._sent
        self._sent = [
            len(self._batches),
            len(self._tunnel),
            len(self._wing),
            len(self.applied),
            len(self._safety),
        ]
        origin = self.origin
        return Segment(
            origin,
            {
                "/r30a": _r30a_stream(self._batches[b:], origin, record_from),
                "/tunnel/state": _state_stream(self._tunnel[nt:], TUNNEL_FIELDS, origin),
                "/wing/state": _state_stream(self._wing[nw:], WING_FIELDS, origin),
            },
            self.applied[na:],
            self._safety[ns:],
        )

    def _record(self, sim: float, wall: float, record_from: float) -> TwinRecord:
        origin = self.origin
        streams = {
            "/r30a": _r30a_stream(self._batches, origin, record_from),
            "/tunnel/state": _state_stream(self._tunnel, TUNNEL_FIELDS, origin),
            "/wing/state": _state_stream(self._wing, WING_FIELDS, origin),
        }
        a = self.lock.accounts
        accounts = {
            "applied": a.applied,
            "rejected": a.rejected,
            "dropped": a.dropped,
            "watchdog_events": a.watchdog_events,
            "emergency_stops": a.emergency_stops,
            "trips": a.trips,
        }
        notes = [
            f"scheduled fault: {self.faults.schedule.describe(name)} at sim time {t:.6f} s"
            for name, t in self.faults.applied.items()
        ]
        return TwinRecord(
            origin,
            self.seed,
            streams,
            list(self.applied),
            accounts,
            list(self._safety),
            sim,
            wall,
            notes=notes,
        )


def _r30a_stream(batches: list[R30ABatch], origin: float, record_from: float) -> Stream:
    batches = [b for b in batches if len(b)]
    if not batches:
        return Stream.empty(R30A_FIELDS)
    t = np.concatenate([b.stamp for b in batches])
    keep = t >= record_from - TOLERANCE
    fields = {
        name: np.concatenate([getattr(b, name) for b in batches])[keep] for name in R30A_FIELDS
    }
    ns = stamp_ns(origin + t[keep])
    return Stream(ns, ns.copy(), fields)


def _state_stream(rows: list[tuple[float, ...]], names: tuple[str, ...], origin: float) -> Stream:
    if not rows:
        return Stream.empty(names)
    arr = np.array(rows, dtype=float)
    ns = stamp_ns(origin + arr[:, 0])
    fields = {n: arr[:, j + 1] for j, n in enumerate(names)}
    return Stream(ns, ns.copy(), fields)


def run_twin(
    cfg: RigConfig,
    twin: TwinConfig,
    commands: Iterable[Command],
    until: float,
    seed: int = 0,
    state_rate: float = 50.0,
    origin: float = 0.0,
    bag_dir: str | Path | None = None,
    description: str | dict[str, Any] | None = None,
) -> TwinRecord:
    """Run the twin from rest at t = 0 to ``until`` s of sim time through ``commands``, without
    ROS, as the sim node would run it (module docstring): state every 1/``state_rate`` s and on
    every change, every R30A sample, stamps ``origin + t``.

    With ``bag_dir``, the run is also written there as a bag in the twin's format (/r30a,
    /tunnel/state, /wing/state, /tunnel/command, /surfaces/command, /safety/status, and
    /rig/description with ``description`` if given: a YAML string, or a mapping such as
    rollwing_ros.shadow_replay.params.description_dict returns), by a second process while the
    twin runs (rollwing_ros.shadow_replay.twin_bag.BackgroundBagSink). The bag is complete when
    this returns; ``write_bag(record, directory)`` writes a record later.
    """
    if not (math.isfinite(until) and until > 0.0):
        raise ValueError(f"until must be a positive number of seconds (got {until})")
    if not (math.isfinite(state_rate) and state_rate > 0.0):
        raise ValueError(f"state_rate must be positive (got {state_rate})")
    cmds = list(commands)
    n_states = math.floor(until * state_rate + 1e-9) + 1
    states = np.arange(n_states, dtype=float) / float(state_rate)
    if isinstance(description, dict):
        import yaml

        description = yaml.safe_dump(description, sort_keys=False)
    step = LockStep(cfg, twin, seed=seed, origin=origin)
    if bag_dir is None:
        record = step.run(cmds, states, until)
    else:
        from rollwing_ros.shadow_replay.twin_bag import BackgroundBagSink

        sink = BackgroundBagSink(bag_dir, description, int(stamp_ns(origin)[0]))
        try:
            record = step.run(cmds, states, until, sink=sink)
        finally:
            sink.close()
    record.description = description
    return record
