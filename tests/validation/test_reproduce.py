"""The reproduction command runs end to end and writes what it promises."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from rollwing_ros import reproduce


@pytest.mark.slow
def test_reproduce_writes_json_markdown_and_figures(tmp_path: Path) -> None:
    assert reproduce.main(["--out", str(tmp_path)]) == 0
    data = json.loads((tmp_path / "reproduction.json").read_text())
    for key in (
        "CL_alpha",
        "CL_eta_te",
        "CL_eta_le",
        "CM_ac_alpha",
        "CM_ac_eta_te",
        "CM_ac_eta_le",
    ):
        e = data["table1"][key]
        assert {"computed", "paper", "reference"} <= set(e)
    for key in ("CL_alpha", "CL_eta_te", "CL_eta_le", "time_to_steady", "midspan_peak_eta_le"):
        assert "computed" in data["wing3d"][key]
    assert data["convergence"]["extrapolated"]["alpha"]["extrapolated"] > 0
    for name in data["figures"]:
        assert (tmp_path / name).stat().st_size > 10_000
    md = (tmp_path / "REPRODUCTION.md").read_text()
    assert "**unexplained**" not in md
    assert "held out" in md and data["calibration"]["rms"]["calibrated_all"]["all"] is not None
