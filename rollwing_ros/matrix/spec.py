"""What a campaign runs: a list of tunnel tests, each a ramp profile with sim parameters.

The paper's matrix (:func:`paper_matrix`) is its six tunnel tests (Figs. 10-15): r = -1, 0, 1
with the flexible and the rigid spring, eta_te = 5 deg, the shipped profiles
``r{-1,0,1}_{flexible,rigid}``. A matrix file is YAML::

    name: my_campaign
    runs:
      - name: r0_soft              # unique; the run's bag is <out>/<name>
        profile: r0_flexible       # a shipped profile or the path of a profile file
        sim: {torsional_stiffness: 0.25, state_rate: 50.0}   # sim node parameters (optional)
        params_file: calibration.yaml                        # a ROS 2 params file (optional)
        gearing: {mode: max_roll}                            # the adaptive gearing node (optional)

Relative paths are taken from the matrix file's folder. Everything is checked when the file is
read (:class:`MatrixError` names the run and the key); sim parameter values are checked by each
run's experiment before its twin starts.
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rollwing_ros.config.yamlfile import read_mapping
from rollwing_ros.sweep.profile import PROFILE_DIR, ProfileError, load_profile

#: The paper's tunnel tests in the order of its figures (Figs. 10-15).
PAPER_RUNS = (
    "r0_flexible",
    "r0_rigid",
    "r1_flexible",
    "r1_rigid",
    "r-1_flexible",
    "r-1_rigid",
)
RUN_KEYS = ("name", "profile", "sim", "params_file", "gearing")
GEARING_MODES = ("max_roll", "least_deflection")
MAX_RUNS = 100
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.+-]{0,80}$")


class MatrixError(ValueError):
    """A matrix that cannot be run, with the place and the reason."""


@dataclass(frozen=True)
class Run:
    """One tunnel test of a campaign."""

    name: str
    profile: str
    sim: dict[str, Any] = field(default_factory=dict)
    params_file: str | None = None
    gearing: dict[str, Any] | None = None

    def experiment_args(self) -> list[str]:
        """The arguments of ``python -m rollwing_ros.experiment`` for this run (no --bags)."""
        args = ["--profile", self.profile, "--name", self.name]
        for k, v in self.sim.items():
            args += ["--sim-param", f"{k}:={_ros_value(v)}"]
        if self.params_file:
            args += ["--params-file", self.params_file]
        if self.gearing:
            args += ["--gearing", str(self.gearing["mode"])]
            for k, v in self.gearing.items():
                if k != "mode":
                    args += ["--gearing-param", f"{k}:={_ros_value(v)}"]
        return args


@dataclass(frozen=True)
class Matrix:
    name: str
    runs: tuple[Run, ...]


def _ros_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)


def paper_matrix() -> Matrix:
    """The paper's six tunnel tests (r = -1, 0, 1; flexible and rigid)."""
    return Matrix("paper", tuple(Run(name, name) for name in PAPER_RUNS))


def load_matrix(source: str | Path) -> Matrix:
    """``paper``, or a matrix file (see the module docstring); raises MatrixError."""
    if str(source) == "paper":
        return paper_matrix()
    path = Path(source)
    raw = read_mapping(path, MatrixError)
    if not isinstance(raw.get("runs"), list) or not raw["runs"]:
        raise MatrixError(f"{path}: a matrix is a mapping with a non-empty list 'runs'")
    unknown = set(raw) - {"name", "runs"}
    if unknown:
        raise MatrixError(f"{path}: unknown key(s) {', '.join(sorted(map(str, unknown)))}")
    if len(raw["runs"]) > MAX_RUNS:
        raise MatrixError(f"{path}: {len(raw['runs'])} runs: at most {MAX_RUNS}")
    name = str(raw.get("name") or path.stem)
    runs = tuple(_run(path, i, r) for i, r in enumerate(raw["runs"]))
    seen: set[str] = set()
    for r in runs:
        if r.name in seen:
            raise MatrixError(f"{path}: two runs are named '{r.name}'")
        seen.add(r.name)
    return Matrix(name, runs)


def _run(path: Path, i: int, raw: Any) -> Run:
    where = f"{path}: run {i + 1}"
    if not isinstance(raw, dict):
        raise MatrixError(f"{where}: a run is a mapping with at least 'profile'")
    for key in raw:
        if key not in RUN_KEYS:
            near = difflib.get_close_matches(str(key), RUN_KEYS, n=1)
            hint = f"; did you mean '{near[0]}'?" if near else ""
            raise MatrixError(f"{where}: unknown key '{key}'{hint}")
    if "profile" not in raw:
        raise MatrixError(f"{where}: no 'profile'")
    profile = str(raw["profile"])
    here = path.parent / profile
    if not (PROFILE_DIR / f"{profile}.yaml").exists() and here.exists():
        profile = str(here)
    try:
        prof = load_profile(profile)
    except ProfileError as err:
        raise MatrixError(f"{where}: {err}") from err
    name = str(raw.get("name") or prof.name)
    if not _NAME.match(name):
        raise MatrixError(
            f"{where}: name '{name}': letters, digits and _.+- only (it names a folder)"
        )
    sim = raw.get("sim") or {}
    if not isinstance(sim, dict):
        raise MatrixError(f"{where}: 'sim' is a mapping of sim node parameters")
    for k, v in sim.items():
        if isinstance(v, float) and not math.isfinite(v):
            raise MatrixError(f"{where}: sim parameter {k} = {v} is not finite")
        if not isinstance(v, bool | int | float | str):
            raise MatrixError(f"{where}: sim parameter {k}: a number, a boolean or a string")
    params_file = raw.get("params_file")
    if params_file is not None:
        p = path.parent / str(params_file)
        if not p.is_file():
            raise MatrixError(f"{where}: params_file {params_file}: no such file")
        params_file = str(p)
    gearing = raw.get("gearing")
    if gearing is not None and (
        not isinstance(gearing, dict) or gearing.get("mode") not in GEARING_MODES
    ):
        raise MatrixError(f"{where}: 'gearing' needs a mode: {' or '.join(GEARING_MODES)}")
    return Run(name, profile, dict(sim), params_file, gearing)
