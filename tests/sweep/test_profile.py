"""Ramp profiles: the shipped ones load, malformed ones are refused with the file and the problem."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from rollwing_ros.sweep.profile import ProfileError, load_profile


@pytest.mark.parametrize(
    "text,match",
    [
        ("name: x\n", "KeyError: 'up'"),
        ("up: [5, 10]\ndown: {start: 10, stop: 5, step: -1}\n", "step must be positive"),
        ("up: [5, 1000]\ndown: [5]\n", "outside 0..100"),
        ("up: [5]\ndown: [4]\nsettle: {window: 0}\n", "settle.window must be positive"),
        ("up: [5]\ndown: [4]\nrepeats: 0\n", "repeats"),
        ("up: [5\n", "not valid YAML"),
        ("up: [5]\ndown: [4]\neta_te: {value: 90, unit: deg}\n", "45 deg"),
    ],
)
def test_malformed_profile_names_file_and_problem(tmp_path: Path, text: str, match: str) -> None:
    p = tmp_path / "bad_profile.yaml"
    p.write_text(text)
    with pytest.raises(ProfileError, match=match) as err:
        load_profile(p)
    assert str(p) in str(err.value)


def test_shipped_profiles_load() -> None:
    for name in ("r0_flexible", "r1_flexible", "r-1_flexible", "r0_rigid", "r1_rigid", "r-1_rigid"):
        prof = load_profile(name)
        assert prof.up[0] < prof.up[-1] and prof.down[0] > prof.down[-1]
        assert math.isclose(prof.eta_te, math.radians(5.0))


def test_points_rise_then_fall_and_repeat(tmp_path: Path) -> None:
    p = tmp_path / "p.yaml"
    p.write_text("up: [5, 10]\ndown: [8]\nrepeats: 2\n")
    assert load_profile(p).points() == [(0, 5.0), (0, 10.0), (1, 8.0)] * 2
