"""The reproduction command runs end to end and writes what it promises."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from rollwing_ros import reproduce

#: Deviations whose explanation the computed numbers refute (rollwing_ros/validation/
#: rolling_notes.py checks it): lambda_R at r = -1 and -2 over g stays 26 % and 39 % above the
#: paper's 0.2 and 0.15, beyond their printed precision. Open, and reported as unexplained; any
#: other deviation turning unexplained fails the test.
KNOWN_OPEN = {"rolling.lambda_R.-1", "rolling.lambda_R.-2"}


@pytest.mark.slow
def test_reproduce_writes_json_markdown_and_figures(tmp_path: Path) -> None:
    # two model forms and short chains: the whole study (every form) is docs' business
    argv = ["--out", str(tmp_path), "--forms", "coulomb", "--steps", "100"]
    assert reproduce.main(argv) == 0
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
    unexplained = {
        line.split("|")[1].strip().strip("`")
        for line in md.splitlines()
        if "**unexplained**" in line and line.startswith("|")
    }
    assert unexplained <= KNOWN_OPEN, unexplained - KNOWN_OPEN
    cal = data["calibration"]
    assert {r["form"] for r in cal["forms"]} == {"coulomb", cal["default_form"]}
    for r in cal["forms"]:
        assert r["loo_rms"] > 0.0 and r["r0_rms"] > 0.0
    assert "held out" in md and "leave-one-run-out" in md


def test_reproduce_refuses_an_unknown_form(capsys) -> None:
    assert reproduce.main(["--forms", "nonsense"]) == 2
    assert "unknown nonsense" in capsys.readouterr().err
