"""Issue 26, item 7: a wing at rest at or near the R30A characteristic's peak (+-90 deg) reads at
rest once the conditioner's filters settle, and a sweep whose wing stops there has the right stop
speed.

The campaign run that found it (rigid, r = -1): the wing stopped at 90.06 deg, within the band
where the tracker coasts, and the R30A read a constant 0.0664 rad/s (std 0) through the 5.5 and
5.0 m/s points, so the stop speed read 4.5 m/s instead of 5.5. The old tracker coasted at the rate
it had on entering the band until its prediction was 28 deg past the extreme (seconds at such a
rate); it now restarts at rest once the prediction is RESTART_BANDS half-bands past it
(rollwing_ros.rig.rate_tracker). Both tests fail on the old tracker.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rollwing_ros.analysis.steady_points import plateau_points
from rollwing_ros.rig.r30a import R30AChannel, R30AModel
from rollwing_ros.rig.rate_tracker import S_RATE
from rollwing_ros.sweep.summary import summarise


def _come_to_rest(rates: np.ndarray, fs: float, rest_angle: float) -> np.ndarray:
    """The true angle of a wing rolling at ``rates`` (rad/s, one a sample at ``fs`` Hz), shifted
    so that it ends at ``rest_angle`` (rad): the wing must be at rest at the end."""
    phi = np.cumsum(rates) / fs
    return phi - phi[-1] + rest_angle


def _decelerate_and_rest(p0: float, t_dec: float, t_rest: float, fs: float) -> np.ndarray:
    """Rates: 1 s at p0, a uniform deceleration to rest over t_dec s, t_rest s at rest."""
    t = np.arange(1, int((1.0 + t_dec + t_rest) * fs) + 1) / fs
    return p0 * np.clip(1.0 - (t - 1.0) / t_dec, 0.0, 1.0)


# Stops within the ambiguous band (1.6 deg at 1 kHz, 2.7 deg at 100 Hz) on either side of the
# extreme, the 90.06 deg among them, and just outside the band.
STOPS_DEG = [88.0, 89.0, 89.7, 90.0, 90.06, 90.4, 91.0, 92.0]


@pytest.mark.parametrize("fs", [1000.0, 100.0])
@pytest.mark.parametrize("stop_deg", STOPS_DEG)
@pytest.mark.parametrize("p0", [0.4, -0.4])
def test_a_wing_at_rest_at_and_around_the_peak_reads_at_rest(
    fs: float, stop_deg: float, p0: float
) -> None:
    """Rolling at 0.4 rad/s either way, slowing down over 3 s (the rate at which it enters the
    band near the extreme is then about 0.1 rad/s, as in the campaign) and at rest at
    ``stop_deg`` from the null it rolled from, before or beyond the extreme at 90 deg (or -90
    deg going the other way): 2 s after the stop at 1 kHz, 4 s at 100 Hz (whose band is wider:
    the reading holds at most until the prediction is RESTART_BANDS half-bands past the
    extreme), the rate reads 0 within the channel's noise (mean within 5 mrad/s, spread within
    15 mrad/s, a tenth and a third of the sweep's stuck threshold), as it does at rest anywhere
    else."""
    settle = 2.0 if fs == 1000.0 else 4.0
    ch = R30AChannel(R30AModel(sample_rate=fs), seed=7)
    rates = _decelerate_and_rest(p0, 3.0, settle + 1.0, fs)
    rest = math.copysign(math.radians(stop_deg), p0) + 2.0 * math.pi
    phi = _come_to_rest(rates, fs, rest)
    ch.reset(float(phi[0]) - p0 / fs)
    ch.tracker.state[S_RATE] = p0  # the tracker starts on the rolling wing
    b = ch.sample_batch(np.arange(1, phi.size + 1) / fs, phi)
    i_stop = int(4.0 * fs)
    window = b.roll_rate[i_stop + int(settle * fs) :]
    assert abs(float(np.mean(window))) < 0.005, np.mean(window)
    assert float(np.std(window)) < 0.015, np.std(window)
    # Before it slowed down the channel read the rolling wing.
    assert np.mean(b.roll_rate[int(0.5 * fs) : int(1.0 * fs)]) == pytest.approx(p0, rel=0.05)


def _falling_sweep(stop_deg: float, direction: float, fs: float = 1000.0) -> tuple[np.ndarray, ...]:
    """A sweep up to 8 m/s and down in 0.5 m/s steps, 6 s a point: the wing rolls at 2, 1.5, 1.0,
    0.7 and 0.5 rad/s (times ``direction``) at 8 to 6 m/s; at 5.5 m/s it slows down over 4 s to
    rest at ``stop_deg`` (from its null) and stays there at 5.0 and 4.5 m/s. Returns the tunnel's
    stamps, setpoints, the R30A stamps and the true angles."""
    speeds = [8.0, 7.5, 7.0, 6.5, 6.0, 5.5, 5.0, 4.5]
    rolling = {8.0: 2.0, 7.5: 1.5, 7.0: 1.0, 6.5: 0.7, 6.0: 0.5}
    n = int(6.0 * fs)
    rates = []
    for u in speeds:
        if u in rolling:
            rates.append(np.full(n, rolling[u]))
        elif u == 5.5:
            t = np.arange(1, n + 1) / fs
            rates.append(0.5 * np.clip(1.0 - t / 4.0, 0.0, 1.0))
        else:
            rates.append(np.zeros(n))
    r = direction * np.concatenate(rates)
    rest = math.copysign(math.radians(stop_deg), direction) + 6.0 * math.pi
    phi = _come_to_rest(r, fs, rest)
    t_r = np.arange(1, phi.size + 1) / fs
    t_tun = np.arange(1, int(6.0 * len(speeds) * 10) + 1) / 10.0
    setp = np.array([speeds[min(int((t - 1e-9) // 6.0), len(speeds) - 1)] for t in t_tun])
    return t_tun, setp, t_r, phi


@pytest.mark.parametrize("stop_deg", [89.5, 90.06, 90.6])
@pytest.mark.parametrize("direction", [1.0, -1.0])
def test_a_sweep_whose_wing_stops_at_the_peak_has_the_right_stop_speed(
    stop_deg: float, direction: float
) -> None:
    """The issue's run in small: through the R30A channel (1 kHz) and the steady-point analysis
    the compare tool uses (plateau_points, summarise), the points at 5.5, 5.0 and 4.5 m/s are
    stuck with a roll rate within noise of 0, and the stop speed is 5.5 m/s (the old tracker:
    4.5 or 5.0)."""
    t_tun, setp, t_r, phi = _falling_sweep(stop_deg, direction)
    ch = R30AChannel(R30AModel(), seed=3)
    ch.reset(float(phi[0]) - 2.0 * direction * 1e-3)
    ch.tracker.state[S_RATE] = 2.0 * direction  # the tracker starts on the rolling wing
    b = ch.sample_batch(t_r, phi)
    points = plateau_points(t_tun, setp, setp, b.stamp, -b.roll_rate)
    by_speed = {p.airspeed: p for p in points}
    for u in (5.5, 5.0, 4.5):
        assert by_speed[u].stuck and abs(by_speed[u].roll_rate) < 0.005, by_speed[u]
    for u in (7.0, 6.0):
        assert not by_speed[u].stuck
    assert summarise(points).stop_speed == 5.5
