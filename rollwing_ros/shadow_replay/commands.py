"""What a twin is told to do, and when: commands with their sim times of application.

A :class:`Command` is one input to the rig's interlock at a sim time (s, without the stamps'
origin): a tunnel setpoint or surface rotations (``Interlock.command_tunnel/command_surfaces``
with the sender's controller name and sequence number), a spring lock change
(``Rig.set_spring_locked``), or a safety event the bag's /safety/status shows (a claim taken or
released, an emergency stop, its reset).

**When a recorded command was applied.** The sim node applies commands between chunks, at the
rig's time then, and publishes a /tunnel/state (a /wing/state) at once, stamped with that time,
when a tunnel (surfaces) command changes the setpoint (rotations). So the application time of a
command is the stamp of the first state message at or after the command's own header stamp that
is a *change point* (its value differs from the previous state message's) and carries the
command's value. A command that changed nothing (a renewal), a rejected one, or any command of a
bag without /rig/description (recorded before the node published states at once) falls back to
its header stamp. A command with no stamp (header stamp 0: the sweep node sends its commands
unstamped) is placed at its log time, mapped to the bag's clock through the R30A stream's log
times against its stamps; the recorder hears a command and the samples with different delays, so
its change point is looked for from :data:`UNSTAMPED_WINDOW_NS` before that. Change points are
consumed in order, and a command matches only the *first* unconsumed change point from its
(earliest) time on, so a renewal never takes a later change back to its own value.

Spring lock changes and safety events are known only from the state and status streams: they are
applied at the stamp of the first message that shows them (up to one state period, or one chunk
of the node, after the fact). A claim is replayed with a lease that never lapses and released
where the status shows it ended, so commands are admitted or rejected as the node did (the claim
service itself is not in a bag; without claims the interlock admits every controller). The
instants at which the status shows the watchdog or an emergency stop starting are kept as
``Schedule.checks``: the replay checks the interlock there (rollwing_ros.shadow_replay.run).

At one instant the events come first (a state or status shows what happened before the commands
of that instant), then the commands by sequence; a controller's commands are never reordered (a
renewal that fell back to its stamp is not placed before the change sent just before it), so the
interlock's sequence accounting sees them as sent.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from rollwing_ros.bag.columns import Recording, Stream

TUNNEL, SURFACES, SPRING = "tunnel", "surfaces", "spring"
CLAIM, RELEASE, ESTOP, RESET = "claim", "release", "estop", "reset"
KINDS = (TUNNEL, SURFACES, SPRING, CLAIM, RELEASE, ESTOP, RESET)
#: Lease (s) of a claim replayed from /safety/status: it is released where the bag shows it
#: ended, never lapses by itself.
REPLAYED_CLAIM_LEASE = 1e9
NS = 1_000_000_000
#: How far before its log time on the bag's clock an unstamped command may have been applied
#: (the recorder hears a command and the R30A samples with different delays), ns.
UNSTAMPED_WINDOW_NS = NS // 2


@dataclass(frozen=True)
class Command:
    """One input to the twin at sim time ``time`` (s, no origin).

    ``values``: tunnel ``(setpoint m/s,)``; surfaces ``(eta_te, eta_le)`` rad; spring
    ``(locked,)``; claim ``(interface, lease s)``; release ``(interface,)``; estop ``(reason,)``;
    reset ``()``. ``stamp``: the header stamp (sim s) the command carried, when it differs from
    its application time (written into a bag as the command's stamp).
    """

    time: float
    kind: str
    values: tuple[Any, ...]
    controller: str = ""
    sequence: int = 0
    stamp: float | None = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"command kind {self.kind!r}: one of {', '.join(KINDS)}")
        if not (self.time == self.time and abs(self.time) < float("inf")):
            raise ValueError(f"command time {self.time} is not finite")


def plateau_commands(
    speeds: list[float] | tuple[float, ...],
    dwell: float,
    eta_te: float,
    eta_le: float,
    renew: float = 0.5,
    controller: str = "plateau",
    start: float = 0.0,
    stop: bool = True,
) -> list[Command]:
    """A plateau schedule: one tunnel setpoint per speed, held ``dwell`` s of sim time each from
    ``start``, re-sent every ``renew`` s so that the command lease (twin.safety.command_timeout,
    2 s by default) never lapses; the surfaces set at ``start`` and renewed likewise; with
    ``stop``, a setpoint of 0 (run down) at the end, ``start + len(speeds) * dwell``.

    One controller name and one sequence count over both interfaces, as a controller sends them
    (the interlock counts a gap in a controller's sequence as commands dropped).
    """
    if not (dwell > 0.0 and renew > 0.0):
        raise ValueError(f"dwell and renew must be positive (got {dwell}, {renew})")
    out: list[Command] = []
    seq = 0

    def add(t: float, kind: str, values: tuple[float, ...]) -> None:
        nonlocal seq
        seq += 1
        out.append(Command(round(t, 9), kind, values, controller, seq))

    per = max(1, int(np.ceil(dwell / renew - 1e-9)))
    for k, u in enumerate(speeds):
        t0 = start + k * dwell
        for j in range(per):
            t = t0 + j * renew
            add(t, TUNNEL, (float(u),))
            add(t, SURFACES, (float(eta_te), float(eta_le)))
    if stop:
        add(start + len(speeds) * dwell, TUNNEL, (0.0,))
    return out


# ------------------------------------------------------------------ from a recording
@dataclass
class KindCount:
    """What became of one kind of recorded command on its way to the schedule."""

    total: int = 0
    at_change_point: int = 0
    fell_back: int = 0
    unstamped: int = 0

    def as_dict(self) -> dict[str, int]:
        return {
            "total": self.total,
            "at_change_point": self.at_change_point,
            "fell_back": self.fell_back,
            "unstamped": self.unstamped,
        }


@dataclass
class Schedule:
    """The recorded commands with their application times, sorted by time (stable)."""

    commands: list[Command]
    counts: dict[str, KindCount] = field(default_factory=dict)
    #: Spring lock changes and safety events replayed, by kind.
    events: dict[str, int] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    #: Sim times (s) at which the recorded interlock found a lapsed lease or a trip (see
    #: rollwing_ros.shadow_replay.run.LockStep.run, ``checks``).
    checks: list[float] = field(default_factory=list)


def change_points(stamp_ns: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Stamps (ns) and values (rows) of the state messages whose value differs from the
    previous message's (``values``: shape (n,) or (n, k))."""
    if values.shape[0] < 2:
        width = int(np.prod(values.shape[1:])) if values.ndim > 1 else 1
        return np.zeros(0, dtype=np.int64), np.zeros((0, width))
    v = values.reshape(values.shape[0], -1)
    idx = np.nonzero(np.any(v[1:] != v[:-1], axis=1))[0] + 1
    return stamp_ns[idx], v[idx]


def _log_to_stamp(rec: Recording) -> tuple[np.ndarray, np.ndarray] | None:
    """(log ns, stamp ns) of a dense stream, log times made non-decreasing, for mapping the
    log time of an unstamped command onto the bag's stamps."""
    for topic in ("/r30a", "/tunnel/state", "/wing/state"):
        s = rec.stream(topic)
        if len(s) >= 2:
            order = np.argsort(s.log_ns, kind="stable")
            return s.log_ns[order], s.stamp_ns[order]
    return None


def _nominal_ns(log_ns: int, msg: Any, span: tuple[int, int], mapping: Any) -> tuple[int, bool]:
    """The command's header stamp (ns), or for an unstamped one its log time on the bag's clock;
    and whether it was unstamped. Unstamped: off the bag's clock by more than a minute, or 0 where
    the log time says otherwise (an own-clock bag starts at 0, so a 0 may be a true stamp)."""
    st = msg.header.stamp
    ns = int(st.sec) * NS + int(st.nanosec)
    if ns > 0 and span[0] - 60 * NS <= ns <= span[1] + 60 * NS:
        return ns, False
    if mapping is None:
        return max(ns, span[0]), True
    logs, stamps = mapping
    x = (logs - logs[0]).astype(float)
    mapped = int(
        stamps[0] + round(float(np.interp(float(log_ns - logs[0]), x, stamps - stamps[0])))
    )
    if ns == 0 and span[0] <= 60 * NS and log_ns <= logs[0] + NS // 1000:
        return 0, False  # an own-clock bag's command at t = 0, logged before its first sample
    return mapped, True


def _match(
    kind: str,
    items: list[tuple[int, Any]],
    values_of: Any,
    cp_ns: np.ndarray,
    cp_values: np.ndarray,
    use_change_points: bool,
    span: tuple[int, int],
    mapping: Any,
    origin_ns: int,
) -> tuple[list[Command], KindCount]:
    count = KindCount()
    out: list[Command] = []
    cursor = 0
    last_ns = -(2**62)
    for log_ns, msg in items:
        count.total += 1
        nominal, unstamped = _nominal_ns(log_ns, msg, span, mapping)
        count.unstamped += unstamped
        value = values_of(msg)
        applied = None
        if use_change_points:
            lo = nominal - (UNSTAMPED_WINDOW_NS if unstamped else 0)
            while cursor < cp_ns.shape[0] and cp_ns[cursor] < lo:
                cursor += 1
            if cursor < cp_ns.shape[0] and tuple(cp_values[cursor].tolist()) == value:
                applied = int(cp_ns[cursor])
                cursor += 1
        if applied is None:
            applied = nominal
            count.fell_back += 1
        else:
            count.at_change_point += 1
        applied = max(applied, last_ns)
        last_ns = applied
        out.append(
            Command(
                (applied - origin_ns) / NS,
                kind,
                value,
                str(getattr(msg, "controller", "") or ""),
                int(getattr(msg, "sequence", 0) or 0),
                stamp=(nominal - origin_ns) / NS,
            )
        )
    return out, count


def _spring_events(wing: Stream, origin_ns: int) -> list[Command]:
    if len(wing) < 2:
        return []
    cp_ns, cp_v = change_points(wing.stamp_ns, wing["spring_locked"].astype(bool))
    return [
        Command((int(t) - origin_ns) / NS, SPRING, (bool(v[0]),))
        for t, v in zip(cp_ns, cp_v, strict=True)
    ]


def _safety_events(
    statuses: list[tuple[int, Any]], origin_ns: int
) -> tuple[list[Command], list[float]]:
    """Claims taken and released, emergency stops and resets, where /safety/status shows them;
    and the times the interlock went into the watchdog or the emergency stop by itself."""
    out: list[Command] = []
    checks: list[float] = []
    owners = {TUNNEL: "", SURFACES: ""}
    estop = False
    state = 0
    for _, m in sorted(statuses, key=lambda x: _stamp_ns(x[1])):
        t = (_stamp_ns(m) - origin_ns) / NS
        if int(m.state) != state and int(m.state) in (1, 2):
            checks.append(t)
        state = int(m.state)
        for iface, now in ((TUNNEL, m.tunnel_owner), (SURFACES, m.surfaces_owner)):
            was = owners[iface]
            if now != was:
                if was:
                    out.append(Command(t, RELEASE, (iface,), was))
                if now:
                    out.append(Command(t, CLAIM, (iface, REPLAYED_CLAIM_LEASE), now))
                owners[iface] = now
        stopped = int(m.state) == 2
        if stopped and not estop:
            out.append(Command(t, ESTOP, (str(m.reason) or "emergency stop (from the bag)",)))
        elif estop and not stopped:
            out.append(Command(t, RESET, ()))
        estop = stopped
    return out, checks


def _stamp_ns(msg: Any) -> int:
    st = msg.header.stamp
    return int(st.sec) * NS + int(st.nanosec)


def _in_order(events: list[Command], sent: list[Command]) -> list[Command]:
    """Events and commands in the order the twin takes them: by time; at one time the events
    first (a status or state shows what happened before the commands of that instant), then the
    commands by sequence. A command is never placed before an earlier one of its controller
    (a renewal that fell back to its stamp goes no earlier than the change applied before it: it
    reached the twin after it), so the interlock's sequence accounting sees the order sent."""
    last: dict[str, float] = {}
    ordered: list[Command] = []
    for c in sorted(sent, key=lambda c: (c.controller, c.sequence)) if sent else []:
        if c.controller and c.sequence > 0:
            t = max(c.time, last.get(c.controller, c.time))
            last[c.controller] = t
            if t != c.time:
                c = replace(c, time=t)
        ordered.append(c)
    keyed = [(c.time, 0, 0, i, c) for i, c in enumerate(events)]
    keyed += [(c.time, 1, c.sequence, i, c) for i, c in enumerate(ordered)]
    return [k[-1] for k in sorted(keyed, key=lambda k: k[:4])]


def schedule_from(rec: Recording, origin_ns: int, use_change_points: bool) -> Schedule:
    """Every command of ``rec`` with its application time (see the module docstring)."""
    tunnel, wing = rec.stream("/tunnel/state"), rec.stream("/wing/state")
    dense = [s for s in (rec.stream("/r30a"), tunnel, wing) if len(s)]
    span = (
        (min(int(s.stamp_ns[0]) for s in dense), max(int(s.stamp_ns[-1]) for s in dense))
        if dense
        else (origin_ns, origin_ns)
    )
    mapping = _log_to_stamp(rec)
    t_cp, t_cv = change_points(tunnel.stamp_ns, tunnel["airspeed_setpoint"])
    w_vals = np.column_stack([wing["eta_te"], wing["eta_le"]]) if len(wing) else np.zeros((0, 2))
    w_cp, w_cv = change_points(wing.stamp_ns, w_vals)
    tun, tc = _match(
        TUNNEL,
        rec.topic("/tunnel/command"),
        lambda m: (float(m.airspeed_setpoint),),
        t_cp,
        t_cv,
        use_change_points,
        span,
        mapping,
        origin_ns,
    )
    sur, sc = _match(
        SURFACES,
        rec.topic("/surfaces/command"),
        lambda m: (float(m.eta_te), float(m.eta_le)),
        w_cp,
        w_cv,
        use_change_points,
        span,
        mapping,
        origin_ns,
    )
    spring = _spring_events(wing, origin_ns)
    safety, checks = _safety_events(rec.topic("/safety/status"), origin_ns)
    merged = _in_order([*spring, *safety], [*tun, *sur])
    events: dict[str, int] = {}
    for c in (*spring, *safety):
        events[c.kind] = events.get(c.kind, 0) + 1
    notes = []
    if tc.unstamped or sc.unstamped:
        notes.append(
            f"{tc.unstamped + sc.unstamped} commands carry no stamp: placed at their log time "
            "on the bag's clock (through the R30A stream's log times)"
        )
    if not use_change_points and (tc.total or sc.total):
        notes.append(
            "no /rig/description: the commands are applied at their own stamps (a bag from a "
            "node that publishes state at once on a change is placed exactly)"
        )
    return Schedule(merged, {TUNNEL: tc, SURFACES: sc}, events, notes, checks)
