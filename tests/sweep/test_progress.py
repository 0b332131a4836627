"""The progress of a counted run: steps done and the time left at the pace so far."""

from __future__ import annotations

import math

import pytest

from rollwing_ros.sweep.progress import Progress, duration_text


def test_no_estimate_before_the_first_step() -> None:
    p = Progress(total=115)
    assert p.time_left() is None and p.text() == "0/115"
    p.update(0, 10.0)
    assert p.time_left() is None and p.text() == "0/115"


def test_the_time_left_is_the_mean_pace_times_the_steps_left() -> None:
    p = Progress(total=10)
    p.update(0, 100.0)
    p.update(4, 108.0)  # 2 s a step, 6 steps left
    assert p.time_left() == pytest.approx(12.0)
    assert p.text() == "4/10, about 12 s left"
    p.update(10, 120.0)
    assert p.time_left() == 0.0


def test_done_is_clamped_to_the_total() -> None:
    p = Progress(total=3)
    p.update(0, 0.0)
    p.update(7, 3.0)
    assert p.done == 3 and p.time_left() == 0.0
    p.update(-2, 4.0)
    assert p.done == 0 and p.time_left() is None


@pytest.mark.parametrize(
    ("seconds", "text"),
    [
        (0.4, "0 s"),
        (8.2, "8 s"),
        (65, "1 min 05 s"),
        (3599, "59 min 59 s"),
        (7380, "2 h 03 min"),
        (math.inf, "?"),
        (math.nan, "?"),
        (-1.0, "?"),
    ],
)
def test_duration_text(seconds: float, text: str) -> None:
    assert duration_text(seconds) == text
