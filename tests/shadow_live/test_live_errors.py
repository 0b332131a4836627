"""The live shadow's bad input: one line and exit 2 before ROS starts, or a sample refused and
counted, never a traceback or a NaN."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from rollwing_ros.shadow import main


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["--stop-margin", "-1"], "--stop-margin -1.0: expected 0-100 m/s"),
        (["--stop-margin", "nan"], "--stop-margin nan"),
        (["--hold", "20"], "--hold 20.0: expected 0-10 s"),
        (["--r30a-rate", "0"], "--r30a-rate 0.0: expected 1-1e6 Hz"),
        (["--params-file", "/no/such/file.yaml"], "/no/such/file.yaml"),
        (["--domain", "999"], "999"),
    ],
)
def test_a_bad_option_is_one_line_and_exit_2(
    args: list[str], says: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["--live", "--measured", "rig", *args]) == 2
    err = capsys.readouterr().err
    assert says in err and "Traceback" not in err
    assert err.strip().count("\n") == 0, err


def test_a_calibration_without_its_discrepancy_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "calibration.json"
    bad.write_text(json.dumps({"posterior": {}}))
    assert main(["--live", "--measured", "rig", "--calibration", str(bad)]) == 2
    assert "no posterior.sigma_rate_median" in capsys.readouterr().err
    bad.write_text("{not json")
    assert main(["--live", "--measured", "rig", "--calibration", str(bad)]) == 2
    assert "not a calibration.json" in capsys.readouterr().err
    good = tmp_path / "good.json"
    good.write_text(json.dumps({"posterior": {"sigma_rate_median": 0.003}}))
    from rollwing_ros.shadow_live.scales import read_sigma_rate

    assert read_sigma_rate(good) == 0.003


def test_non_finite_and_backward_samples_are_refused_and_counted() -> None:
    from rollwing_ros.shadow_live.offline import nominal_core

    core = nominal_core(100.0)
    core.tunnel(np.array([0.0, 0.1]), np.array([0.0, math.nan]), np.array([0.0, 0.0]))
    core.wing(np.array([0.0]), np.array([math.inf]), np.array([0.0]), np.array([False]))
    assert core.rejected == 2
    t = np.arange(1, 101) * 0.01
    z = np.zeros(100)
    codes = np.random.default_rng(3).integers(-4, 5, 100)  # a noisy code at rest
    rate = z.copy()
    rate[5] = math.nan
    blocks = core.r30a(t, rate, z, codes)
    assert core.rejected == 3 and core.samples == 99
    assert core.r30a(t[:10], z[:10], z[:10], codes[:10]) == []  # behind the twin
    assert core.rejected == 13
    assert all(math.isfinite(b.z) for b in blocks + core.flush())
    assert core.verdict.level == 0
