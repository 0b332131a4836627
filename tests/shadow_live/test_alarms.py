"""The alarm's parts without ROS: the CUSUM's false-alarm rate against simulation, the sensor
checks on made-up streams, the cause from made-up evidence, and the core on a fault bag."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from rollwing_ros.shadow_live import causes, cusum, sensor
from rollwing_ros.shadow_live.causes import Evidence

ROOT = Path(__file__).resolve().parents[2]


def test_siegmunds_arl_matches_a_simulated_cusum_within_15_percent() -> None:
    """At a small threshold (h = 3, so that the run is short) the simulated mean run length of
    one side on N(0, 1) agrees with the approximation the designed rate comes from."""
    rng = np.random.default_rng(1)
    k, h, runs = 0.5, 3.0, []
    for _ in range(300):
        c = cusum.Cusum(k=k, h=h)
        n = 0
        while c.high <= h:
            c.update(float(rng.standard_normal()))
            n += 1
        runs.append(n)
    assert abs(np.mean(runs) / cusum.arl_one_sided(k, h) - 1.0) < 0.15


def test_the_designed_rate_is_small_and_a_one_scale_shift_is_found_in_seconds() -> None:
    rate = cusum.false_alarm_rate(0.25)
    assert 0.0 < rate < 0.05  # per hour of test
    assert cusum.detection_blocks(5.0) < 4  # a 5-scale departure: about a second at 0.25 s
    c = cusum.Cusum()
    assert not c.update(math.nan) and c.high == 0.0  # a NaN is not evidence
    for _ in range(3):
        c.update(6.0)
    assert c.alarm and c.run == 3
    c.reset()
    assert not c.alarm and c.run == 0


def test_a_stuck_code_is_found_and_a_noisy_one_is_not() -> None:
    rng = np.random.default_rng(2)
    s = sensor.SensorChecks(same_code=0.09, diff_noise=0.004, sample_rate=100.0)
    for i in range(40):  # 10 s of a noisy code
        s.stuck(rng.integers(-5, 5, 25), np.zeros(25, dtype=np.int64), i * 0.25)
    assert not s.found
    for i in range(2):
        s.stuck(np.full(25, 7), np.arange(25), 10.0 + i * 0.25)
    assert [f.cause for f in s.found] == ["sensor_stuck"]
    assert sensor.stuck_samples(1.0) == math.inf  # no noise: only against the twin's motion


def test_a_jump_is_a_step_that_stays_and_a_drift_is_not() -> None:
    s = sensor.SensorChecks(0.09, 0.004, 100.0)
    for i in range(20):  # drifting by 0.02 rad a block: rates that differ
        s.jump(0.02 * i, True, i * 0.25)
    assert not s.found
    for i, v in enumerate([0.0, 0.0, 0.0, 0.05, 0.05, 0.05]):
        s.jump(v, True, 10.0 + i * 0.25)
    assert [f.cause for f in s.found] == ["sensor_jump"]
    quiet = sensor.SensorChecks(0.09, 0.004, 100.0)
    for i, v in enumerate([0.0, 0.0, 0.05, 0.05, 0.05]):
        quiet.jump(v, False, i * 0.25)  # rates that do not agree: a stop elsewhere
    assert not quiet.found


def test_a_noise_change_at_rest_is_found() -> None:
    s = sensor.SensorChecks(0.09, 0.004, 100.0)
    for i in range(10):
        s.noise(0.0041, 0.004, True, i * 0.25)
        s.noise(0.05, 0.004, False, i * 0.25)  # rolling: not judged
    assert not s.found
    for i in range(sensor.NOISE_BLOCKS):
        s.noise(0.012, 0.004, True, 5.0 + i * 0.25)
    assert [f.cause for f in s.found] == ["sensor_noise"]


def _ev(
    m: float, p: float, rigid: float | None = None, tr: bool = True, rr: bool = True
) -> Evidence:
    return Evidence(m, p, rigid, 0.02, tr, rr)


def test_the_cause_from_the_pattern() -> None:
    p = [0.3, 0.5, 0.7, 0.9]
    assert causes.classify([_ev(0.8 * x, x, 1.3 * x) for x in p]).cause == "effectiveness"
    assert causes.classify([_ev(1.3 * x + 0.01, x, 1.3 * x + 0.01) for x in p]).cause == (
        "spring_lock"
    )
    late = [_ev(0.0, 0.4, rr=False), _ev(0.0, 0.5, rr=False)]
    assert causes.classify(late).cause is None  # friction or effectiveness: not told yet
    assert causes.classify(late + [_ev(x, x) for x in p]).cause == "friction"
    assert causes.classify([_ev(x + 0.3 * (-1) ** i, x) for i, x in enumerate(p)]).cause == (
        "unknown"
    )
    unsteady = [Evidence(0.8 * x, x, None, 0.02, True, True, False) for x in p]
    assert causes.classify(late + unsteady).cause is None  # accelerating blocks do not count


@pytest.mark.parametrize(("name", "cause", "at"), [("lock150", "spring_lock", 150.0)])
def test_the_core_names_the_fault_of_a_bag_at_once(name: str, cause: str, at: float) -> None:
    from rollwing_ros.bag.columns import read_recording
    from rollwing_ros.shadow_live.offline import TOPICS, feed_streams, nominal_core
    from rollwing_ros.shadow_live.start import read_description

    rec = read_recording(ROOT / "bags" / "faults" / name)
    assert read_description(rec.topic("/rig/description")[0][1].data) is not None
    streams = {t: rec.stream(t) for t in TOPICS}
    core = nominal_core(100.0)
    feed_streams(core, streams, at - 1.0, flush=False)
    assert core.verdict.level == 0, core.verdict.message
    feed_streams(core, streams, at + 30.0, start=at - 1.0)
    v = core.verdict
    assert v.level == 2 and v.cause == cause, v.message
    assert at <= v.alarm_time <= at + 2.0


def test_the_twins_tunnel_takes_a_measured_airspeed_clipped_and_refuses_nan() -> None:
    from rollwing_ros.rig.rig import CommandRejected
    from rollwing_ros.shadow_live.start import twin_setup
    from rollwing_ros.shadow_live.twin import LiveTwin

    ts = twin_setup(None, None, 100.0)
    tw = LiveTwin(ts.cfg, ts.twin)
    tw.rig.set_measured_airspeed(12.5)
    assert tw.rig.state().airspeed == 12.5
    tw.rig.set_measured_airspeed(1e6)
    assert tw.rig.state().airspeed == ts.twin.tunnel.max_speed
    with pytest.raises(CommandRejected, match="not finite"):
        tw.rig.set_measured_airspeed(math.nan)
    tw.tunnel(0.5, 10.0, 10.0)
    tw.tunnel(0.6, math.nan, 10.0)  # a non-finite sample is no command
    tw.predict(np.array([1.0]), np.array([0.0]))
    assert tw.setpoint == 10.0


def test_the_twin_reaches_an_instant_within_float_rounding_of_its_clock() -> None:
    """A run at 1 kHz with state at 100 Hz puts event and sample instants within 1e-14 s of the
    twin's time at about a second (an advance that small does not move the rig's clock): each
    such instant counts as reached, and the run goes through (it looped for ever before)."""
    from rollwing_ros.shadow_live.offline import feed_streams, nominal_core
    from rollwing_ros.shadow_replay import plateau_commands, run_twin
    from rollwing_ros.shadow_replay.params import setup

    ts = setup(None, {"r30a.sample_rate": 1000.0})
    rec = run_twin(ts.cfg, ts.twin, plateau_commands([8.0], 2.0, 0.0873, 0.0), 3.0, 1, 100.0)
    core = nominal_core(1000.0)
    blocks = feed_streams(core, rec.streams, 3.0)
    assert core.twin.time >= 2.9 and len(blocks) >= 11
    assert core.unpaired == 0 and core.verdict.level == 0


@pytest.mark.parametrize(
    ("fault", "cause"),
    [
        ({"faults.r30a_jump_at": 30.0}, "sensor_jump"),
        ({"faults.r30a_noise_at": 30.0}, "sensor_noise"),
    ],
)
def test_a_jump_or_a_noise_change_of_the_r30a_is_named_within_two_seconds(
    fault: dict[str, float], cause: str
) -> None:
    """The twin's own R30A faults (rollwing_ros.rig.faults: a 0.05 rad step in the reading, both
    noise levels x 4) at 30 s of a run at rest and rolling: the nominal shadow names them."""
    from rollwing_ros.shadow_live.offline import feed_streams, nominal_core
    from rollwing_ros.shadow_replay import plateau_commands, run_twin
    from rollwing_ros.shadow_replay.params import setup

    ts = setup(None, {"r30a.sample_rate": 100.0, **fault})
    speeds = plateau_commands([6.0, 8.0, 12.0, 14.0], 15.0, 0.0873, 0.0)
    rec = run_twin(ts.cfg, ts.twin, speeds, 60.0, 1, 20.0)
    core = nominal_core(100.0)
    feed_streams(core, rec.streams, 60.0)
    v = core.verdict
    assert v.level == 2 and v.cause == cause, v.message
    assert 30.0 <= v.alarm_time <= 32.0
