"""Application times of recorded commands (rollwing_ros.shadow_replay.commands)."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from rollwing_ros.bag.columns import Recording, Stream
from rollwing_ros.shadow_replay.commands import Command, _in_order, change_points, schedule_from

NS = 1_000_000_000


def tunnel_command(stamp: float, value: float, seq: int = 0, controller: str = "c") -> Any:
    sec = int(stamp)
    st = SimpleNamespace(sec=sec, nanosec=round((stamp - sec) * 1e9))
    return SimpleNamespace(
        header=SimpleNamespace(stamp=st),
        airspeed_setpoint=value,
        controller=controller,
        sequence=seq,
    )


def recording(states: list[tuple[float, float]], commands: list[Any]) -> Recording:
    t = np.array([s for s, _ in states])
    ns = np.round(t * NS).astype(np.int64)
    tunnel = Stream(
        ns, ns.copy(), {"airspeed": t * 0.0, "airspeed_setpoint": np.array([v for _, v in states])}
    )
    r30a = Stream(ns, ns.copy(), {"roll_rate": t * 0.0})
    msgs = {
        "/tunnel/command": [
            (round(c.header.stamp.sec * NS + c.header.stamp.nanosec), c) for c in commands
        ]
    }
    return Recording(Path("x"), {"/tunnel/state": tunnel, "/r30a": r30a}, msgs)


def test_change_points() -> None:
    ns = np.array([0, 10, 20, 30, 40])
    t, v = change_points(ns, np.array([0.0, 0.0, 5.0, 5.0, 0.0]))
    assert t.tolist() == [20, 40] and v[:, 0].tolist() == [5.0, 0.0]


def test_a_command_takes_the_first_change_point_at_or_after_its_stamp() -> None:
    # setpoint 10 applied at 1.003 (commanded at 1.000), renewed at 1.5 (no change), 12 at 2.0
    # applied at 2.004, back to 10 at 3.0 applied at 3.002
    states = [
        (0.5, 0.0),
        (1.0, 0.0),
        (1.003, 10.0),
        (1.5, 10.0),
        (2.0, 10.0),
        (2.004, 12.0),
        (2.5, 12.0),
        (3.0, 12.0),
        (3.002, 10.0),
        (3.5, 10.0),
    ]
    cmds = [
        tunnel_command(1.0, 10.0, 1),
        tunnel_command(1.5, 10.0, 2),
        tunnel_command(2.0, 12.0, 3),
        tunnel_command(3.0, 10.0, 4),
    ]
    sch = schedule_from(recording(states, cmds), 0, use_change_points=True)
    times = [c.time for c in sch.commands]
    # the renewal at 1.5 does not take the later change back to 10 at 3.002
    assert times == [1.003, 1.5, 2.004, 3.002]
    assert sch.counts["tunnel"].at_change_point == 3 and sch.counts["tunnel"].fell_back == 1
    assert [c.stamp for c in sch.commands] == [1.0, 1.5, 2.0, 3.0]
    # without change points (an old bag): the stamps
    old = schedule_from(recording(states, cmds), 0, use_change_points=False)
    assert [c.time for c in old.commands] == [1.0, 1.5, 2.0, 3.0]


def test_a_rejected_command_falls_back_to_its_stamp() -> None:
    states = [(0.5, 0.0), (1.0, 0.0), (1.5, 0.0)]
    sch = schedule_from(recording(states, [tunnel_command(1.0, 99.0, 1)]), 0, True)
    assert [c.time for c in sch.commands] == [1.0]
    assert sch.counts["tunnel"].fell_back == 1


def test_a_controllers_commands_keep_their_order() -> None:
    """A renewal that fell back to its stamp is not taken before the change its controller sent
    just before it (applied a step later), so the interlock sees no gap in the sequence."""
    a = Command(2.004, "tunnel", (12.0,), "c", 3)
    b = Command(2.0, "surfaces", (0.1, 0.0), "c", 4)
    ev = Command(2.004, "spring", (True,))
    out = _in_order([ev], [a, b])
    assert [(c.kind, c.time) for c in out] == [
        ("spring", 2.004),
        ("tunnel", 2.004),
        ("surfaces", 2.004),
    ]


def test_unstamped_commands_are_placed_at_their_log_time() -> None:
    states = [(0.5, 0.0), (1.0, 0.0), (1.003, 10.0), (1.5, 10.0)]
    rec = recording(states, [])
    # log times: the R30A stream's log times are its stamps here; the command was logged at
    # 1.004 s, a ms after it was applied: its change point is still found
    cmd = tunnel_command(0.0, 10.0, 1)
    rec.messages["/tunnel/command"] = [(int(1.004 * NS), cmd)]
    sch = schedule_from(rec, 0, use_change_points=True)
    assert sch.counts["tunnel"].unstamped == 1
    assert [c.time for c in sch.commands] == [1.003]


def test_spring_and_safety_events_come_from_the_streams() -> None:
    states = [(0.5, 0.0), (1.0, 0.0), (1.5, 0.0)]
    rec = recording(states, [])
    ns = np.round(np.array([0.5, 1.0, 1.5, 2.0]) * NS).astype(np.int64)
    zeros = np.zeros(4)
    rec.streams["/wing/state"] = Stream(
        ns,
        ns.copy(),
        {"spring_locked": np.array([0.0, 0.0, 1.0, 1.0]), "eta_te": zeros, "eta_le": zeros},
    )

    def status(t: float, state: int, owner: str = "", reason: str = "") -> tuple[int, Any]:
        stamp = SimpleNamespace(sec=int(t), nanosec=round((t - int(t)) * 1e9))
        m = SimpleNamespace(
            header=SimpleNamespace(stamp=stamp),
            state=state,
            tunnel_owner=owner,
            surfaces_owner="",
            reason=reason,
        )
        return round(t * NS), m

    rec.messages["/safety/status"] = [
        status(0.2, 0),
        status(0.7, 0, "sweep"),
        status(1.2, 1, "sweep", "no fresh tunnel command"),
        status(1.3, 0, "sweep"),
        status(1.6, 2, "", "trip: roll rate"),
        status(1.9, 0),
    ]
    sch = schedule_from(rec, 0, True)
    kinds = [(c.kind, c.time, c.values, c.controller) for c in sch.commands]
    assert kinds == [
        ("claim", 0.7, ("tunnel", 1e9), "sweep"),
        ("spring", 1.5, (True,), ""),
        ("release", 1.6, ("tunnel",), "sweep"),
        ("estop", 1.6, ("trip: roll rate",), ""),
        ("reset", 1.9, (), ""),
    ]
    assert sch.checks == [1.2, 1.6]  # the watchdog and the emergency stop began there
    assert sch.events == {"spring": 1, "claim": 1, "release": 1, "estop": 1, "reset": 1}
