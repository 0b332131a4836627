"""The R30A conditioner's roll-rate tracker (rig/rate_tracker.py): directly on readings, and
through the channel on noisy ones (stops in the flat zone, slow rolls, spin-up)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rollwing_ros.rig import rate_tracker as rt
from rollwing_ros.rig.r30a import R30ABatch, R30AChannel, R30AModel
from rollwing_ros.rig.rvdt import characteristic, inverse_characteristic


def _readings(phi: np.ndarray) -> np.ndarray:
    """Noise-free readings of true angles: one branch of the inverse characteristic."""
    return inverse_characteristic(characteristic(phi))


def _tracker(fs: float = 1000.0) -> rt.RateTracker:
    return rt.RateTracker(1.0 / fs, 10.0, math.radians(30.0), 1e-4)


# ------------------------------------------------------------------ directly on readings
def test_critically_damped_gains_of_the_bandwidth() -> None:
    """The alpha-beta loop's characteristic polynomial z^2 - (2 - alpha - beta) z + (1 - alpha)
    has a double root at theta = exp(-2 pi f_b T) (critical damping, fading memory): 0.9391 for
    10 Hz at 1 kHz, alpha = 0.1181, beta = 0.00371. The peak level's gain for a slow wing is
    1 - exp(-T / 4 ms) = 0.2212."""
    par = _tracker().par
    a, b = par[rt.P_ALPHA], par[rt.P_BETA]
    theta = math.exp(-2.0 * math.pi * 10.0 * 1e-3)
    assert np.roots([1.0, -(2.0 - a - b), 1.0 - a]) == pytest.approx([theta, theta], abs=1e-6)
    assert (a, b) == pytest.approx((0.1181, 0.003709), abs=1e-4)
    assert par[rt.P_SLOW_GAIN] == pytest.approx(0.2212, abs=1e-4)
    assert par[rt.P_PERIOD] == 1e-3


def test_no_steady_error_on_a_constant_rate_through_full_turns() -> None:
    """Noise-free readings of a wing at 3 rad/s (five turns in 10 s, every flat zone crossed):
    rate and unwrapped angle converge exactly (an alpha-beta filter has no steady error on a
    ramp)."""
    tr = _tracker()
    t = np.arange(1, 10_001) * 1e-3
    angle, rate, status = tr.run(_readings(3.0 * t), np.zeros(t.size, dtype=bool))
    assert rate[-1] == pytest.approx(3.0, abs=1e-9)
    assert angle[-1] == pytest.approx(30.0, abs=1e-9)
    assert tr.rate == rate[-1] and tr.angle == angle[-1]
    # Status: within 30 deg of a null OK, beyond it out of the linear range.
    from_null = np.abs((angle + 0.5 * np.pi) % np.pi - 0.5 * np.pi)
    assert np.all((status == rt.STATUS_OK) == (from_null <= math.radians(30.0)))
    assert set(status.tolist()) == {rt.STATUS_OK, rt.STATUS_OUT_OF_LINEAR_RANGE}


def test_state_carries_everything_over_batches() -> None:
    """Splitting the readings into batches (one split inside a flat zone) changes nothing."""
    t = np.arange(1, 4001) * 1e-3
    phi = 0.8 * t + 0.4 * np.sin(2.0 * t)
    base = _readings(phi) + 1e-4 * np.random.default_rng(1).standard_normal(t.size)
    sat = np.zeros(t.size, dtype=bool)
    whole = _tracker().run(base, sat)
    tr = _tracker()
    parts = [tr.run(base[a:b], sat[a:b]) for a, b in ((0, 1234), (1234, 1235), (1235, 4000))]
    for k in range(3):
        assert np.array_equal(np.concatenate([p[k] for p in parts]), whole[k])


def test_a_saturated_sample_coasts_on_the_prediction() -> None:
    tr = _tracker()
    tr.reset(0.1)
    tr.state[rt.S_RATE] = 2.0
    angle, rate, status = tr.run(np.zeros(5), np.ones(5, dtype=bool))
    assert angle == pytest.approx(0.1 + 2.0 * 1e-3 * np.arange(1, 6), abs=1e-15)
    assert np.all(rate == 2.0) and np.all(status == rt.STATUS_SATURATED)


def test_candidate_on_side_mirrors_about_the_extreme() -> None:
    """A reading of 80 deg near the extreme at 90 deg is 80 deg before it, 100 deg beyond; near
    the extreme at 450 deg (a turn on) the same, a turn on."""
    base, ext = math.radians(80.0), math.pi / 2
    assert rt._candidate_on_side(base, ext, -1.0) == pytest.approx(base, abs=1e-12)
    assert rt._candidate_on_side(base, ext, 1.0) == pytest.approx(math.radians(100.0), abs=1e-12)
    assert rt._candidate_on_side(base, ext + 2 * math.pi, 1.0) == pytest.approx(
        math.radians(460.0), abs=1e-12
    )


def test_peak_test_counts_passages_with_hysteresis() -> None:
    """The level (no smoothing at a step wide enough) must come within the margin of 1 to count,
    and fall RELEASE margins below 1 before the next passage counts."""
    state = np.zeros(rt.N_STATE)
    step, sigma, slow = 0.05, 1e-5, 1.0
    _, margin = rt._peak_margin(step, sigma, slow)
    levels = [
        0.98,
        1.0,  # passage 1
        1.0 - 2.0 * margin,  # not released (less than RELEASE margins below)
        1.0,  # the same passage
        1.0 - 4.0 * margin,  # released
        1.0 - 0.5 * margin,  # passage 2
    ]
    counts = []
    for s in levels:
        rt._peak_test(state, s, step, sigma, slow)
        counts.append(state[rt.S_PASSAGES])
    assert counts == [0.0, 1.0, 1.0, 1.0, 1.0, 2.0]


def test_ambiguous_band_is_the_documented_width() -> None:
    """1.6 deg at 1 kHz, 2.7 deg at 100 Hz with the R30A's defaults (the module's numbers)."""
    fast = math.degrees(R30AChannel(R30AModel(sample_rate=1000.0)).ambiguous_half_width())
    slow = math.degrees(R30AChannel(R30AModel(sample_rate=100.0)).ambiguous_half_width())
    assert round(fast, 1) == 1.6 and round(slow, 1) == 2.7


# ------------------------------------------------------------------ through the channel
def test_r30a_rate_decays_when_the_wing_stops_near_an_extreme() -> None:
    """A wing that slows down and stops at 85 deg (inside the characteristic's flat zone)."""
    ch = R30AChannel(R30AModel(), seed=5)
    t = np.arange(1, 8001) * 1e-3
    p0, stop = 2.0, 1.4835  # rad/s, rad (85 deg)
    decel = p0**2 / (2 * stop)
    t_stop = p0 / decel
    phi = np.where(t < t_stop, p0 * t - 0.5 * decel * t**2, stop)
    b = ch.sample_batch(t, phi)
    assert abs(np.mean(b.roll_rate[-1000:])) < 0.05
    # It never reached the extreme at 90 deg: the track is at 85, not at the mirror 95 deg.
    assert b.angle[-1] == pytest.approx(stop, abs=0.03)


def _stop_and_go(p0: float, stop: float, p_after: float, fs: float) -> tuple[np.ndarray, ...]:
    """Roll at p0, decelerate uniformly to rest at ``stop`` (rad), rest 1 s, accelerate to
    p_after in 0.5 s and roll on for 2 s: the true angle at ``fs`` Hz, and the starting angle."""
    t_pre, t_dec, t_hold, t_acc, t_run = 1.0, 1.5, 1.0, 0.5, 2.0
    t = np.arange(1, int((t_pre + t_dec + t_hold + t_acc + t_run) * fs) + 1) / fs
    start = stop - p0 * t_pre - 0.5 * p0 * t_dec
    s1 = np.clip(t - t_pre, 0.0, t_dec)
    s2 = np.clip(t - t_pre - t_dec - t_hold, 0.0, t_acc)
    s3 = np.clip(t - t_pre - t_dec - t_hold - t_acc, 0.0, None)
    phi = (
        start
        + p0 * np.minimum(t, t_pre)
        + p0 * s1
        - 0.5 * p0 / t_dec * s1**2
        + 0.5 * p_after / t_acc * s2**2
        + p_after * s3
    )
    return t, phi, np.array(start)


@pytest.mark.parametrize("fs", [1000.0, 100.0])
@pytest.mark.parametrize("stop_deg", [78.0, 84.0, "edge-", "edge+", 96.0, 102.0])
@pytest.mark.parametrize("p0", [2.0, -0.5])
@pytest.mark.parametrize("p_after", [-3.0, 3.0])
def test_r30a_keeps_the_sign_when_the_wing_stops_in_the_flat_zone_and_starts_again(
    fs: float, stop_deg: float | str, p0: float, p_after: float
) -> None:
    """Stopping short of the extreme at 90 deg or beyond it, down to 0.5 deg outside the band
    where it is ambiguous ("edge-", "edge+"), then turning back or going on: one channel reads
    the same there either way, and only the passages through the peak tell which. The roll rate
    after the restart has the true sign and value."""
    ch = R30AChannel(R30AModel(sample_rate=fs), seed=11)
    edge = math.degrees(ch.ambiguous_half_width()) + 0.5
    deg = {"edge-": 90.0 - edge, "edge+": 90.0 + edge}.get(str(stop_deg), stop_deg)
    stop = math.copysign(math.radians(float(deg)), p0) + 2.0 * math.pi
    t, phi, start = _stop_and_go(p0, stop, p_after, fs)
    ch.reset(float(start))
    b = ch.sample_batch(t, phi)
    assert np.mean(b.roll_rate[-int(fs) :]) == pytest.approx(p_after, rel=0.02)
    assert b.angle[-1] == pytest.approx(phi[-1], abs=0.05)


def test_r30a_tracks_a_slow_roll_through_the_flat_zone_without_losing_a_turn() -> None:
    ch = R30AChannel(R30AModel(), seed=2)
    t = np.arange(1, 40001) * 1e-3
    p = 0.2  # rad/s: about 2.5 s in each flat zone
    b = ch.sample_batch(t, p * t)
    assert b.angle[-1] == pytest.approx(p * t[-1], abs=0.05)
    assert np.percentile(np.abs(b.roll_rate[2000:] - p), 99) < 0.05


def test_r30a_ambiguous_band_is_a_few_degrees_and_widens_at_low_sample_rates() -> None:
    fast = math.degrees(R30AChannel(R30AModel(sample_rate=1000.0)).ambiguous_half_width())
    slow = math.degrees(R30AChannel(R30AModel(sample_rate=100.0)).ambiguous_half_width())
    assert 1.0 < fast < slow < 5.0


def _spin_up(fs: float, p_final: float) -> tuple[np.ndarray, np.ndarray, R30ABatch, np.ndarray]:
    """From rest to p_final in 2 s, then on at p_final to 6 s: (t, phi, batch, true rate)."""
    ch = R30AChannel(R30AModel(sample_rate=fs), seed=4)
    t = np.arange(1, int(6 * fs) + 1) / fs
    phi = np.where(t < 2.0, 0.25 * p_final * t**2, p_final + p_final * (t - 2.0))
    return t, phi, ch.sample_batch(t, phi), np.where(t < 2.0, 0.5 * p_final * t, p_final)


@pytest.mark.parametrize("fs", [1000.0, 100.0])
@pytest.mark.parametrize("p_final", [30.0, 100.0, -60.0])
def test_r30a_follows_a_wing_spinning_up_to_high_rates(fs: float, p_final: float) -> None:
    """From rest to p_final in 2 s: at 100 Hz and 30 rad/s a sample steps 17 deg, more than the
    flat zone's half-width, so the zone is crossed in one or two samples."""
    _, phi, b, true_rate = _spin_up(fs, p_final)
    assert np.mean(b.roll_rate[-int(fs) :]) == pytest.approx(p_final, rel=1e-3)
    assert b.angle[-1] == pytest.approx(phi[-1], abs=0.05)
    moving = np.abs(true_rate) > 1.0
    assert np.all(np.sign(b.roll_rate[moving]) == np.sign(true_rate[moving]))


@pytest.mark.parametrize("p_final", [200.0, -200.0])
def test_r30a_acquires_a_wing_accelerating_from_rest_to_200_rad_s(p_final: float) -> None:
    """The module's claim, at 1 kHz (0.2 rad, 11 deg, a sample at the end): rate and unwrapped
    angle at the end; at 100 rad/s^2 the first extreme comes at 18 rad/s with the track still
    lagging, and there the rate's sign is wrong for two samples, never after."""
    t, phi, b, true_rate = _spin_up(1000.0, p_final)
    assert np.mean(b.roll_rate[-1000:]) == pytest.approx(p_final, rel=1e-3)
    assert b.angle[-1] == pytest.approx(phi[-1], abs=0.05)
    wrong = (np.abs(true_rate) > 1.0) & (np.sign(b.roll_rate) != np.sign(true_rate))
    assert np.count_nonzero(wrong) <= 2 and np.all(t[wrong] < 0.2)
