"""The package as a user installs it: ``pip install .`` into an empty venv, the interface build,
then the main job and compare through the console scripts, outside the source tree.

One installation serves every test here (module fixture): it takes about two minutes, the main
job about three. The run is the paper's r = 0 flexible test, so its hysteresis is checked here
too, on the installed package rather than on the source tree.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

pytestmark = [pytest.mark.ros, pytest.mark.slow]

REPO = Path(__file__).resolve().parents[1]
#: What a checkout of the project holds that an install needs (the sources, not the venv or bags).
SOURCES = ("pyproject.toml", "README.md", "rollwing_ros", "msgs_spec", "scripts")


def clean_env(venv: Path) -> dict[str, str]:
    """The environment of a shell in which nothing of the test's own venv is visible: no
    LD_LIBRARY_PATH or bootstrap guard set by its ROS wheels, its bin not on PATH."""
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("LD_LIBRARY_PATH", "_ROS_WHEELS_BOOTSTRAP_COMPLETE", "VIRTUAL_ENV")
        and not k.startswith(("AMENT_", "PYTHON", "ROS_"))
    }
    ours = str(Path(sys.prefix) / "bin")
    env["PATH"] = os.pathsep.join(
        [str(venv / "bin"), *(p for p in env.get("PATH", "").split(os.pathsep) if p != ours)]
    )
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    return env


def run(cmd: list[str], env: dict[str, str], cwd: Path, timeout: float) -> str:
    """Run ``cmd``; its output, or a failure that shows it."""
    p = subprocess.run(
        cmd, env=env, cwd=cwd, capture_output=True, text=True, timeout=timeout, check=False
    )
    assert p.returncode == 0, (
        f"{' '.join(cmd)} exited {p.returncode}:\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}"
    )
    return p.stdout + p.stderr


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, str], Path]:
    """(venv, its environment, a working directory outside the sources) after ``pip install .``
    of a copy of the sources and the interface build."""
    root = tmp_path_factory.mktemp("install")
    src = root / "src"
    for name in SOURCES:
        s = REPO / name
        if s.is_dir():
            shutil.copytree(
                s, src / name, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info")
            )
        else:
            src.mkdir(exist_ok=True)
            shutil.copy2(s, src / name)
    venv = root / "venv"
    env = clean_env(venv)
    subprocess.run([sys._base_executable, "-m", "venv", str(venv)], check=True, env=env)
    py = str(venv / "bin" / "python")
    run([py, "-m", "pip", "install", "--quiet", "--no-compile", str(src)], env, root, 900)
    run(
        ["bash", str(src / "scripts" / "build_msgs.sh")],
        {**env, "ROLLWING_VENV": str(venv)},
        root,
        900,
    )
    work = root / "work"
    work.mkdir()
    return venv, env, work


def test_the_runtime_needs_only_the_project_dependencies() -> None:
    """What the package imports at run time is in [project.dependencies]; the dev extra holds
    only what tests and lint need."""
    meta = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    deps = " ".join(meta["dependencies"])
    for need in ("rosbags", "mcap-ros2-support", "mcap", "foxglove-sdk", "numba", "pyyaml"):
        assert need in deps, need
    dev = {
        d.split(">")[0].split("=")[0].split("[")[0] for d in meta["optional-dependencies"]["dev"]
    }
    assert dev <= {"pytest", "ruff", "mypy", "types-PyYAML", "websockets"}, dev


def test_every_console_script_answers_help(installed: tuple[Path, dict[str, str], Path]) -> None:
    venv, env, work = installed
    scripts = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["scripts"]
    assert len(scripts) >= 11 and all(name.startswith("rollwing-") for name in scripts)
    for name in scripts:
        out = run([str(venv / "bin" / name), "--help"], env, work, 120)
        assert "usage" in out.lower() and "Traceback" not in out, name


def test_the_installed_main_job_and_compare(installed: tuple[Path, dict[str, str], Path]) -> None:
    """The paper's r = 0 flexible test from the installed package (a shipped profile by name):
    start 10.3 m/s rising, stop 5.4 m/s falling (within 10 %), held still by friction around
    reversal inside the paper's theory band 21.5-25 m/s widened by 10 %; then compare on the bag."""
    venv, env, work = installed
    run([str(venv / "bin" / "rollwing-experiment"), "--name", "default", "--quiet"], env, work, 900)
    bag = work / "bags" / "default"
    res = json.loads((bag / "comparison.json").read_text())[0]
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

    out = work / "compared"
    text = run(
        [str(venv / "bin" / "rollwing-compare"), str(bag), "--out", str(out)], env, work, 300
    )
    assert f"{len(res['points'])} steady points" in text
    again = json.loads((out / "comparison.json").read_text())[0]
    assert again["extracted"] == ex
    assert (out / "comparison.png").stat().st_size > 10_000
    assert (out / "comparison.svg").read_text().lstrip().startswith("<?xml")
