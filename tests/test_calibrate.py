"""python -m rollwing_ros.calibrate: the twin's reference bags give back the twin's parameters
within the reported intervals; the paper's speeds file; a params file the twin takes as it is;
and every bad input refused with a clear message (exit 2), never a traceback or a NaN."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from calibration.bag_copies import REF, copy_bag

from rollwing_ros import calibrate
from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.calibration.speeds import PAPER_SPEEDS
from rollwing_ros.calibration.stick_model import StickModel, starting_point
from rollwing_ros.config.params_file import read_params_file
from rollwing_ros.interfaces.rig_description import RigDescription
from rollwing_ros.rig.twin_config import twin_from_dict
from rollwing_ros.ros.nodes import rig_params

BAGS = sorted(p for p in REF.iterdir() if p.is_dir())


def no_nan(text: str):
    def refuse(c: str):
        raise AssertionError(f"{c} in the JSON")

    return json.loads(text, parse_constant=refuse)


@pytest.fixture(scope="module")
def truth() -> dict[str, float]:
    cfg = load_config("experimental_rig")
    return starting_point(StickModel(cfg), cfg, twin_from_dict(cfg.extra["twin"]))


#: Where the fit starts: away from the shipped values the reference bags were recorded with.
AWAY = {
    "torsional_stiffness": 1.2,
    "friction.breakaway_moment": 0.8,
    "friction.sliding_moment": 1.25,
}


def test_the_twins_own_bags_give_back_its_parameters(tmp_path: Path, truth, capsys) -> None:
    """The reference bags were recorded by the twin with the shipped parameters over ROS. The
    fit starts away from them (stiffness +20 %, friction -20 / +25 %, surfaces 0.85); every fitted
    value lies within its interval of them, every interval is narrow (a fit that returned its
    start would fail), and the params file is one the twin takes."""
    out = tmp_path / "cal"
    start = {n: truth[n] * f for n, f in AWAY.items()}
    start |= {"effectiveness.trailing_edge": 0.85, "effectiveness.leading_edge": 0.85}
    params = tmp_path / "start.yaml"
    params.write_text(yaml.safe_dump({"rollwing_sim": {"ros__parameters": start}}))
    argv = [*map(str, BAGS), "--params-file", str(params), "--form", "twin"]
    assert calibrate.main([*argv, "--out", str(out)]) == 0
    s = no_nan((out / "calibration.json").read_text())
    assert set(s["fitted"]) == set(calibrate.DEFAULT_FIT) and not s["held"]
    for name, f in s["fitted"].items():
        assert f["start"] == pytest.approx(start[name]), (name, f)
        assert abs(f["value"] - truth[name]) <= f["ci95"], (name, f, truth[name])
        assert f["ci95"] <= 0.1 * abs(truth[name]), (name, f)
        lo, hi = f["interval95"]
        assert lo <= f["value"] <= hi
    assert s["rms"]["roll_rate_after"] < 0.01  # rad/s
    params = read_params_file(out / "calibration.yaml")
    rig_params.check_overrides(params, "calibration.yaml")
    assert params["friction.breakaway_moment"] == s["fitted"]["friction.breakaway_moment"]["value"]
    assert (out / "calibration.png").stat().st_size > 10_000
    assert "torsional_stiffness = " in capsys.readouterr().out


def test_the_papers_speeds(tmp_path: Path) -> None:
    out = tmp_path / "paper"
    argv = ["--speeds", "paper", "--form", "breakaway_sliding", "--quiet", "--steps", "100"]
    assert calibrate.main([*argv, "--out", str(out)]) == 0
    s = no_nan((out / "calibration.json").read_text())
    assert "effectiveness.trailing_edge" in s["held"]  # only its ratio to the friction
    # the r = -1 falling stop read as the top of a stuck band by default ...
    assert any("19.10 m/s" in why and "band" in why for why in s["readings"]) and not s["excluded"]
    assert {r["run"] for r in s["events"]} == {"r0_flexible", "r1_flexible", "r-1_flexible"}
    # ... or as the wing at rest for good: left out, and said so
    rest = tmp_path / "rest"
    assert calibrate.main([*argv, "--stop-above-start", "rest", "--out", str(rest)]) == 0
    s = no_nan((rest / "calibration.json").read_text())
    assert any("19.10 m/s" in why for why in s["excluded"])
    assert "left out" in (rest / "calibration.md").read_text()


def _description(**params) -> RigDescription:
    return RigDescription("experimental_rig", 0, 0.0, 20.0, params)


@pytest.fixture(scope="module")
def bad_bags(tmp_path_factory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("bags")
    src = REF / "ref_r0_flexible"
    other = RigDescription("numerical_study", 0, 0.0, 20.0, {})
    # the first 5 s of the bag's 15.5 are enough to be refused; 10 s to be calibrated on
    return {
        "no_tunnel": copy_bag(src, d / "no_tunnel", leave_out=("/tunnel/state",), seconds=5),
        "no_r30a": copy_bag(src, d / "no_r30a", leave_out=("/r30a", "/r30a/block"), seconds=5),
        "no_wing": copy_bag(src, d / "no_wing", leave_out=("/wing/state",), seconds=5),
        "other_rig": copy_bag(src, d / "other_rig", description=other, seconds=5),
        "other_value": copy_bag(
            src, d / "other_value", description=_description(air_density=1.0), seconds=5
        ),
        "same_rig": copy_bag(
            src, d / "same_rig", description=_description(air_density=1.225), seconds=10
        ),
    }


def test_a_bag_with_a_matching_description_is_taken(tmp_path: Path, bad_bags) -> None:
    out = tmp_path / "ok"
    assert calibrate.main([str(bad_bags["same_rig"]), "--out", str(out), "--quiet"]) == 0
    s = no_nan((out / "calibration.json").read_text())
    assert s["inputs"]["config"] == "experimental_rig"
    assert "effectiveness.leading_edge" in s["held"]  # r = 0: nothing acts on it
    assert s["fitted"]["torsional_stiffness"]["recorded"] == pytest.approx(0.3138128)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ([], "give at least one bag or --speeds"),
        (["--speeds", "paper", "--fit", "stiffness"], "--fit: unknown parameter(s) stiffness"),
        (["nowhere"], "nowhere"),
        (["@no_tunnel"], "no /tunnel/state in the bag: the tunnel's speed is unknown"),
        (["@no_r30a"], "no /r30a in the bag: the roll rate is unknown"),
        (["@no_wing"], "the surfaces are unknown"),
        (
            ["@other_rig", "--config", "experimental_rig"],
            "recorded with the rig configuration 'numerical_study'",
        ),
        (["@same_rig", "@other_rig"], "recorded with the rig configuration 'numerical_study'"),
        (["@other_value"], "recorded with air_density = 1.0"),
        (
            ["--speeds", "paper", "--params-file", "@params_unknown"],
            "did you mean 'torsional_stiffness'",
        ),
        (["--speeds", "paper", "--params-file", "@params_range"], "outside its range"),
        (["--speeds", "paper", "--params-file", "@params_node"], "no parameters for rollwing_sim"),
        (["--speeds", "@speeds_missing"], "missing gearing_ratio"),
        (["--speeds", "paper", "--window", "0"], "must be positive"),
    ],
)
def test_bad_input_is_refused_with_a_reason(
    tmp_path: Path, bad_bags, capsys, args, message
) -> None:
    files = {
        "params_unknown": {"rollwing_sim": {"ros__parameters": {"torsional_stifness": 0.3}}},
        "params_range": {"rollwing_sim": {"ros__parameters": {"torsional_stiffness": -1.0}}},
        "params_node": {"other_node": {"ros__parameters": {}}},
    }
    paths = dict(bad_bags)
    for name, content in files.items():
        paths[name] = tmp_path / f"{name}.yaml"
        paths[name].write_text(yaml.safe_dump(content))
    speeds = yaml.safe_load(PAPER_SPEEDS.read_text())
    del speeds["runs"][1]["gearing_ratio"]
    paths["speeds_missing"] = tmp_path / "speeds.yaml"
    paths["speeds_missing"].write_text(yaml.safe_dump(speeds))
    argv = [str(paths[a[1:]]) if a.startswith("@") else a for a in args]
    assert calibrate.main([*argv, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err, err
    assert not (tmp_path / "out" / "calibration.json").exists()
