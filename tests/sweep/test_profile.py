"""Ramp profiles: the shipped ones load, malformed ones are refused with the file and the problem."""

from __future__ import annotations

import math
import time
import tracemalloc
from pathlib import Path

import pytest

from rollwing_ros.sweep.profile import MAX_POINTS, PROFILE_DIR, ProfileError, load_profile


@pytest.mark.parametrize(
    "text,match",
    [
        ("name: x\n", "up is missing"),
        ("up: [5, 10]\ndown: {start: 10, stop: 5, step: -1}\n", "step must be positive"),
        ("up: [5, 1000]\ndown: [5]\n", "outside 0..100"),
        ("up: [5]\ndown: [4]\nsettle: {window: 0}\n", "settle.window must be positive"),
        ("up: [5]\ndown: [4]\nrepeats: 0\n", "repeats"),
        ("up: [5\n", "not valid YAML"),
        ("up: [5]\ndown: [4]\neta_te: {value: 90, unit: deg}\n", "45 deg"),
        # issue 26: typed values. A quoted "false" is a string (bool("false") ran the rigid case)
        ('up: [5]\ndown: [4]\nspring_locked: "false"\n', "spring_locked must be true or false"),
        ("up: [5]\ndown: [4]\nspring_locked: 0\n", "spring_locked must be true or false"),
        ('up: [5]\ndown: [4]\ncommand_surfaces: "no"\n', "command_surfaces must be true or"),
        ("up: [5]\ndown: [4]\nstuck_threshold: .nan\n", "stuck_threshold must be finite"),
        ("up: [5]\ndown: [4]\nstuck_threshold: -0.1\n", "stuck_threshold must be positive"),
        ('up: [5]\ndown: [4]\nstuck_threshold: "0.05"\n', "stuck_threshold must be a number"),
        ("up: [5]\ndown: [4]\nrepeats: .inf\n", "repeats must be a whole number"),
        ("up: [5]\ndown: [4]\nrepeats: 1.5\n", "repeats must be a whole number"),
        ("up: [5]\ndown: [4]\nrepeats: true\n", "repeats must be a whole number"),
        ("up: [5]\ndown: [4]\ngearing_ratio: .inf\n", "gearing_ratio must be finite"),
        ("up: [5]\ndown: [4]\ngearing_ratio: 11\n", "gearing_ratio = 11 is outside -10..10"),
        ("up: [5]\ndown: [4]\nsettle: {window: .nan}\n", "settle.window must be finite"),
        ("up: [5]\ndown: [4]\nsettle: {windw: 1}\n", "settle: unknown keys \\['windw'\\]"),
        ("up: [5]\ndown: [4]\nrepeat: 2\n", "unknown keys \\['repeat'\\]"),
        ("up: [5, true]\ndown: [4]\n", r"up\[1\] must be a number"),
        ("up: [5, .nan]\ndown: [4]\n", r"up\[1\] must be finite"),
        ("up: {start: 4, stop: true, step: 1}\ndown: [4]\n", "True is not a number"),
        ("name: 3\nup: [5]\ndown: [4]\n", "name must be a string"),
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


@pytest.mark.parametrize(
    "text,match",
    [
        (
            "up: {start: 4, stop: 1e9, step: 1e-9}\ndown: [4]\n",
            r"up: 999999996000000001 points \(start 4 m/s, stop 1e\+09 m/s, step 1e-09 m/s\) "
            r"exceeds the limit of 2000 points",
        ),
        (
            "up: [4]\ndown: {start: 1e9, stop: 0, step: 1e-300}\n",
            r"down: infinitely many points \(start 1e\+09 m/s, stop 0 m/s, step 1e-300 m/s\) "
            r"exceeds the limit of 2000 points",
        ),
        (
            "up: {start: 0, stop: 20.005, step: 0.01}\ndown: [4]\n",
            r"up: 2001 points \(start 0 m/s, stop 20.005 m/s, step 0.01 m/s\) exceeds the limit",
        ),
        (
            f"up: [{', '.join(['5'] * 2001)}]\ndown: [4]\n",
            "up: 2001 speeds listed exceeds the limit of 2000 points",
        ),
        (
            "up: {start: 4, stop: 32, step: 0.5}\ndown: {start: 31.5, stop: 3, step: 0.5}\n"
            "repeats: 18\n",
            r"points: \(up 57 \+ down 58\) x repeats 18 = 2070 exceeds the limit of 2000 points",
        ),
        ("up: [5]\ndown: [4]\nrepeats: 1000000000000000000\n", "exceeds the limit of 2000"),
    ],
)
def test_too_many_points_refused_naming_field_value_and_limit(
    tmp_path: Path, text: str, match: str
) -> None:
    p = tmp_path / "huge.yaml"
    p.write_text(text)
    with pytest.raises(ProfileError, match=match) as err:
        load_profile(p)
    assert str(p) in str(err.value)


def test_max_points_itself_is_allowed(tmp_path: Path) -> None:
    p = tmp_path / "fine.yaml"
    p.write_text("up: {start: 0, stop: 19.98, step: 0.01}\ndown: [4]\n")
    prof = load_profile(p)
    assert len(prof.up) == MAX_POINTS - 1 and prof.up[-1] == 19.98
    assert len(prof.points()) == MAX_POINTS
    p.write_text(f"up: [{', '.join(['5'] * (MAX_POINTS // 2))}]\ndown: [4]\nrepeats: 2\n")
    with pytest.raises(ProfileError, match="x repeats 2 = 2002 exceeds"):
        load_profile(p)


def test_huge_ramp_refused_fast_with_bounded_memory(tmp_path: Path) -> None:
    p = tmp_path / "typo.yaml"
    p.write_text("up: {start: 4, stop: 1e9, step: 1e-9}\ndown: {start: 1e9, stop: 3, step: 1e-9}\n")
    tracemalloc.start()
    t0 = time.perf_counter()
    try:
        with pytest.raises(ProfileError, match="exceeds the limit of 2000 points"):
            load_profile(p)
        elapsed = time.perf_counter() - t0
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 5e6, f"peak {peak / 1e6:.1f} MB"
    assert elapsed < 1.0


def test_shipped_profiles_are_within_max_points() -> None:
    for path in PROFILE_DIR.glob("*.yaml"):
        prof = load_profile(path)
        assert 0 < len(prof.points()) <= MAX_POINTS, path.name


def test_a_shipped_profile_is_package_data() -> None:
    from rollwing_ros.sweep.profile import shipped_profiles

    assert PROFILE_DIR.parent.name == "rollwing_ros" and PROFILE_DIR.name == "profiles"
    names = shipped_profiles()
    assert {"r0_flexible", "r1_rigid", "ref_r0_flexible", "adaptive_max_roll"} <= set(names)


def test_an_unknown_name_lists_the_shipped_profiles() -> None:
    with pytest.raises(ProfileError, match="no shipped profile 'r0_flexibel'") as err:
        load_profile("r0_flexibel")
    assert "r0_flexible" in str(err.value) and "path of a YAML file" in str(err.value)


def test_a_users_own_file_by_its_path(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "ramp.yaml").write_text("name: mine\nup: [5, 6]\ndown: [6, 5]\n")
    assert load_profile(tmp_path / "ramp.yaml").name == "mine"
    monkeypatch.chdir(tmp_path)
    assert load_profile("ramp.yaml").up == (5.0, 6.0)  # relative to the working directory
    with pytest.raises(ProfileError, match="cannot read"):
        load_profile("missing.yaml")


#: A shipped profile's text with one required field left out or mistyped (issue 24, item 4b),
#: with the field and the expectation its error must name. Before, a ramp without ``step`` was
#: "KeyError: 'step'" and a mistyped angle "ValueError: '5 deg' is not a number", no field named.
SHIPPED = (PROFILE_DIR / "r0_flexible.yaml").read_text()
UP = "up: {start: {value: 4.0, unit: m/s}, stop: {value: 32.0, unit: m/s}, step: {value: 0.5, unit: m/s}}"
ETA = "eta_te: {value: 5.0, unit: deg}"
BROKEN = {
    "no up": ((UP, ""), "up is missing", "a list of speeds or {start, stop, step}"),
    "up misspelt": ((UP, UP.replace("up:", "upp:")), "unknown keys ['upp']", "did you mean 'up'"),
    "no up.step": (
        (UP, "up: {start: 4.0, stop: 32.0}"),
        "up.step is missing",
        "expected a speed: a number in m/s or {value: X, unit: m/s}",
    ),
    "up.step not a number": (
        (UP, "up: {start: 4.0, stop: 32.0, step: half}"),
        "up.step: 'half' is not a number",
        "expected a speed",
    ),
    "up.step in another unit": (
        (UP, "up: {start: 4.0, stop: 32.0, step: {value: 1, unit: km/h}}"),
        "up.step: unit 'km/h' is not one of m/s",
        "expected a speed",
    ),
    "up.stop misspelt": (
        (UP, "up: {start: 4.0, sotp: 32.0, step: 0.5}"),
        "up: unknown keys ['sotp'] (a ramp has start, stop, step)",
        "did you mean 'stop'",
    ),
    "up a string": ((UP, "up: 4..32"), "up must be a list of speeds", "(got '4..32')"),
    "eta_te a string": (
        (ETA, "eta_te: 5 deg"),
        "eta_te: '5 deg' is not a number",
        "expected an angle: a number in rad or {value: X, unit: deg or rad}",
    ),
    "eta_te without a value": (
        (ETA, "eta_te: {unit: deg}"),
        "eta_te: a quantity needs exactly 'value' and 'unit'",
        "expected an angle",
    ),
    "settle key misspelt": (
        ("window: 1.0", "windwo: 1.0"),
        "settle: unknown keys ['windwo']",
        "did you mean 'window'",
    ),
}


@pytest.mark.parametrize("case", BROKEN)
def test_a_missing_or_mistyped_field_names_file_field_and_expectation(
    tmp_path: Path, case: str
) -> None:
    (old, new), field, expected = BROKEN[case]
    assert old in SHIPPED
    p = tmp_path / "broken.yaml"
    p.write_text(SHIPPED.replace(old, new))
    with pytest.raises(ProfileError) as err:
        load_profile(p)
    text = str(err.value)
    assert isinstance(err.value, ValueError)  # (the commands map ValueError to exit 2)
    assert text.startswith(f"{p}: ") and field in text and expected in text, text
    assert "\n" not in text and "Error:" not in text  # (no "KeyError: 'step'")
