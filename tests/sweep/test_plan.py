"""A ramp profile against the rig's limits: every problem named with its field, value and limit."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from rollwing_ros.aeroelastic.config import CONFIG_DIR, load_config
from rollwing_ros.rig.twin_config import twin_from_dict
from rollwing_ros.sweep.plan import (
    MIN_STATE_SAMPLES,
    MIN_WINDOW_SAMPLES,
    PlanError,
    RigLimits,
    check_plan,
    require_runnable,
    rig_limits,
)
from rollwing_ros.sweep.profile import MAX_POINTS, PROFILE_DIR, RampProfile, load_profile

#: rollwing_ros/profiles/r0_flexible.yaml, field by field (each test changes one or two).
R0_FLEXIBLE = {
    "name": "bad",
    "eta_te": "{value: 5.0, unit: deg}",
    "gearing_ratio": "0",
    "spring_locked": "false",
    "up": "{start: {value: 4.0, unit: m/s}, stop: {value: 32.0, unit: m/s}, "
    "step: {value: 0.5, unit: m/s}}",
    "down": "{start: {value: 31.5, unit: m/s}, stop: {value: 3.0, unit: m/s}, "
    "step: {value: 0.5, unit: m/s}}",
    "settle": "{tolerance: 0.02, window: 1.0, dwell: 1.5, max_wait: 20.0, speed_tolerance: 0.05}",
    "stuck_threshold": "0.05",
    "repeats": "1",
}


def write_profile(tmp_path: Path, **changes: str) -> Path:
    """r0_flexible with some fields replaced (YAML text), written to tmp_path."""
    fields = {**R0_FLEXIBLE, **changes}
    p = tmp_path / "bad_profile.yaml"
    p.write_text("".join(f"{k}: {v}\n" for k, v in fields.items()))
    return p


@pytest.fixture(scope="module")
def limits() -> RigLimits:
    return rig_limits(r30a_rate=1000.0)


def problems(tmp_path: Path, limits: RigLimits, **changes: str) -> list[str]:
    return check_plan(load_profile(write_profile(tmp_path, **changes)), limits)


def test_limits_come_from_the_rig_configuration() -> None:
    twin = twin_from_dict(load_config("experimental_rig").extra.get("twin"))
    lim = rig_limits()
    assert lim == RigLimits.from_twin(twin)
    assert lim.max_speed == twin.tunnel.max_speed
    assert lim.max_deflection == twin.max_deflection
    assert lim.r30a_rate == twin.r30a.sample_rate
    assert lim.state_rate == 100.0 and lim.max_points == MAX_POINTS


def test_a_config_path_gives_that_rigs_limits(tmp_path: Path) -> None:
    src = CONFIG_DIR / "experimental_rig.yaml"
    text = src.read_text().replace(
        "max_speed: {value: 40.0, unit: m/s}", "max_speed: {value: 25.0, unit: m/s}"
    )
    assert text != src.read_text()
    cfg = tmp_path / "slow_tunnel.yaml"
    cfg.write_text(text)
    assert rig_limits(cfg).max_speed == 25.0


@pytest.mark.parametrize("name", sorted(p.stem for p in PROFILE_DIR.glob("*.yaml")))
def test_shipped_profiles_are_runnable(name: str, limits: RigLimits) -> None:
    assert check_plan(load_profile(name), limits) == []


def test_shipped_profiles_include_the_reference_ones() -> None:
    names = {p.stem for p in PROFILE_DIR.glob("*.yaml")}
    assert {"r0_flexible", "ref_r0_flexible", "ref_r1_flexible", "ref_r-1_flexible"} <= names


def test_speed_above_the_top_speed(tmp_path: Path, limits: RigLimits) -> None:
    up = "{start: 4.0, stop: 60.0, step: 1.0}"
    down = "{start: 59.0, stop: 3.0, step: 1.0}"
    got = problems(tmp_path, limits, up=up, down=down)
    assert got == [
        "up: 41.0 m/s exceeds the tunnel's top speed 40.0 m/s (twin.tunnel.max_speed); "
        "20 of 57 up speeds lie outside 0..40.0 m/s",
        "down: 59.0 m/s exceeds the tunnel's top speed 40.0 m/s (twin.tunnel.max_speed); "
        "19 of 57 down speeds lie outside 0..40.0 m/s",
    ]


def test_a_listed_speed_above_the_top_speed(tmp_path: Path, limits: RigLimits) -> None:
    (msg,) = problems(tmp_path, limits, up="[5, 20, 45, 50]", down="[10]")
    assert msg.startswith("up: 45.0 m/s exceeds the tunnel's top speed 40.0 m/s")
    assert "2 of 4 up speeds" in msg


def test_the_top_speed_itself_is_allowed(tmp_path: Path, limits: RigLimits) -> None:
    assert problems(tmp_path, limits, up="[5, 40]", down="[40, 5]") == []


def test_negative_speed_of_a_profile_built_in_code(limits: RigLimits) -> None:
    prof = load_profile("r0_flexible")
    bad = RampProfile(**{**prof.__dict__, "down": (10.0, -1.0)})
    (msg,) = check_plan(bad, limits)
    assert msg.startswith("down: -1.0 m/s is outside 0..40.0 m/s")


def test_override_lowers_the_top_speed() -> None:
    prof = load_profile("r0_flexible")
    lim = rig_limits(overrides={"tunnel.max_speed": "30.0"}, r30a_rate=1000.0)
    assert lim.max_speed == 30.0
    got = check_plan(prof, lim)
    assert len(got) == 2
    assert got[0].startswith("up: 30.5 m/s exceeds the tunnel's top speed 30.0 m/s")
    assert "4 of 57 up speeds" in got[0]
    assert got[1].startswith("down: 31.5 m/s exceeds the tunnel's top speed 30.0 m/s")
    assert check_plan(prof, rig_limits(overrides={"tunnel.max_speed": 32})) == []


def test_overrides_set_every_limit_and_ignore_other_keys() -> None:
    lim = rig_limits(
        overrides={
            "tunnel.max_speed": 30,
            "max_deflection": "0.1",
            "r30a.sample_rate": "2000",
            "state_rate": 50,
            "time_scale": "fast",
            "seed": 3,
        }
    )
    assert lim == RigLimits(30.0, 0.1, 2000.0, 50.0)


def test_overrides_win_over_the_rate_arguments() -> None:
    lim = rig_limits(overrides={"r30a.sample_rate": 2000, "state_rate": 50}, r30a_rate=10.0)
    assert (lim.r30a_rate, lim.state_rate) == (2000.0, 50.0)


@pytest.mark.parametrize(
    "key,value,match",
    [
        ("tunnel.max_speed", "fast", "override tunnel.max_speed='fast'"),
        ("tunnel.max_speed", -3, "override tunnel.max_speed=-3: tunnel max speed must be > 0"),
        ("max_deflection", 20, r"override max_deflection=20: .*\(0, 45\] deg"),
        ("r30a.sample_rate", "0", "override r30a.sample_rate='0'"),
        ("state_rate", "nan", "override state_rate='nan'"),
    ],
)
def test_bad_override_is_refused(key: str, value: object, match: str) -> None:
    with pytest.raises(PlanError, match=match):
        rig_limits(overrides={key: value})


def test_trailing_edge_deflection_above_the_limit(tmp_path: Path, limits: RigLimits) -> None:
    got = problems(tmp_path, limits, eta_te="{value: 30.0, unit: deg}")
    assert got == [
        "eta_te: 30.0 deg exceeds the rig's deflection limit 20.0 deg (twin.max_deflection)"
    ]


def test_negative_deflection_is_judged_by_its_size(tmp_path: Path, limits: RigLimits) -> None:
    (msg,) = problems(tmp_path, limits, eta_te="{value: -25.0, unit: deg}")
    assert msg.startswith("eta_te: -25.0 deg exceeds the rig's deflection limit 20.0 deg")


def test_geared_leading_edge_deflection_above_the_limit(tmp_path: Path, limits: RigLimits) -> None:
    got = problems(tmp_path, limits, gearing_ratio="5")
    assert got == [
        "eta_le (gearing_ratio 5 x eta_te 5 deg): 25.0 deg exceeds the rig's deflection limit "
        "20.0 deg (twin.max_deflection)"
    ]


def test_deflection_at_the_limit_is_allowed(tmp_path: Path, limits: RigLimits) -> None:
    assert problems(tmp_path, limits, eta_te="{value: 20.0, unit: deg}", gearing_ratio="-1") == []


def test_deflection_not_checked_when_another_node_sets_the_surfaces(
    tmp_path: Path, limits: RigLimits
) -> None:
    got = problems(tmp_path, limits, eta_te="{value: 30.0, unit: deg}", command_surfaces="false")
    assert got == []


def test_override_lowers_the_deflection_limit(tmp_path: Path) -> None:
    lim = rig_limits(overrides={"max_deflection": math.radians(4.0)})
    (msg,) = problems(tmp_path, lim)
    assert msg == "eta_te: 5.0 deg exceeds the rig's deflection limit 4.0 deg (twin.max_deflection)"


def test_window_too_short_for_the_r30a_rate(tmp_path: Path) -> None:
    lim = rig_limits(overrides={"r30a.sample_rate": "200"})
    (msg,) = problems(tmp_path, lim, settle="{window: 0.05, dwell: 1.5, max_wait: 20.0}")
    assert msg == (
        "settle.window: 0.05 s at the R30A's 200.0 Hz (twin.r30a.sample_rate) holds 10 samples, "
        f"fewer than the {MIN_WINDOW_SAMPLES} a steady point needs"
    )


def test_window_too_short_for_the_state_rate(tmp_path: Path) -> None:
    lim = rig_limits(overrides={"state_rate": "10"}, r30a_rate=1000.0)
    (msg,) = problems(tmp_path, lim, settle="{window: 0.3, dwell: 1.5, max_wait: 20.0}")
    assert msg == (
        "settle.window: 0.3 s at the tunnel-state rate 10.0 Hz (state_rate) holds 3 samples, "
        f"fewer than the {MIN_STATE_SAMPLES} the steady-point analysis needs"
    )


def test_window_exactly_at_the_sample_minimum_is_allowed(tmp_path: Path) -> None:
    lim = RigLimits(40.0, math.radians(20.0), r30a_rate=1000.0, state_rate=100.0)
    assert problems(tmp_path, lim, settle="{window: 0.04, dwell: 1.5, max_wait: 20.0}") == []


def test_low_r30a_rate_rejects_the_shipped_window() -> None:
    lim = rig_limits(overrides={"r30a.sample_rate": 10})
    (msg,) = check_plan(load_profile("r0_flexible"), lim)
    assert "settle.window: 1.0 s at the R30A's 10.0 Hz" in msg and "holds 10 samples" in msg


def test_window_must_fit_in_max_wait(tmp_path: Path, limits: RigLimits) -> None:
    (msg,) = problems(tmp_path, limits, settle="{window: 1.0, dwell: 1.5, max_wait: 2.0}")
    assert msg == (
        "settle.window: dwell 1.5 s + window 1.0 s = 2.5 s exceeds settle.max_wait 2.0 s: "
        "every point would be taken unsettled at its first window"
    )


def test_too_many_points_for_the_limits(tmp_path: Path) -> None:
    lim = RigLimits(40.0, math.radians(20.0), 1000.0, max_points=200)
    (msg,) = problems(tmp_path, lim, repeats="2")
    assert msg == "points: (up 57 + down 58) x repeats 2 = 230 exceeds the limit of 200 points"


def test_every_problem_is_listed(tmp_path: Path, limits: RigLimits) -> None:
    got = problems(
        tmp_path,
        limits,
        eta_te="{value: 30.0, unit: deg}",
        gearing_ratio="1",
        up="[5, 50]",
        down="[45, 5]",
        settle="{window: 0.01, dwell: 1.5, max_wait: 1.0}",
    )
    assert [m.split(":")[0] for m in got] == [
        "up",
        "down",
        "eta_te",
        "eta_le (gearing_ratio 1 x eta_te 30 deg)",
        "settle.window",
        "settle.window",
        "settle.window",
    ]


def test_require_runnable_names_the_profile_and_joins_the_problems(
    tmp_path: Path, limits: RigLimits
) -> None:
    p = write_profile(tmp_path, eta_te="{value: 30.0, unit: deg}", up="[5, 50]")
    prof = load_profile(p)
    with pytest.raises(PlanError) as err:
        require_runnable(prof, limits, source=p)
    msg = str(err.value)
    assert msg.startswith(f"ramp profile bad ({p}) cannot run on this rig: ")
    assert "up: 50.0 m/s exceeds" in msg and "; eta_te: 30.0 deg exceeds" in msg
    with pytest.raises(PlanError, match=r"^ramp profile bad cannot run"):
        require_runnable(prof, limits)
    assert isinstance(err.value, ValueError)


def test_require_runnable_passes_a_runnable_profile(limits: RigLimits) -> None:
    require_runnable(load_profile("r0_flexible"), limits)


@pytest.mark.parametrize(
    "field,value",
    [
        ("max_speed", 0.0),
        ("max_deflection", -0.1),
        ("r30a_rate", math.nan),
        ("state_rate", math.inf),
        ("max_points", 0),
    ],
)
def test_rig_limits_validate(field: str, value: float) -> None:
    base = {"max_speed": 40.0, "max_deflection": 0.3, "r30a_rate": 1000.0}
    with pytest.raises(ValueError, match=field):
        RigLimits(**{**base, field: value})
