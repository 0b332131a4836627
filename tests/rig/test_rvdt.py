"""The RVDT's characteristic and the conditioner's front end (rig/rvdt.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rollwing_ros.rig.ema import low_pass
from rollwing_ros.rig.r30a import R30AModel
from rollwing_ros.rig.rvdt import (
    G_MAX,
    RatiometricConditioner,
    characteristic,
    inverse_characteristic,
    sigma_sin,
)


def test_characteristic_is_linear_to_quarter_percent_over_30_degrees() -> None:
    phi = np.radians(np.linspace(-30, 30, 601))
    g = characteristic(phi)
    slope, icpt = np.polyfit(phi, g, 1)
    nonlin = np.max(np.abs(g - (slope * phi + icpt))) / (slope * np.radians(30))
    assert nonlin < 0.003
    assert characteristic(np.pi) == pytest.approx(0.0, abs=1e-12)  # second null at 180 deg
    assert float(inverse_characteristic(characteristic(0.4))) == pytest.approx(0.4, abs=1e-12)


def test_characteristic_numbers_the_module_states() -> None:
    """0.53 % of reading low at 30 deg, 7 % low at 60 deg, extremes 7/6 at +-90 deg."""
    assert 1.0 - characteristic(math.radians(30.0)) / math.radians(30.0) == pytest.approx(
        0.0053, abs=0.0001
    )
    assert 1.0 - characteristic(math.radians(60.0)) / math.radians(60.0) == pytest.approx(
        0.07, abs=0.001
    )
    assert characteristic(math.pi / 2) == pytest.approx(G_MAX, rel=1e-15)


def test_inverse_characteristic_inverts_on_one_branch_and_clips() -> None:
    phi = np.radians(np.linspace(-90.0, 90.0, 3601))
    assert np.max(np.abs(inverse_characteristic(characteristic(phi)) - phi)) < 1e-7
    # Away from the extremes (where g is flat and Newton converges slowly) to rounding.
    inner = np.abs(phi) < math.radians(80.0)
    assert np.max(np.abs(inverse_characteristic(characteristic(phi[inner])) - phi[inner])) < 1e-12
    # The other branch reads the same: pi - phi.
    assert float(inverse_characteristic(characteristic(math.radians(120.0)))) == pytest.approx(
        math.radians(60.0), abs=1e-12
    )
    assert float(inverse_characteristic(2.0)) == pytest.approx(math.pi / 2, abs=1e-15)
    assert float(inverse_characteristic(-2.0)) == pytest.approx(-math.pi / 2, abs=1e-15)


def test_noise_free_reading_is_the_angle_to_half_an_lsb() -> None:
    """Without noise the only error is the ADC's rounding: half an LSB at the ADC is
    lsb / (2 gain V_exc S) of g, and g' = cos(phi) (1 + sin^2(phi) / 2) turns it into angle."""
    m = R30AModel(noise_rms=0.0, excitation_noise_rms=0.0)
    front = RatiometricConditioner(m)
    phi = np.radians(np.linspace(-80.0, 80.0, 1601))
    r = front.read(phi, np.zeros((2, phi.size)))
    assert not r.saturated.any()
    assert np.all(r.excitation_voltage == m.excitation_voltage)
    half_lsb = 0.5 * front.lsb / (m.gain * m.excitation_voltage * m.sensitivity)
    slope = np.cos(phi) * (1.0 + 0.5 * np.sin(phi) ** 2)
    assert np.all(np.abs(r.angle - phi) <= half_lsb / slope * 1.001 + 1e-12)
    assert r.adc_code.dtype == np.int64
    assert r.output_voltage == pytest.approx(r.adc_code * front.lsb / m.gain, rel=1e-15)


def test_adc_saturates_at_either_end() -> None:
    """Gain 200 puts 0.393 V/rad x 200 = 79 V/rad on a +-10 V ADC: beyond about 7 deg it clips."""
    m = R30AModel(gain=200.0, noise_rms=0.0, excitation_noise_rms=0.0)
    front = RatiometricConditioner(m)
    phi = np.radians(np.array([-30.0, -5.0, 0.0, 5.0, 30.0]))
    r = front.read(phi, np.zeros((2, 5)))
    assert r.saturated.tolist() == [True, False, False, False, True]
    assert r.adc_code[0] == front.code_min and r.adc_code[-1] == front.code_max


def test_excitation_reference_is_low_passed_and_carried_over_batches() -> None:
    """A step of the excitation channel's noise by +1 rms is followed with the filter's gain
    a = 1 - exp(-T / 0.1 s); reset restores the nominal reference."""
    m = R30AModel(noise_rms=0.0)
    front = RatiometricConditioner(m)
    a = 1.0 - math.exp(-1e-3 / 0.1)
    noise = np.vstack([np.zeros(200), np.ones(200)])
    r1 = front.read(np.zeros(100), noise[:, :100])
    r2 = front.read(np.zeros(100), noise[:, 100:])
    exc = np.concatenate([r1.excitation_voltage, r2.excitation_voltage])
    expected = 3.0 + 1e-3 * (1.0 - (1.0 - a) ** np.arange(1, 201))
    assert exc == pytest.approx(expected, rel=1e-12)
    front.reset()
    assert front.exc_state[0] == m.excitation_voltage


def test_sigma_sin_predicts_the_scatter_of_readings_near_the_extreme() -> None:
    """The standard deviation of |sin| of 20 000 noisy readings at 85 deg (dg/ds = 1.496 there,
    1.5 at the extreme) against sigma_sin, within 5 %."""
    m = R30AModel()
    front = RatiometricConditioner(m)
    n = 20_000
    phi = np.full(n, math.radians(85.0))
    r = front.read(phi, np.random.default_rng(3).standard_normal((2, n)))
    assert np.std(np.abs(np.sin(r.angle))) == pytest.approx(sigma_sin(m), rel=0.05)


def _reference_read(
    front: RatiometricConditioner, true_angles: np.ndarray, noise: np.ndarray
) -> tuple[np.ndarray, ...]:
    """The front end as array operations (the module docstring's chain, written with
    characteristic and inverse_characteristic): what the compiled read_samples must give."""
    m = front.model
    v_out = m.excitation_voltage * m.sensitivity * characteristic(true_angles)
    code = np.rint((m.gain * v_out + m.noise_rms * noise[0]) / front.lsb)
    saturated = (code <= front.code_min) | (code >= front.code_max)
    code = np.clip(code, front.code_min, front.code_max).astype(np.int64)
    v_meas = code * front.lsb / m.gain
    exc = low_pass(
        m.excitation_voltage + m.excitation_noise_rms * noise[1], front.exc_gain, front.exc_state
    )
    angle = inverse_characteristic(v_meas / (exc * m.sensitivity))
    return v_meas, exc, code, saturated, angle


def test_compiled_front_end_is_the_array_chain_sample_for_sample() -> None:
    """read (compiled, one pass) against the same chain as array operations, over several turns,
    both ADC ends (a gain that saturates) and two batches (the excitation filter carried over)."""
    rng = np.random.default_rng(3)
    for gain in (20.0, 60.0):
        model = R30AModel(gain=gain, noise_rms=0.01, excitation_noise_rms=0.01)
        fast, ref = RatiometricConditioner(model), RatiometricConditioner(model)
        for _ in range(2):
            phi = rng.uniform(-4.0 * np.pi, 4.0 * np.pi, 2000)
            noise = rng.standard_normal((2000, 2)).T  # (the channel's layout: a transposed view)
            got = fast.read(phi, noise)
            want = _reference_read(ref, phi, noise)
            np.testing.assert_array_equal(got.adc_code, want[2])
            np.testing.assert_array_equal(got.saturated, want[3])
            for a, b in ((got.output_voltage, want[0]), (got.excitation_voltage, want[1])):
                np.testing.assert_allclose(a, b, rtol=1e-14, atol=0.0)
            np.testing.assert_allclose(got.angle, want[4], rtol=0.0, atol=1e-12)
            assert fast.exc_state[0] == pytest.approx(ref.exc_state[0], rel=1e-15)
        assert got.saturated.any() == (gain == 60.0)
