"""The package as a user installs it: ``pip install .`` into an empty venv, the interface build
(tests/installation.py, started in the background when this file is collected), then the main
job and compare through the console scripts, in a directory outside the source tree.

The run is a tunnel test of the paper's r = 0 flexible setting through the points that decide
its hysteresis (start, stop, the friction band at reversal), so its physics is checked here too,
on the installed package rather than on the source tree.
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import tomllib
from pathlib import Path

import pytest
from installation import REPO, Installation

pytestmark = [pytest.mark.ros, pytest.mark.slow]

#: r = 0 flexible (rollwing_ros/profiles/r0_flexible.yaml) through the start (paper 10.3 m/s
#: rising), the friction band at reversal (paper theory 21.5-25 m/s) and the stop (paper 5.4 m/s
#: falling), at the main job's settle rule: a third of its points.
HYSTERESIS = """name: r0_hysteresis
eta_te: {value: 5.0, unit: deg}
gearing_ratio: 0.0
spring_locked: false
up: [4.0, 8.0, 9.0, 9.5, 10.0, 10.5, 11.0, 11.5, 12.0, 15.0, 20.0, 22.0, 23.0, 24.0, 24.5, 25.0, 25.5, 26.0, 26.5, 27.0, 28.0, 30.0]
down: [27.0, 26.0, 25.5, 25.0, 24.5, 24.0, 23.5, 23.0, 22.0, 20.0, 15.0, 10.0, 8.0, 7.0, 6.5, 6.0, 5.5, 5.0, 4.5, 4.0, 3.0]
settle: {tolerance: 0.02, window: 1.0, dwell: 1.5, max_wait: 20.0, speed_tolerance: 0.05}
stuck_threshold: 0.05
"""


def run(cmd: list[str], inst: Installation, cwd: Path, timeout: float) -> str:
    """Run ``cmd`` with the installation's environment; its output, or a failure that shows it."""
    p = subprocess.run(
        cmd, env=inst.env, cwd=cwd, capture_output=True, text=True, timeout=timeout, check=False
    )
    assert p.returncode == 0, (
        f"{' '.join(cmd)} exited {p.returncode}:\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}"
    )
    return p.stdout + p.stderr


@pytest.fixture
def installed(installation: Installation, tmp_path: Path) -> tuple[Installation, Path]:
    """The installation, and a working directory outside the sources."""
    assert not installation.failure, installation.failure
    return installation, tmp_path


def test_the_runtime_needs_only_the_project_dependencies() -> None:
    """What the package imports at run time is in [project.dependencies]; the dev extra holds
    only what tests and lint need."""
    meta = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    deps = " ".join(meta["dependencies"])
    for need in ("rosbags", "mcap-ros2-support", "mcap", "foxglove-sdk", "numba", "pyyaml"):
        assert need in deps, need
    dev = {d.split(">")[0].split("=")[0] for d in meta["optional-dependencies"]["dev"]}
    assert dev <= {"pytest", "pytest-xdist", "ruff", "mypy", "types-PyYAML", "websockets"}, dev


def test_every_console_script_answers_help(installed: tuple[Installation, Path]) -> None:
    inst, work = installed
    scripts = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["scripts"]
    assert len(scripts) >= 11 and all(name.startswith("rollwing-") for name in scripts)
    procs = {
        name: subprocess.Popen(
            [str(inst.venv / "bin" / name), "--help"],
            env=inst.env,
            cwd=work,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        for name in scripts
    }
    for name, p in procs.items():
        out, _ = p.communicate(timeout=300)
        assert p.returncode == 0 and "usage" in out.lower() and "Traceback" not in out, (name, out)


def test_the_package_data_is_installed(installed: tuple[Installation, Path]) -> None:
    inst, work = installed
    code = (
        "from rollwing_ros.sweep.profile import shipped_profiles, PROFILE_DIR;"
        "from rollwing_ros.ros.nodes.bridge import layout_path;"
        "from rollwing_ros.aeroelastic.config import load_config;"
        "from rollwing_ros.calibration.speeds import PAPER_SPEEDS;"
        "print(PROFILE_DIR, layout_path().is_file(), load_config('numerical_study') is not None,"
        " PAPER_SPEEDS.is_file());"
        "print(*shipped_profiles());"
        "from rollwing_ros.ros.plumbing.launch_file import shipped_launch_files;"
        "print(*shipped_launch_files())"
    )
    out = run([str(inst.venv / "bin" / "python"), "-c", code], inst, work, 120)
    where, names, launch_files = out.splitlines()[:3]
    assert where.startswith(str(inst.venv)) and where.endswith(" True True True"), where
    assert {"r0_flexible", "r1_rigid", "r-1_flexible", "adaptive_max_roll"} <= set(names.split())
    assert launch_files.split() == ["experiment", "two_twins"]


def test_the_installed_main_job_and_compare(installed: tuple[Installation, Path]) -> None:
    """The experiment from the installed package on a profile file of the user's: start 10.3 m/s
    rising, stop 5.4 m/s falling (within 10 %), held still by friction around reversal inside
    the paper's theory band 21.5-25 m/s widened by 10 %; then compare on a recorded bag."""
    inst, work = installed
    (work / "hysteresis.yaml").write_text(HYSTERESIS)
    cmd = [str(inst.venv / "bin" / "rollwing-experiment"), "--profile", "hysteresis.yaml"]
    run([*cmd, "--name", "r0", "--quiet"], inst, work, 900)
    res = json.loads((work / "bags" / "r0" / "comparison.json").read_text())[0]
    assert res["complete"], res["incomplete"]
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

    # the run held against the twin: calibrated, it gives back the twin's parameters within the
    # intervals (r = 0: the leading edge is held, nothing acts on it). (Shadow replay has its
    # own tests, tests/shadow_replay, and its --help is checked with every console script.)
    # The fit starts away from the truth (a params file: stiffness +20 %, sliding -25 %) and
    # the intervals must be narrow, so a fit that returns its start fails.
    recorded = work / "bags" / "r0"
    cal = work / "cal"
    start = work / "start.yaml"
    start.write_text(
        "rollwing_sim:\n  ros__parameters:\n"
        "    torsional_stiffness: 0.3766\n    friction.sliding_moment: 0.00144\n"
    )
    run(
        [
            str(inst.venv / "bin" / "rollwing-calibrate"),
            str(recorded),
            "--params-file",
            str(start),
            "--out",
            str(cal),
        ],
        inst,
        work,
        300,
    )
    c = json.loads((cal / "calibration.json").read_text())
    assert "effectiveness.leading_edge" in c["held"]
    for name in ("torsional_stiffness", "friction.sliding_moment"):
        f = c["fitted"][name]
        assert f["start"] != f["recorded"], (name, f)
        assert abs(f["value"] - f["recorded"]) <= f["ci95"] <= 0.1 * f["recorded"], (name, f)

    # compare from the installed package on a reference bag (copied: nothing read from the tree)
    bag = work / "ref_r1_flexible"
    shutil.copytree(REPO / "bags" / "reference" / "ref_r1_flexible", bag)
    out = work / "compared"
    text = run(
        [str(inst.venv / "bin" / "rollwing-compare"), str(bag), "--out", str(out)], inst, work, 300
    )
    again = json.loads((out / "comparison.json").read_text())[0]
    assert again["complete"] and f"{len(again['points'])} steady points" in text
    assert again["extracted"]["start_speed"] == pytest.approx(10.0, abs=0.6)
    assert (out / "comparison.png").stat().st_size > 10_000
    assert (out / "comparison.svg").read_text().lstrip().startswith("<?xml")
