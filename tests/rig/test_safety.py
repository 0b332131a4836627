"""The interlock chain around the rig (no ROS): watchdog, emergency stop, trips, hard limits,
claims and the account of every command."""

from __future__ import annotations

import contextlib
import math
from dataclasses import replace

import pytest

from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.rig.rig import CommandRejected, Rig
from rollwing_ros.rig.safety import (
    MAX_CONTROLLERS,
    MAX_GAPS,
    STATE_ESTOP,
    STATE_OK,
    STATE_WATCHDOG,
    SURFACES,
    TUNNEL,
    Interlock,
    SequenceGaps,
    in_sender_order,
)
from rollwing_ros.rig.twin_config import SafetyConfig, twin_from_dict


class WallClock:
    """A wall clock the test moves by hand."""

    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


@pytest.fixture(scope="module")
def configs():
    cfg = load_config("experimental_rig")
    twin = twin_from_dict(cfg.extra.get("twin"))
    return cfg, replace(twin, tunnel=replace(twin.tunnel, max_rate=10.0, time_constant=0.2))


def make(configs, max_rate: float = 10.0, **safety: float) -> tuple[Interlock, WallClock]:
    cfg, twin = configs
    twin = replace(twin, tunnel=replace(twin.tunnel, max_rate=max_rate))
    wall = WallClock()
    return Interlock(Rig(cfg, twin), SafetyConfig(**safety), wall), wall


def run(lock: Interlock, wall: WallClock, seconds: float, scale: float = 1.0) -> None:
    """Advance the rig by ``seconds`` of sim time in 20 ms chunks, wall time at 1/scale of it."""
    for _ in range(round(seconds / 0.02)):
        lock.advance(0.02)
        wall.t += 0.02 / scale


def test_a_stale_tunnel_command_runs_the_tunnel_down_and_the_surfaces_to_neutral(configs) -> None:
    lock, wall = make(configs, command_timeout=2.0)
    lock.command_tunnel(15.0, "ctl", 1)
    lock.command_surfaces(0.05, 0.0, "ctl", 2)
    run(lock, wall, 1.9)
    assert lock.state == STATE_OK and lock.rig.state().airspeed_setpoint == 15.0
    run(lock, wall, 0.2)
    s = lock.rig.state()
    assert lock.state == STATE_WATCHDOG and "tunnel or surfaces" in lock.reason
    assert s.airspeed_setpoint == 0.0 and s.eta_te == 0.0
    assert lock.accounts.watchdog_events == 1
    run(lock, wall, 3.0)  # 15 m/s at 10 m/s^2 and a 0.2 s lag
    assert lock.rig.state().airspeed < 0.1
    levels = [lv for lv, _ in lock.take_events()]
    assert levels == ["warning"]
    lock.command_tunnel(5.0, "ctl", 3)  # a fresh command: back in service
    assert lock.state == STATE_OK


def test_a_fresh_command_within_the_lease_keeps_the_tunnel_running(configs) -> None:
    lock, wall = make(configs, command_timeout=2.0)
    for k in range(10):
        lock.command_tunnel(15.0, "ctl", k + 1)
        run(lock, wall, 1.0)
    assert lock.state == STATE_OK and lock.accounts.watchdog_events == 0


def test_faster_than_real_time_a_lease_also_needs_wall_time(configs) -> None:
    lock, wall = make(configs, command_timeout=2.0, wall_grace=1.0)
    lock.command_tunnel(15.0)
    run(lock, wall, 5.0, scale=50.0)  # 5 s of sim in 0.1 s of wall: a stall, not a death
    assert lock.state == STATE_OK
    run(lock, wall, 50.0, scale=50.0)  # 1 s of wall more
    assert lock.state == STATE_WATCHDOG


def test_the_watchdog_can_be_disabled_and_neutral_commands_hold_no_lease(configs) -> None:
    lock, wall = make(configs, command_timeout=0.0)
    lock.command_tunnel(15.0)
    run(lock, wall, 5.0)
    assert lock.state == STATE_OK
    lock2, wall2 = make(configs)
    lock2.command_tunnel(0.0)
    lock2.command_surfaces(0.0, 0.0)
    run(lock2, wall2, 5.0)
    assert lock2.state == STATE_OK and lock2.accounts.watchdog_events == 0


def test_emergency_stop_latches_runs_down_and_needs_a_reset_at_rest(configs) -> None:
    lock, wall = make(configs, max_rate=1.0, command_timeout=0.0, estop_deceleration=5.0)
    lock.command_tunnel(8.0)
    lock.command_surfaces(0.05, 0.02)
    run(lock, wall, 9.0)
    lock.emergency_stop("operator")
    assert lock.state == STATE_ESTOP and lock.rig.state().eta_te == 0.0
    with pytest.raises(CommandRejected, match="emergency stop"):
        lock.command_tunnel(10.0)
    ok, why = lock.reset()
    assert not ok and "still running down" in why
    u0 = lock.rig.state().airspeed
    run(lock, wall, 1.0)
    assert u0 - lock.rig.state().airspeed == pytest.approx(5.0, abs=0.6)  # the estop rate
    run(lock, wall, 2.0)
    assert lock.reset() == (True, "emergency stop reset: nothing restarts; claim again to command")
    assert lock.rig.twin.tunnel.max_rate == 1.0  # normal dynamics back
    assert lock.claim("op", (TUNNEL,))[0]
    lock.command_tunnel(10.0, "op")
    assert lock.state == STATE_OK and lock.accounts.emergency_stops == 1
    assert lock.accounts.rejected == 1


def test_resetting_a_stop_restarts_nothing(configs) -> None:
    """ISO 13850 / IEC 60204-1: the reset of an emergency stop does not restart the machine; a
    new start command after the reset does. A controller that kept sending through the stop is
    not obeyed after the reset, neither with its old name nor anonymously, until it claims in
    the new epoch; a claim during the stop is refused."""
    lock, wall = make(configs, command_timeout=2.0, estop_deceleration=10.0)
    lock.command_tunnel(5.0)  # epoch 0: an anonymous command is taken, as before any stop
    assert lock.epoch == 0 and lock.claim("holder", (TUNNEL,))[0]
    lock.command_tunnel(20.0, "holder", 1)
    run(lock, wall, 1.0)
    lock.emergency_stop("operator")
    assert lock.epoch == 1 and lock.owner(TUNNEL) == ""  # the stop ended the claim
    ok, why = lock.claim("holder", (TUNNEL,))
    assert not ok and "no claim while it is latched" in why
    for k in range(2, 12):  # the holder keeps sending through the stop: rejected
        with pytest.raises(CommandRejected, match="emergency stop"):
            lock.command_tunnel(20.0, "holder", k)
        run(lock, wall, 0.5)
    assert lock.rig.state().airspeed < lock.config.reset_speed
    assert lock.reset()[0] and lock.epoch == 2
    for controller, seq in (("holder", 12), ("", 0)):
        with pytest.raises(CommandRejected, match="claim the tunnel again"):
            lock.command_tunnel(20.0, controller, seq)
    with pytest.raises(CommandRejected, match="not claimed the surfaces since"):
        lock.command_surfaces(0.05, 0.0, "holder", 13)
    run(lock, wall, 1.0)
    assert lock.rig.state().airspeed_setpoint == 0.0 and lock.rig.state().airspeed < 0.05
    assert lock.claim("holder", (TUNNEL,))[0]  # a new claim, then a new start command
    lock.command_tunnel(20.0, "holder", 14)
    assert lock.rig.state().airspeed_setpoint == 20.0
    with pytest.raises(CommandRejected, match="claimed by 'holder'"):
        lock.command_tunnel(3.0, "other", 1)
    assert lock.release("holder", (TUNNEL,))[0]
    lock.command_tunnel(0.0, "holder", 15)  # claimed in this epoch: released, still its own
    with pytest.raises(CommandRejected, match="'other' has not claimed the tunnel"):
        lock.command_tunnel(3.0, "other", 2)
    a = lock.accounts
    assert a.dropped == 0 and a.applied + a.rejected == 19  # holder 15, other 2, anonymous 2


def test_a_trip_voids_the_claims_like_a_stop(configs) -> None:
    lock, wall = make(configs, command_timeout=0.0, trip_roll_rate=1.0)
    assert lock.claim("sweep", (TUNNEL, SURFACES))[0]
    lock.command_tunnel(20.0, "sweep", 1)
    run(lock, wall, 10.0)
    assert lock.state == STATE_ESTOP and lock.accounts.trips == 1 and lock.epoch == 1
    run(lock, wall, 10.0)
    assert lock.reset()[0] and lock.epoch == 2
    with pytest.raises(CommandRejected, match="claim the tunnel again"):
        lock.command_tunnel(20.0, "sweep", 2)


@pytest.mark.parametrize(
    "safety,command,match",
    [
        ({"trip_roll_rate": 1.0}, 20.0, "roll rate"),
        ({"trip_twist": 0.01}, 20.0, "twist"),
    ],
)
def test_trips_stop_the_tunnel_by_themselves(configs, safety, command, match) -> None:
    lock, wall = make(configs, command_timeout=0.0, **safety)
    lock.command_tunnel(command)
    run(lock, wall, 10.0)
    assert lock.state == STATE_ESTOP and match in lock.reason and lock.accounts.trips == 1
    assert lock.rig.state().airspeed_setpoint == 0.0
    assert any(lv == "error" and match in text for lv, text in lock.take_events())


def test_divergence_trips_and_the_rig_recovers_as_the_air_slows(configs) -> None:
    cfg, twin = configs
    # a soft spring that diverges at 14 m/s: lambda = rho U^2 c^3 / K reaches lambda_D there
    lam_d = Rig(cfg, twin).lambda_divergence[0]
    soft = cfg.with_(torsional_stiffness=cfg.dynamic_pressure_scale(14.0) / lam_d)
    wall = WallClock()
    lock = Interlock(Rig(soft, twin), SafetyConfig(command_timeout=0.0, trip_twist=3.0), wall)
    lock.command_tunnel(18.0)
    run(lock, wall, 6.0)
    assert lock.state == STATE_ESTOP and "divergence" in lock.reason
    run(lock, wall, 10.0)
    s = lock.rig.state()
    assert s.airspeed < 0.5 and all(math.isfinite(v) for v in (s.twist, s.roll_rate))
    assert lock.reset()[0]


def test_limits_may_only_be_lowered_at_run_time(configs) -> None:
    lock, _ = make(configs)
    with pytest.raises(CommandRejected, match="only lower"):
        lock.set_max_speed(100.0)
    lock.set_max_speed(30.0)
    with pytest.raises(CommandRejected, match="above the tunnel"):
        lock.command_tunnel(35.0)
    with pytest.raises(CommandRejected, match="only lower"):
        lock.set_max_deflection(1.0)
    lock.command_surfaces(0.1, -0.1)
    lock.set_max_deflection(0.05)  # the surfaces come within the new limit
    s = lock.rig.state()
    assert (s.eta_te, s.eta_le) == (0.05, -0.05)


def test_a_claimed_interface_takes_only_its_owners_commands(configs) -> None:
    lock, _ = make(configs, command_timeout=2.0)
    assert lock.claim("sweep", (TUNNEL,))[0]
    ok, why = lock.claim("other", (TUNNEL, SURFACES))
    assert not ok and "claimed by 'sweep'" in why
    with pytest.raises(CommandRejected, match="claimed by 'sweep', not by 'other'"):
        lock.command_tunnel(10.0, "other")
    with pytest.raises(CommandRejected, match="anonymous"):
        lock.command_tunnel(10.0)
    lock.command_tunnel(10.0, "sweep")
    lock.command_surfaces(0.02, 0.0, "other")  # the surfaces are not claimed
    assert lock.owner(TUNNEL) == "sweep" and lock.owner(SURFACES) == ""
    assert lock.release("sweep", (TUNNEL,))[0]
    lock.command_tunnel(12.0, "other")
    assert lock.accounts.rejected == 2 and lock.accounts.applied == 3


def test_a_claim_lapses_when_its_owner_goes_quiet(configs) -> None:
    lock, wall = make(configs, command_timeout=2.0)
    lock.claim("sweep", (TUNNEL,), lease=1.0)
    run(lock, wall, 1.5)
    assert lock.owner(TUNNEL) == ""
    assert any("lapsed" in text for _, text in lock.take_events())


def test_every_command_is_accounted_for(configs) -> None:
    lock, _ = make(configs)
    lost = 0
    for k in range(1, 1001):
        if k % 7 == 0:
            lost += 1  # lost on the way: the interlock sees a gap in the numbers
            continue
        with contextlib.suppress(CommandRejected):
            lock.command_tunnel(50.0 if k % 2 else 10.0, "burst", k)  # 50 m/s: beyond the top
    a = lock.accounts
    assert a.dropped == lost == 142
    assert a.applied + a.rejected + a.dropped == 1000
    assert a.rejected == 429  # the odd numbers not lost


def test_commands_interleaved_over_two_topics_are_not_counted_dropped(configs) -> None:
    """One count over both topics, as the sweep numbers them: a surface command that arrives
    after the tunnel command sent after it fills its gap again (before: counted dropped)."""
    lock, _ = make(configs, command_timeout=0.0)
    assert lock.claim("sweep", (TUNNEL, SURFACES), first_sequence=1)[0]
    sent = 0
    for k in range(1, 401, 2):
        sent += 2
        lock.command_tunnel(5.0, "sweep", k + 1)  # the later one first (another DDS stream)
        assert lock.accounts.dropped == 1  # k is missing, for now
        lock.command_surfaces(0.01, 0.0, "sweep", k)
        assert lock.accounts.dropped == 0
    a = lock.accounts
    assert (a.applied, a.rejected, a.dropped) == (sent, 0, 0)


def test_a_claim_announces_the_first_number_so_a_loss_before_it_counts(configs) -> None:
    lock, _ = make(configs, command_timeout=0.0)
    assert lock.claim("burst", (TUNNEL,), first_sequence=1)[0]
    for k in range(3, 11):  # 1 and 2 lost before the first that arrives (before: uncounted)
        lock.command_tunnel(5.0, "burst", k)
    a = lock.accounts
    assert (a.applied, a.dropped) == (8, 2) and a.applied + a.rejected + a.dropped == 10
    # a repeat or a number from before the count changes nothing; a re-claim further on opens
    # the numbers between as missing until they come
    lock.command_tunnel(5.0, "burst", 10)
    assert lock.claim("burst", (TUNNEL,), first_sequence=13)[0]
    assert lock.accounts.dropped == 4
    lock.command_tunnel(5.0, "burst", 12)
    assert lock.accounts.dropped == 3


def test_the_sequence_record_is_bounded() -> None:
    seq = SequenceGaps()
    assert seq.see(1) == 0
    n = 1
    for _ in range(10 * MAX_GAPS):
        n += 2
        assert seq.see(n) == 1  # one missing each time
    assert len(seq.gaps) == MAX_GAPS and seq.missing() == MAX_GAPS
    assert seq.see(n - 1) == -1 and seq.see(2) == 0  # a closed gap is not reopened
    assert seq.see(10**12) == 10**12 - n - 1 and len(seq.gaps) <= MAX_GAPS


def test_the_interlock_keeps_a_bounded_number_of_controllers(configs) -> None:
    lock, _ = make(configs, command_timeout=0.0)
    for k in range(3 * MAX_CONTROLLERS):
        lock.command_tunnel(1.0, f"c{k}", 1)
    assert len(lock._sequences) == MAX_CONTROLLERS


def test_a_controllers_commands_are_served_in_its_order() -> None:
    taken = [("a", 2), ("b", 1), ("", 0), ("a", 4), ("a", 1), ("a", 3), ("b", 0)]
    assert in_sender_order(taken, lambda c: c) == [
        ("a", 1),
        ("b", 1),
        ("", 0),
        ("a", 2),
        ("a", 3),
        ("a", 4),
        ("b", 0),
    ]


def test_bad_settings_are_refused() -> None:
    with pytest.raises(ValueError, match="trip_twist"):
        SafetyConfig(trip_twist=0.0)
    with pytest.raises(ValueError, match="command_timeout"):
        SafetyConfig(command_timeout=math.nan)


def test_the_version_counts_changes_a_reporter_must_publish(configs) -> None:
    lock, wall = make(configs, command_timeout=0.0)
    v0 = lock.version
    lock.command_tunnel(5.0)
    run(lock, wall, 0.1)
    assert lock.version == v0  # a command taken, nothing else: no change to report at once
    lock.claim("ctl", (TUNNEL,))
    lock.set_max_speed(30.0)
    assert lock.version == v0 + 2
    lock.emergency_stop("test")
    assert lock.version > v0 + 2 and lock.rig.watched()[3] == lock.rig.state().airspeed
