"""rollwing_ros/matrix/summary.py and progress.py on results shaped as the runner returns them
(the comparison of the twin's reference bag, as compare wrote it)."""

from __future__ import annotations

import html
import json
import re
from pathlib import Path

import matplotlib

from rollwing_ros.matrix.progress import CampaignProgress
from rollwing_ros.matrix.summary import write

REFS = Path(__file__).resolve().parents[2] / "bags" / "reference"
REF = REFS / "ref_r0_flexible"


def result(name: str, ok: bool = True, cause: str = "", ref: Path = REF) -> dict:
    comp = json.loads((ref / "comparison.json").read_text())[0] if ok else None
    return {
        "name": name,
        "ok": ok,
        "exit_code": 0 if ok else 1,
        "cause": cause,
        "wall_s": 12.5,
        "bag": f"/tmp/{name}",
        "log": f"/tmp/{name}.log",
        "comparison": comp,
        "host": "here",
    }


def test_the_summary_tables_each_run_and_draws_the_flexible_figure(tmp_path: Path) -> None:
    results = [
        result("r0_flexible"),
        result("r1_broken", ok=False, cause="exit 2: experiment: unknown parameter 'x'"),
    ]
    paths = write("paper", results, tmp_path, 30.0, 2)
    s = json.loads(paths["json"].read_text())
    assert [r["name"] for r in s["runs"]] == ["r0_flexible", "r1_broken"]
    ok, bad = s["runs"]
    assert ok["status"] == "ok" and ok["gearing_ratio"] == 0.0 and ok["spring_locked"] is False
    assert 10.0 < ok["start_speed"] < 12.0 and ok["points"] > 50
    assert ok["paper"]["start_speed"] == 10.3
    assert bad["status"] == "exit 2: experiment: unknown parameter 'x'" and bad["points"] == 0
    assert s["failed"] == ["r1_broken"]
    md = paths["md"].read_text()
    assert "| r0_flexible | 0.0 | flexible | 11.0 | 5.0 | 25.0–26.0 | 24.0–25.0 |" in md
    assert "| r0_flexible | 0 | start (rising) | 11.0 | 10.3 | — |" in md
    assert "Failed: r1_broken" in md
    # the flexible figure (Fig. 16's manner); no rigid run, no rigid figure
    assert paths["fig16_flexible"].stat().st_size > 10_000
    assert (tmp_path / "fig16_flexible.svg").exists()
    assert "fig17_rigid" not in paths


def test_the_summary_says_twin_experiment_and_theory_and_shows_the_falling_bands(
    tmp_path: Path,
) -> None:
    """The paper's speeds (rollwing_ros.validation.paper.EXPERIMENT, as each compare set them
    beside its run): r = 0's measured falling band 21.5-23.7 m/s, r = -1's falling stop at
    19.1 m/s (no falling band printed), each with its reading error (0.3 m/s, paper_speeds.yaml),
    the theory's band with friction apart from the experiment's."""
    results = [result("r0_flexible"), result("r-1_flexible", ref=REFS / "ref_r-1_flexible")]
    with matplotlib.rc_context({"svg.fonttype": "none"}):  # (text as text, to read it back)
        paths = write("paper", results, tmp_path, 30.0, 2)
    md = paths["md"].read_text()
    assert (
        "| run | r | speed (m/s) | twin (the run's bag) | paper's experiment (printed, ±0.3 m/s) "
        "| paper's theory |"
    ) in md
    assert "| twin: start | twin: stop | twin: band rising | twin: band falling |" in md
    assert (
        "| r0_flexible | 0 | friction band, falling | 24.0–25.0 | 21.5–23.7 | 21.5–25.0 (with friction) |"
        in md
    )
    assert "| r0_flexible | 0 | reversal, rising | 25.5 | — | 23.6 (no friction) |" in md
    assert "| r-1_flexible | -1 | stop (falling) | 5.0 | 19.1 | — |" in md
    assert (
        "| r-1_flexible | -1 | friction band, falling | 21.0–23.0 | none printed: at rest from "
        "19.1 down (the falling stop) | 19.0–23.0 (with friction) |"
    ) in md
    assert json.loads(paths["json"].read_text())["runs"][0]["paper"]["reading_error"] == 0.3
    svg = (tmp_path / "fig16_flexible.svg").read_text()
    legend = {html.unescape(t) for t in re.findall(r"<text[^>]*>([^<]*)</text>", svg)}
    assert {
        "r = 0: twin (the run's bag), rising",
        "r = -1: twin (the run's bag), falling",
        "model (steady, the run's parameters), sliding friction",
        "paper's experiment (printed, ±0.3 m/s): start, rising",
        "paper's experiment (printed, ±0.3 m/s): stop, falling",
        "paper's experiment (printed, ±0.3 m/s): reversal band, falling (below p = 0)",
        "paper's theory (with friction): reversal band",
        "paper's theory (no friction): reversal",
    } <= legend


def test_progress_counts_runs_and_reads_points_from_the_logs(tmp_path: Path) -> None:
    log = tmp_path / "a.log"
    log.write_text("\r[3.0 s] a: rising point 4 (3/40, about 9 s left)\r[3.5 s] a: rising (4/40")
    p = CampaignProgress(["a", "b", "c"])
    assert p.text(0.0, 2) == "0/3 runs done; 3 waiting"
    p.start("a", 0.0, log)
    p.start("b", 0.0)
    p.end("b", False, 10.0)
    text = p.text(10.0, 2)
    assert text.startswith("1/3 runs done (1 failed); running a 4/40; 1 waiting; about")
    p.end("a", True, 20.0)
    p.start("c", 20.0)
    p.end("c", True, 35.0)
    assert p.text(35.0, 2) == "3/3 runs done (1 failed)"
