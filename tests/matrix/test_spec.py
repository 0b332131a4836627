"""rollwing_ros/matrix/spec.py: the paper's matrix, matrix files, and what they refuse."""

from __future__ import annotations

from pathlib import Path

import pytest

from rollwing_ros.matrix.spec import MatrixError, Run, load_matrix, paper_matrix
from rollwing_ros.sweep.profile import load_profile


def test_the_paper_matrix_is_its_six_tunnel_tests() -> None:
    m = paper_matrix()
    assert load_matrix("paper") == m
    settings = set()
    for r in m.runs:
        p = load_profile(r.profile)
        settings.add((p.gearing_ratio, p.spring_locked))
    assert settings == {(r, locked) for r in (-1.0, 0.0, 1.0) for locked in (False, True)}


def test_a_matrix_file_with_profiles_sim_parameters_and_gearing(tmp_path: Path) -> None:
    prof = tmp_path / "short.yaml"
    prof.write_text(
        "name: short\neta_te: {value: 5.0, unit: deg}\ngearing_ratio: 0.0\nspring_locked: false\n"
        "up: [8.0, 11.0]\ndown: [6.0]\n"
    )
    (tmp_path / "cal.yaml").write_text("rollwing_sim:\n  ros__parameters: {}\n")
    f = tmp_path / "m.yaml"
    f.write_text(
        "name: mine\nruns:\n"
        "  - {profile: short.yaml, sim: {torsional_stiffness: 0.25, reliable_sensors: true}}\n"
        "  - {name: r1, profile: r1_flexible, params_file: cal.yaml}\n"
        "  - {name: geared, profile: adaptive_max_roll, gearing: {mode: max_roll}}\n"
    )
    m = load_matrix(f)
    assert m.name == "mine" and [r.name for r in m.runs] == ["short", "r1", "geared"]
    short, r1, geared = m.runs
    assert short.profile == str(prof)
    assert short.experiment_args() == [
        "--profile",
        str(prof),
        "--name",
        "short",
        "--sim-param",
        "torsional_stiffness:=0.25",
        "--sim-param",
        "reliable_sensors:=true",
    ]
    assert r1.experiment_args()[-2:] == ["--params-file", str(tmp_path / "cal.yaml")]
    assert geared.experiment_args()[-2:] == ["--gearing", "max_roll"]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("runs: []\n", "non-empty list 'runs'"),
        ("- a\n", "expected a mapping at the top level"),
        ("runs: [{profile: r0_flexible}]\nextra: 1\n", "unknown key(s) extra"),
        ("runs: [{profle: r0_flexible}]\n", "unknown key 'profle'; did you mean 'profile'?"),
        ("runs: [{name: x}]\n", "run 1: no 'profile'"),
        ("runs: [{profile: no_such_profile}]\n", "run 1: "),
        ("runs: [r0_flexible]\n", "a run is a mapping"),
        ("runs: [{profile: r0_flexible, name: 'a/b'}]\n", "letters, digits"),
        ("runs: [{profile: r0_flexible}, {profile: r0_flexible}]\n", "two runs are named"),
        ("runs: [{profile: r0_flexible, sim: [1]}]\n", "'sim' is a mapping"),
        ("runs: [{profile: r0_flexible, sim: {a: .nan}}]\n", "sim parameter a = nan"),
        ("runs: [{profile: r0_flexible, sim: {a: [1]}}]\n", "sim parameter a: a number"),
        ("runs: [{profile: r0_flexible, params_file: nope.yaml}]\n", "no such file"),
        ("runs: [{profile: r0_flexible, gearing: {mode: fast}}]\n", "'gearing' needs a mode"),
        ("runs: [: bad\n", "not valid YAML"),
    ],
)
def test_a_matrix_that_cannot_run_is_refused_by_name(
    tmp_path: Path, text: str, message: str
) -> None:
    f = tmp_path / "m.yaml"
    f.write_text(text)
    with pytest.raises(MatrixError, match=None) as err:
        load_matrix(f)
    assert message in str(err.value)


def test_a_missing_file_and_too_many_runs(tmp_path: Path) -> None:
    with pytest.raises(MatrixError, match="cannot read"):
        load_matrix(tmp_path / "none.yaml")
    f = tmp_path / "big.yaml"
    f.write_text(
        "runs:\n" + "".join(f"  - {{name: r{i}, profile: r0_flexible}}\n" for i in range(101))
    )
    with pytest.raises(MatrixError, match="101 runs: at most 100"):
        load_matrix(f)


def test_booleans_reach_the_experiment_as_ros_values() -> None:
    r = Run("x", "r0_flexible", {"reliable_sensors": False, "state_rate": 20})
    assert r.experiment_args()[-3:] == ["reliable_sensors:=false", "--sim-param", "state_rate:=20"]
