"""Start, stop, friction-band and reversal speeds from steady points (the definitions in
rollwing_ros.sweep.summary), on hand-made sweeps."""

from __future__ import annotations

import math

import pytest

from rollwing_ros.sweep.summary import FALLING, RISING, SteadyPoint, summarise


def pts(branch: int, rows: list[tuple[float, float]]) -> list[SteadyPoint]:
    return [SteadyPoint(u, p, 0.0, branch, abs(p) < 0.05) for u, p in rows]


def test_start_stop_band_and_reversal_of_a_hysteresis_loop() -> None:
    up = pts(
        RISING, [(5, 0), (10, 0), (11, 2.0), (20, 1.0), (24, 0), (25, 0), (26, -0.5), (30, -1)]
    )
    down = pts(FALLING, [(28, -1), (23, 0), (22, 1.0), (12, 2.0), (6, 1.5), (5, 0), (4, 0)])
    s = summarise(up + down)
    assert s.start_speed == 11  # the first rolling speed after the stuck ones
    assert s.stop_speed == 5  # the first stuck speed after rolling, falling
    assert s.band_rising == (24, 25) and s.reversal_rising == 24.5
    assert s.band_falling == (23, 23) and s.reversal_falling == 23
    assert len(s.points) == len(up) + len(down)


def test_reversal_without_a_band_is_interpolated() -> None:
    s = summarise(pts(RISING, [(10, 2.0), (20, 1.0), (30, -1.0)]))
    assert s.reversal_rising == pytest.approx(25.0)
    assert all(math.isnan(v) for v in s.band_rising)


def test_a_sweep_that_never_rolls_or_never_stops_has_no_such_speeds() -> None:
    s = summarise(pts(RISING, [(5, 0), (10, 0)]) + pts(FALLING, [(10, 1.0), (5, 1.0)]))
    assert math.isnan(s.start_speed) and math.isnan(s.stop_speed)
    assert math.isnan(s.reversal_rising) and math.isnan(s.reversal_falling)


def test_the_band_does_not_need_the_sign_after_it() -> None:
    """After a stop within a degree or two of the R30A's peak the measured sign may be mirrored
    (rollwing_ros.rig.rate_tracker): a stuck stretch between rolling points is the band whichever
    signs lie on either side."""
    mirrored = pts(RISING, [(10, 2.0), (20, 1.0), (24, 0), (25, 0), (26, 0.5), (30, 1.0)])
    s = summarise(mirrored)
    assert s.band_rising == (24, 25) and s.reversal_rising == 24.5
    # without a stop the sign is not in doubt: no sign change, no reversal
    assert math.isnan(summarise(pts(RISING, [(10, 2.0), (20, 1.0), (30, 0.5)])).reversal_rising)
