"""The main job end to end: launcher, twin, sweep, recorder, comparison (real processes, real DDS)."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import pytest

from rollwing_ros import experiment

pytestmark = pytest.mark.ros

QUICK = """name: quick
eta_te: {value: 5.0, unit: deg}
gearing_ratio: 0.0
spring_locked: false
up: [8.0, 11.0, 15.0]
down: [12.0, 6.0, 4.0]
settle: {tolerance: 0.02, window: 1.0, dwell: 1.0, max_wait: 20.0, speed_tolerance: 0.05}
"""


def run_experiment(tmp_path: Path, profile: str, name: str, *extra: str) -> int:
    """The experiment command on a profile written here, quiet, its bag in tmp_path/name."""
    prof = tmp_path / f"{name}.yaml"
    prof.write_text(profile)
    return experiment.main(
        ["--profile", str(prof), "--bags", str(tmp_path), "--name", name, "--quiet", *extra]
    )


def test_short_experiment_leaves_bag_and_comparison(tmp_path: Path) -> None:
    rc = run_experiment(tmp_path, QUICK, "quick")
    assert rc == 0
    bag = tmp_path / "quick"
    assert (bag / "metadata.yaml").exists() and (bag / "quick_0.mcap").exists()
    res = json.loads((bag / "comparison.json").read_text())[0]
    assert res["recorded_result"]["profile"] == "quick"
    assert [p["stuck"] for p in res["points"]] == [True, False, False, False, False, True]
    assert (bag / "comparison.png").stat().st_size > 10_000


def test_failing_process_stops_the_others_and_says_which(tmp_path: Path, capsys) -> None:
    rc = run_experiment(
        tmp_path, QUICK, "broken", "--sim-param", "config:=/nonexistent/rig.yaml", "--timeout", "60"
    )
    assert rc == 1
    err = capsys.readouterr().err
    assert "the sim node exited with code 2" in err
    assert "/nonexistent/rig.yaml: cannot read" in err


def test_malformed_profile_is_refused_before_anything_starts(tmp_path: Path, capsys) -> None:
    prof = tmp_path / "bad.yaml"
    prof.write_text("up: [5]\n")
    assert experiment.main(["--profile", str(prof), "--bags", str(tmp_path)]) == 2
    assert str(prof) in capsys.readouterr().err


@pytest.mark.slow
def test_default_experiment_shows_the_start_stop_hysteresis(tmp_path: Path) -> None:
    """The paper's r = 0 flexible test: start 10.3 m/s rising, stop 5.4 m/s falling (within 10 %),
    held still by friction around reversal inside the paper's theory band 21.5-25 m/s widened by 10 %."""
    assert experiment.main(["--bags", str(tmp_path), "--name", "default", "--quiet"]) == 0
    res = json.loads((tmp_path / "default" / "comparison.json").read_text())[0]
    ex = res["extracted"]
    assert ex["start_speed"] > ex["stop_speed"]
    assert ex["start_speed"] == pytest.approx(10.3, rel=0.10)
    assert ex["stop_speed"] == pytest.approx(5.4, rel=0.10)
    lo, hi = 21.5 * 0.9, 25.0 * 1.1
    bands = [
        b for b in (ex["friction_band_rising"], ex["friction_band_falling"]) if b[0] is not None
    ]
    assert bands
    for b in bands:
        assert lo <= b[0] <= b[1] <= hi
    assert not math.isnan(ex["reversal_speed_rising"])


ADAPTIVE = """name: adaptive_quick
command_surfaces: false
up: [20.0, 24.0, 26.0, 30.0]
down: [22.0]
settle: {tolerance: 0.02, window: 1.0, dwell: 1.0, max_wait: 20.0, speed_tolerance: 0.05}
"""


def test_gearing_node_drives_the_twin_and_the_twin_follows_the_model(tmp_path: Path) -> None:
    """Issue 6 over ROS 2: the sweep ramps the tunnel, the gearing node sets the surfaces; the
    twin's steady roll rates are within 5 % of the model at the same speeds and rotations, the roll
    keeps its sign through the fixed-gearing reversal, and eta_te flips once on the way up."""
    from rollwing_ros.bag.reader import read_bag

    rc = run_experiment(tmp_path, ADAPTIVE, "adaptive", "--gearing", "max_roll")
    assert rc == 0
    res = json.loads((tmp_path / "adaptive" / "comparison.json").read_text())[0]
    gear = res["gearing"]
    assert gear["max_deviation"] < 0.05
    assert all(p["roll_rate"] > 0 for p in res["points"])
    cmds = read_bag(tmp_path / "adaptive", ["/surfaces/command"]).topic("/surfaces/command")
    te = [m.eta_te for _, m in cmds]
    assert max(abs(v) for v in te) <= math.radians(5.0) + 1e-12
    signs = [v > 0 for v in te if abs(v) > 1e-9]
    assert sum(a != b for a, b in itertools.pairwise(signs)) == 2  # up through 24.9, down again
