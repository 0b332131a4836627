"""The R30A channel (rig/r30a.py): parameters, the batch the DAQ sees, the joined signal chain."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rollwing_ros.rig.r30a import (
    STATUS_OK,
    STATUS_OUT_OF_LINEAR_RANGE,
    STATUS_SATURATED,
    R30ABatch,
    R30AChannel,
    R30AModel,
)


def test_r30a_tracks_continuous_rolling_through_full_turns() -> None:
    ch = R30AChannel(R30AModel(), seed=3)
    t = np.arange(1, 5001) * 1e-3
    p = 7.0  # rad/s: more than five turns in 5 s
    b = ch.sample_batch(t, p * t)
    assert np.mean(b.roll_rate[-1000:]) == pytest.approx(p, rel=1e-3)
    assert b.angle[-1] == pytest.approx(p * t[-1], abs=0.01)
    assert {STATUS_OK, STATUS_OUT_OF_LINEAR_RANGE} <= set(b.status.tolist())


def test_r30a_saturates_with_status_and_no_nan() -> None:
    ch = R30AChannel(R30AModel(gain=200.0), seed=1)
    b = ch.sample_batch(np.array([1e-3, 2e-3]), np.array([0.0, 1.0]))
    assert b.status[1] == STATUS_SATURATED and np.all(np.isfinite(b.angle))


def test_batch_fields_and_a_wing_at_rest() -> None:
    """At rest at 10 deg: the angle within the noise (1 mV at the ADC is 0.13 mrad), the rate
    near 0, the output V_exc S g(phi) = 3 x 0.131 x 0.1748 V, the excitation near 3 V."""
    ch = R30AChannel(R30AModel(), seed=0)
    phi = math.radians(10.0)
    ch.reset(phi)
    t = np.arange(1, 2001) * 1e-3
    b = ch.sample_batch(t, np.full(t.size, phi))
    assert isinstance(b, R30ABatch) and len(b) == 2000
    assert np.array_equal(b.stamp, t) and b.stamp is not t
    assert np.mean(b.angle[-500:]) == pytest.approx(phi, abs=1e-4)
    assert abs(np.mean(b.roll_rate[-500:])) < 1e-3
    g = math.sin(phi) + math.sin(phi) ** 3 / 6.0
    assert np.mean(b.output_voltage) == pytest.approx(3.0 * 0.131 * g, rel=1e-3)
    assert np.mean(b.excitation_voltage) == pytest.approx(3.0, abs=1e-4)
    assert np.all(b.status == STATUS_OK)
    assert ch.angle == b.angle[-1] and ch.rate == b.roll_rate[-1]


def test_same_seed_same_samples_and_reset_restarts() -> None:
    t = np.arange(1, 1001) * 1e-3
    a, b = R30AChannel(R30AModel(), seed=9), R30AChannel(R30AModel(), seed=9)
    first = a.sample_batch(t, 4.0 * t)
    assert np.array_equal(first.roll_rate, b.sample_batch(t, 4.0 * t).roll_rate)
    a.reset(0.0)
    assert (a.angle, a.rate) == (0.0, 0.0)
    assert a.front_end.exc_state[0] == 3.0


@pytest.mark.parametrize(
    "field,value",
    [
        ("sample_rate", 0.0),
        ("gain", math.nan),
        ("noise_rms", -1e-3),
        ("excitation_filter_time", math.inf),
        ("adc_bits", 3),
    ],
)
def test_bad_parameters_are_refused(field: str, value: float) -> None:
    with pytest.raises(ValueError, match=field):
        R30AModel(**{field: value})


def test_one_seed_gives_the_same_samples_however_the_stream_is_batched() -> None:
    """The shadow replay samples in other batches than the sim node: with the same seed the
    channel must give the same samples either way."""
    from rollwing_ros.rig.r30a import R30AChannel, R30AModel

    t = np.arange(1, 1001) * 1e-3
    phi = 0.3 * np.sin(2 * np.pi * 1.5 * t)
    whole = R30AChannel(R30AModel(), seed=5).sample_batch(t, phi)
    cut = R30AChannel(R30AModel(), seed=5)
    parts = [cut.sample_batch(t[a:b], phi[a:b]) for a, b in ((0, 7), (7, 400), (400, 1000))]
    for name in ("output_voltage", "adc_code", "angle", "roll_rate"):
        joined = np.concatenate([getattr(p, name) for p in parts])
        np.testing.assert_array_equal(joined, getattr(whole, name), err_msg=name)
