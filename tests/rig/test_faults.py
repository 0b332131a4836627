"""Scheduled faults of the rig (rig/faults.py) and the R30A channel's fault support (rig/r30a.py):
each fault takes effect at its time and not before, the channel is bit for bit unchanged without
one, and the lock-step replay (shadow_replay/run.py) applies a schedule as the node does."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from rollwing_ros.aeroelastic.config import ConfigError
from rollwing_ros.rig.faults import (
    R30A_JUMP,
    R30A_NOISE,
    R30A_STUCK,
    SPRING_LOCK,
    TOLERANCE,
    FaultInjector,
    FaultSchedule,
)
from rollwing_ros.rig.r30a import R30AChannel, R30AModel
from rollwing_ros.rig.rig import Rig
from rollwing_ros.rig.twin_config import twin_from_dict
from rollwing_ros.ros.nodes import rig_params
from rollwing_ros.shadow_replay.run import run_twin

PERIOD = 1e-3  # s, the experimental rig's R30A at 1 kHz


@pytest.fixture(scope="module")
def twin(cfg):
    return twin_from_dict(cfg.extra["twin"])


def run(rig: Rig, faults: FaultInjector | None, until: float, chunk: float = 0.1) -> dict:
    """Advance ``rig`` to ``until`` s in chunks, as the sim node does (each chunk ended at the
    next fault's time, the faults due applied after it); every R30A sample and the spring state
    after each chunk."""
    batches, locked = [], []
    while rig.time < until - 1e-9:
        d = min(chunk, until - rig.time)
        if faults is not None:
            d = faults.clip(rig.time, d)
        batches.append(rig.advance(d))
        if faults is not None:
            faults.apply_due(rig)
        locked.append((rig.time, rig.state().spring_locked))
    out = {
        name: np.concatenate([getattr(b, name) for b in batches])
        for name in ("stamp", "adc_code", "output_voltage", "angle", "roll_rate", "status")
    }
    out["locked"] = locked
    return out


# ------------------------------------------------------------------------------ the schedule
def test_all_off_by_default_and_zero_or_negative_means_never() -> None:
    s = FaultSchedule()
    assert s.times() == {} and not s.active and s.summary() == ""
    s = FaultSchedule(spring_lock_at=-5.0, r30a_stuck_at=0.0, r30a_noise_at=2)
    assert s.times() == {R30A_NOISE: 2.0} and isinstance(s.r30a_noise_at, float)
    assert s.parameters()["faults.r30a_noise_at"] == 2.0
    assert set(s.parameters()) == {
        "faults.spring_lock_at",
        "faults.r30a_stuck_at",
        "faults.r30a_jump_at",
        "faults.r30a_jump_angle",
        "faults.r30a_noise_at",
        "faults.r30a_noise_factor",
    }


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("spring_lock_at", math.nan),
        ("r30a_stuck_at", math.inf),
        ("r30a_jump_at", "soon"),
        ("r30a_noise_at", True),
        ("r30a_jump_angle", 4.0),
        ("r30a_jump_angle", -math.inf),
        ("r30a_noise_factor", 0.0),
        ("r30a_noise_factor", -2.0),
        ("r30a_noise_factor", 1e4),
    ],
)
def test_a_bad_value_is_refused_naming_its_field(field: str, value: object) -> None:
    with pytest.raises(ValueError, match=f"faults.{field}"):
        FaultSchedule(**{field: value})  # type: ignore[arg-type]


def test_due_says_which_faults_take_effect_in_a_chunk() -> None:
    s = FaultSchedule(spring_lock_at=1.0, r30a_stuck_at=1.0, r30a_jump_at=2.5)
    assert s.due(0.0, 0.9) == ()
    assert s.due(0.9, 1.0 - 2 * TOLERANCE) == ()
    assert s.due(0.9, 1.0 - TOLERANCE) == (SPRING_LOCK, R30A_STUCK)  # (at - TOLERANCE)
    assert s.due(1.0, 1.1) == ()  # once
    assert s.due(1.1, 3.0) == (R30A_JUMP,)


def test_the_twin_section_and_the_node_parameters_carry_the_schedule(cfg, twin) -> None:
    t = twin_from_dict(
        {
            "faults": {
                "spring_lock_at": {"value": 200, "unit": "s"},
                "r30a_jump_angle": {"value": 2.0, "unit": "deg"},
                "r30a_noise_factor": 3,
            }
        }
    )
    assert t.faults.spring_lock_at == 200.0
    assert t.faults.r30a_jump_angle == pytest.approx(math.radians(2.0))
    assert t.faults.r30a_noise_factor == 3.0
    for bad, where in (
        ({"spring_lock_at": "x"}, "twin.faults.spring_lock_at"),
        ({"r30a_noise_factor": 0}, "twin.faults.r30a_noise_factor"),
        ({"when": 3.0}, "twin.faults: unknown keys"),
    ):
        with pytest.raises(ConfigError, match=where):
            twin_from_dict({"faults": bad})
    # the node's parameters: an integer taken for a real (dynamic typing), a value out of range
    # or of the wrong type refused with the parameter's name, its range and unit
    assert rig_params.defaults(cfg, twin)["faults.spring_lock_at"] == 0.0
    _, t = rig_params.apply(
        cfg, twin, {"faults.spring_lock_at": 200, "faults.r30a_noise_factor": 2}
    )
    assert (t.faults.spring_lock_at, t.faults.r30a_noise_factor) == (200.0, 2.0)
    for name, value in (
        ("faults.spring_lock_at", -1.0),
        ("faults.r30a_stuck_at", "soon"),
        ("faults.r30a_noise_factor", 0.0),
        ("faults.r30a_jump_angle", 4.0),
        ("faults.r30a_jump_at", True),
    ):
        with pytest.raises(ConfigError, match=rf"{name} = .*: must be a number within"):
            rig_params.apply(cfg, twin, {name: value})
    specs = [s for s in rig_params.SPECS if s.name.startswith("faults.")]
    assert len(specs) == 6 and all(s.unit and not s.runtime and s.dynamic_typing for s in specs)


# ------------------------------------------------------------------------------ the channel
def ramp(n: int, t0: float = 0.0, rate: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    t = t0 + PERIOD * np.arange(1, n + 1)
    return t, rate * t


def test_the_channel_without_a_fault_is_bit_for_bit_unchanged() -> None:
    """Fault setters at their neutral values, and set and cleared again, change nothing: the
    same draws, the same arithmetic (and against the sensor's reference samples, which
    tests/rig/test_r30a.py and test_rvdt.py hold)."""
    t, phi = ramp(3000)
    plain = R30AChannel(R30AModel(), seed=4).sample_batch(t, phi)
    ch = R30AChannel(R30AModel(), seed=4)
    ch.set_angle_offset(0.0)
    ch.set_noise_factor(1.0)
    ch.set_stuck(False)
    a = ch.sample_batch(t[:1000], phi[:1000])
    ch.set_stuck(True)
    ch.set_stuck(False)
    b = ch.sample_batch(t[1000:], phi[1000:])
    for name in ("output_voltage", "excitation_voltage", "adc_code", "angle", "roll_rate"):
        got = np.concatenate([getattr(a, name), getattr(b, name)])
        assert np.array_equal(got, getattr(plain, name)), name


def test_a_stuck_code_holds_and_the_tracker_stops() -> None:
    ch = R30AChannel(R30AModel(), seed=1)
    t, phi = ramp(2000)  # rolling at 2 rad/s
    before = ch.sample_batch(t, phi)
    assert len(np.unique(before.adc_code[-200:])) > 100  # the code follows the roll
    assert before.roll_rate[-1] == pytest.approx(2.0, abs=0.1)  # (REP 103, as given)
    ch.set_stuck(True)
    t2, phi2 = ramp(3000, t0=t[-1])
    after = ch.sample_batch(t2, phi2)
    # code and output voltage frozen at the last sample's before the fault
    assert np.all(after.adc_code == before.adc_code[-1])
    assert np.all(after.output_voltage == before.output_voltage[-1])
    # the reading constant but for the excitation reference's filtered noise; the tracker's
    # angle stops (within that) and its rate decays to 0
    assert np.ptp(after.angle[1000:]) < 1e-3  # (it would have rolled 4 rad meanwhile)
    assert abs(after.roll_rate[-1]) < 1e-3
    assert np.all(np.abs(after.roll_rate[-500:]) < 0.01)
    # reset heals the channel
    ch.reset(0.0)
    assert not ch.stuck
    healed = ch.sample_batch(*ramp(500))
    assert len(np.unique(healed.adc_code)) > 100


def test_a_jump_offsets_the_angle() -> None:
    t, phi = ramp(1000, rate=0.5)
    t2, phi2 = ramp(2000, t0=t[-1], rate=0.5)
    a, b = R30AChannel(R30AModel(), seed=2), R30AChannel(R30AModel(), seed=2)
    pa, pb = a.sample_batch(t, phi), b.sample_batch(t, phi)
    assert np.array_equal(pa.angle, pb.angle)
    b.set_angle_offset(0.05)
    qa, qb = a.sample_batch(t2, phi2), b.sample_batch(t2, phi2)
    # the same draws: the reading of the faulted channel is the plain one of angle + 0.05, and
    # the tracker settles on it (REP 103 angle as given to the channel)
    offset = qb.angle[500:] - qa.angle[500:]
    assert np.mean(offset) == pytest.approx(0.05, abs=2e-4)
    assert np.max(np.abs(offset - 0.05)) < 2e-3
    assert np.all(np.abs(qb.roll_rate[-500:] - qa.roll_rate[-500:]) < 0.05)


def test_the_noise_factor_scales_both_noise_levels() -> None:
    model = R30AModel()
    n = 20000
    t = PERIOD * np.arange(1, n + 1)
    phi = np.zeros(n)
    plain = R30AChannel(model, seed=3).sample_batch(t, phi)
    ch = R30AChannel(model, seed=3)
    ch.set_noise_factor(4.0)
    loud = ch.sample_batch(t, phi)
    # the excitation reference: a linear filter of the same draws, exactly 4 times the deviation
    dev_plain = plain.excitation_voltage - model.excitation_voltage
    dev_loud = loud.excitation_voltage - model.excitation_voltage
    np.testing.assert_allclose(dev_loud, 4.0 * dev_plain, rtol=0.0, atol=1e-12)
    # the output: code std sqrt((4 s)^2 + 1/12) over sqrt(s^2 + 1/12), s the noise in LSB
    lsb = model.adc_range / 2 ** (model.adc_bits - 1)
    s = model.noise_rms / lsb
    want = math.sqrt(16 * s * s + 1 / 12) / math.sqrt(s * s + 1 / 12)
    got = float(np.std(loud.adc_code) / np.std(plain.adc_code))
    assert got == pytest.approx(want, rel=0.03)  # 20,000 samples: 0.5 % std error
    # and an independent draw too (a sampling tolerance, not the same draws)
    other = R30AChannel(model, seed=11)
    other.set_noise_factor(4.0)
    got = float(np.std(other.sample_batch(t, phi).adc_code) / np.std(plain.adc_code))
    assert got == pytest.approx(want, rel=0.03)


# ------------------------------------------------------------------------------ on the rig
def test_no_schedule_leaves_the_rig_bit_for_bit_as_it_was(cfg, twin) -> None:
    plain = run(Rig(cfg, twin, seed=5), None, 1.0)
    off = run(Rig(cfg, twin, seed=5), FaultInjector(FaultSchedule()), 1.0)
    for name in ("stamp", "adc_code", "output_voltage", "angle", "roll_rate"):
        assert np.array_equal(plain[name], off[name]), name


def test_each_fault_takes_effect_at_its_time_and_not_before(cfg, twin) -> None:
    schedule = FaultSchedule(
        spring_lock_at=0.35, r30a_stuck_at=0.5, r30a_jump_at=0.55, r30a_noise_at=0.9
    )
    plain = run(Rig(cfg, twin, seed=6), None, 1.0)
    faults = FaultInjector(schedule)
    rig = Rig(cfg, twin, seed=6)
    got = run(rig, faults, 1.0)
    assert list(faults.applied) == [SPRING_LOCK, R30A_STUCK, R30A_JUMP, R30A_NOISE]
    for name, at in schedule.times().items():
        assert at - TOLERANCE <= faults.applied[name] < at + PERIOD, name
    # before the first R30A fault the samples are the plain rig's, bit for bit (the instants to
    # the ulp: the kernel's sum of periods restarts from k / rate at each chunk's end, and the
    # fault ends a chunk)
    t_stuck = faults.applied[R30A_STUCK]
    pre = plain["stamp"] <= t_stuck
    np.testing.assert_allclose(got["stamp"], plain["stamp"], rtol=0.0, atol=1e-12)
    assert np.array_equal(got["adc_code"][pre], plain["adc_code"][pre])
    assert len(np.unique(plain["adc_code"][~pre])) > 3  # noise: the healthy code varies
    # stuck at the last one (the jump and the noise after it do not move a stuck code)
    assert np.all(got["adc_code"][~pre] == got["adc_code"][pre][-1])
    # the spring: free until the chunk boundary at its time, locked from then on
    lock_t = faults.applied[SPRING_LOCK]
    assert all(locked == (t >= lock_t) for t, locked in got["locked"])
    assert any(t < 0.35 for t, _ in got["locked"])
    # the jump and the noise show when the code does not stick
    faults2 = FaultInjector(replace(schedule, spring_lock_at=0.0, r30a_stuck_at=0.0))
    got2 = run(Rig(cfg, twin, seed=6), faults2, 1.0)
    assert list(faults2.applied) == [R30A_JUMP, R30A_NOISE]
    t_jump = faults2.applied[R30A_JUMP]
    pre = plain["stamp"] <= t_jump
    assert np.array_equal(got2["angle"][pre], plain["angle"][pre])
    # (the tracker settled on the step: 0.2 s at 10 Hz)
    late = (plain["stamp"] > t_jump + 0.2) & (plain["stamp"] <= faults2.applied[R30A_NOISE])
    assert np.mean(got2["angle"][late] - plain["angle"][late]) == pytest.approx(0.05, abs=5e-4)
    noisy = plain["stamp"] > faults2.applied[R30A_NOISE]
    ratio = np.std(got2["adc_code"][noisy]) / np.std(plain["adc_code"][noisy])
    assert ratio > 2.5  # (x 4 on the noise; 100 samples)


def test_a_reset_heals_the_rig_and_makes_the_faults_due_again(cfg, twin) -> None:
    rig = Rig(cfg, twin, seed=0)
    faults = FaultInjector(FaultSchedule(spring_lock_at=0.2, r30a_stuck_at=0.2))
    run(rig, faults, 0.5)
    assert rig.state().spring_locked and rig.sensor.stuck
    rig.reset()
    faults.reset()
    assert not rig.state().spring_locked and not rig.sensor.stuck
    got = run(rig, faults, 0.5)  # the schedule's times count from the reset
    assert 0.2 - TOLERANCE <= faults.applied[SPRING_LOCK] < 0.2 + PERIOD
    assert got["locked"][0] == (pytest.approx(0.1), False) and got["locked"][-1][1]


def test_the_lock_step_replay_applies_a_schedule_as_the_node_does(cfg, twin) -> None:
    """run_twin (LockStep, its channel digitising a second at a time) gives the samples of the
    rig run chunk by chunk with the same schedule, fault and all; a spring lock is recorded at
    once."""
    schedule = FaultSchedule(spring_lock_at=1.0, r30a_stuck_at=1.5)
    faulted = replace(twin, faults=schedule)
    rec = run_twin(cfg, faulted, [], until=2.5, seed=7, state_rate=10.0)
    direct = run(Rig(cfg, twin, seed=7), FaultInjector(schedule), 2.5, chunk=0.25)
    r30a = rec.stream("/r30a")
    assert np.array_equal(r30a["adc_code"], direct["adc_code"])
    assert np.array_equal(r30a["angle"], direct["angle"])
    wing = rec.stream("/wing/state")
    t = wing.stamp_ns / 1e9
    locked = wing["spring_locked"].astype(bool)
    assert not locked[t < 1.0 - TOLERANCE].any() and locked[t >= 1.0 - TOLERANCE].all()
    # the state at the lock's instant, between the 10 Hz ones
    assert np.sum(np.abs(t - 1.0) < PERIOD) == 2
    assert any("torsion spring locks" in n for n in rec.notes)
    stamp = r30a.stamp_ns / 1e9
    stuck = r30a["adc_code"][stamp > 1.5]
    assert np.all(stuck == stuck[0]) and len(np.unique(r30a["adc_code"][stamp < 1.5])) > 3
