"""The sweep's state machine against a simple rig written here (no ROS, no physics)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from rollwing_ros.sweep.profile import SettleRule, load_profile
from rollwing_ros.sweep.sequencer import (
    KEEPALIVE,
    Claim,
    Finished,
    LockSpring,
    SetAirspeed,
    SetSurfaces,
    Status,
    SweepSequencer,
    is_steady,
)
from rollwing_ros.sweep.summary import FALLING, RISING

PROFILE = "up: [4, 8, 12]\ndown: [10, 6]\nsettle: {window: 1.0, dwell: 0.5, max_wait: 10.0}\n"


def roll_rate(u: float) -> float:
    """A wing stuck below 7 m/s and rolling at 0.1 U above it (rad/s)."""
    return 0.0 if u < 7.0 else 0.1 * u


def run(tmp_path: Path, take_setpoints: bool = True, dt: float = 0.01, t_end: float = 200.0):
    p = tmp_path / "p.yaml"
    p.write_text(PROFILE)
    seq = SweepSequencer(load_profile(p))
    actions: list[object] = []
    held = 0.0  # the setpoint the tunnel holds; its airspeed follows at once
    for k in range(int(t_end / dt)):
        t = k * dt
        seq.tunnel_state(held)
        out = seq.sample(t, roll_rate(held), rig_listening=k >= 10)
        for a in out:
            if isinstance(a, SetAirspeed) and take_setpoints:
                held = a.airspeed
        actions += out
        if seq.done:
            break
    return seq, actions


def test_waits_for_the_rig_then_claims_sets_surfaces_spring_and_the_first_speed(
    tmp_path: Path,
) -> None:
    _, actions = run(tmp_path)
    first = actions[:5]
    assert first[0] == Claim(surfaces=True)
    assert isinstance(first[1], SetSurfaces) and first[1].eta_te == pytest.approx(math.radians(5))
    assert first[2] == LockSpring(False)
    assert first[3] == SetAirspeed(4.0)
    assert isinstance(first[4], Status) and first[4].time == pytest.approx(0.1)


def test_one_steady_point_per_speed_rising_then_falling(tmp_path: Path) -> None:
    seq, actions = run(tmp_path)
    assert [p.airspeed for p in seq.results] == [4.0, 8.0, 12.0, 10.0, 6.0]
    assert [p.branch for p in seq.results] == [RISING] * 3 + [FALLING] * 2
    assert [p.stuck for p in seq.results] == [True, False, False, False, True]
    assert [p.roll_rate for p in seq.results] == pytest.approx([0.0, 0.8, 1.2, 1.0, 0.0])
    assert all(p.steady for p in seq.results)
    (done,) = [a for a in actions if isinstance(a, Finished)]
    assert done.summary.start_speed == 8.0 and done.summary.stop_speed == 6.0
    # the end: tunnel off, surfaces neutral, the claim released, the result, a last status
    assert actions[-5:] == [
        SetAirspeed(0.0),
        SetSurfaces(0.0, 0.0),
        Claim(surfaces=True, release=True),
        done,
        seq.status(done.time, True),
    ]
    assert actions[-1].phase == "done"


def test_the_setpoint_is_sent_again_to_keep_its_lease(tmp_path: Path) -> None:
    """The tunnel's watchdog lets a command hold for a lease (2 s): while a point runs, the
    sequencer renews it every KEEPALIVE s of stamp time, whatever the phase."""
    _, actions = run(tmp_path)
    sends = [a for a in actions if isinstance(a, SetAirspeed) and a.airspeed == 12.0]
    assert len(sends) >= 3  # the point takes 1.5 s here (dwell 0.5 s, window 1 s)
    assert sum(isinstance(a, SetSurfaces) for a in actions) >= len(sends)


def test_a_setpoint_not_taken_is_sent_again(tmp_path: Path) -> None:
    seq, actions = run(tmp_path, take_setpoints=False, t_end=3.0)
    sent = [a for a in actions if isinstance(a, SetAirspeed)]
    # every KEEPALIVE of stamp time, each with the surfaces again
    assert len(sent) == 1 + int((3.0 - 0.1) / KEEPALIVE) and {a.airspeed for a in sent} == {4.0}
    assert sum(isinstance(a, SetSurfaces) for a in actions) == len(sent)
    assert seq.results == []


def test_a_point_that_never_settles_is_taken_after_max_wait_and_flagged(tmp_path: Path) -> None:
    p = tmp_path / "p.yaml"
    p.write_text(PROFILE)
    prof = load_profile(p)
    seq = SweepSequencer(replace(prof, settle=replace(prof.settle, max_wait=3.0)))
    rng = np.random.default_rng(1)
    t = 0.0
    while len(seq.results) < 1:
        u = seq.points[max(seq.index, 0)][1]
        seq.tunnel_state(u)
        seq.sample(t, float(rng.normal(0.0, 1.0)), rig_listening=True)
        t += 0.01
    assert not seq.results[0].steady and t == pytest.approx(3.0 + 0.01, abs=0.2)


@pytest.mark.parametrize(
    "rates,steady",
    [
        ([1.0] * 10, True),
        ([1.0 + 0.1 * (-1) ** k for k in range(10)], False),  # scatter 0.1 > 0.02
        ([1.0 + 0.001 * k for k in range(10)], False),  # drifting 0.1/s: 0.5 over the horizon
        ([1.0] * 3, False),  # too few samples
    ],
)
def test_steadiness_is_scatter_and_trend_within_tolerance(rates: list[float], steady: bool) -> None:
    rule = SettleRule()
    times = [0.01 * k for k in range(len(rates))]
    assert is_steady(times, rates, rule.tolerance, rule.horizon) is steady


def test_steadiness_judges_as_the_least_squares_fit_does() -> None:
    """The closed-form slope and scatter against numpy.polyfit and numpy.std on windows either
    side of both limits (rates at a 1 kHz R30A's stamps, far from the origin of stamp time)."""
    rule = SettleRule()
    rng = np.random.default_rng(5)
    agree = 0
    for _ in range(400):
        n = int(rng.integers(4, 600))
        times = list(1.0e5 + 1e-3 * np.arange(n) + rng.uniform(0, 1e-4, n))
        drift = rng.uniform(-2.0, 2.0) * rule.tolerance / rule.horizon
        scatter = rng.uniform(0.0, 2.0) * rule.tolerance
        rates = list(3.0 + drift * (np.array(times) - times[0]) + rng.normal(0, scatter, n))
        t = np.array(times) - times[0]
        slope = np.polyfit(t, rates, 1)[0]
        want = np.std(rates) <= rule.tolerance and abs(slope) * rule.horizon <= rule.tolerance
        assert is_steady(times, rates, rule.tolerance, rule.horizon) is bool(want)
        agree += bool(want)
    assert 40 < agree < 360  # (both answers well represented)


def _batched_run(tmp_path: Path, one_by_one: bool, seed: int = 7) -> list[object]:
    """A rig whose roll rate settles exponentially (time constant 0.3 s) with noise, its airspeed
    reaching the setpoint 1 s after a command, taken in batches of 1 to 400 samples at 200 Hz
    (as the sweep node takes them): every action, in order."""
    p = tmp_path / "p.yaml"
    p.write_text(PROFILE)
    seq = SweepSequencer(load_profile(p))
    rng = np.random.default_rng(seed)
    actions: list[object] = []
    held, t_cmd, rate, t, k = 0.0, 0.0, 0.0, 0.0, 0
    while not seq.done and t < 300.0:
        size = int(rng.integers(1, 401))
        seq.tunnel_state(held if t - t_cmd >= 1.0 else 0.5 * held)
        batch = []
        for _ in range(size):
            t = k * 0.005
            rate += (roll_rate(held) - rate) * (1.0 - math.exp(-0.005 / 0.3))
            batch.append((t, rate + float(rng.normal(0.0, 0.002))))
            k += 1
        if one_by_one:
            out = [a for s in batch for a in seq.sample(s[0], s[1], rig_listening=k > 20)]
        else:
            out = seq.sample_many(batch, rig_listening=k > 20)
        for a in out:
            if isinstance(a, SetAirspeed) and a.airspeed != held:
                held, t_cmd = a.airspeed, t
        actions += out
    assert seq.done
    return actions


def test_a_batch_of_samples_gives_the_actions_of_its_samples_one_by_one(tmp_path: Path) -> None:
    """sample_many skips what cannot change anything (before a keep-alive, the end of the dwell
    or a steadiness check) and gives exactly the actions of sample for each sample."""
    for seed in (7, 8, 9):
        assert _batched_run(tmp_path, False, seed) == _batched_run(tmp_path, True, seed)
