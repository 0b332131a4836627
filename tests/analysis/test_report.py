"""What compare says about a bag (rollwing_ros.analysis): the recorded sweep result reproduced
from the R30A channel, and damaged or missing bags reported. No ROS graph needed."""

from __future__ import annotations

from pathlib import Path

import pytest

from rollwing_ros.analysis.report import analyse, headline, write

REF = Path(__file__).resolve().parents[2] / "bags" / "reference"
BAGS = sorted(p for p in REF.iterdir() if p.is_dir() and not p.name.startswith("."))


@pytest.mark.parametrize("bag", BAGS, ids=lambda b: b.name)
def test_compare_reproduces_the_recorded_sweep_result(bag: Path, tmp_path: Path) -> None:
    res = analyse(str(bag), 1.0)
    assert not res["problems"]
    rec, ex = res["recorded_result"], res["extracted"]
    for key in ("start_speed", "stop_speed", "reversal_speed_rising", "reversal_speed_falling"):
        if rec[key] is None:
            assert ex[key] is None
        else:
            assert ex[key] == pytest.approx(rec[key], abs=0.05), key
    for key in ("friction_band_rising", "friction_band_falling"):
        for a, b in zip(ex[key], rec[key], strict=True):
            assert (a is None and b is None) or a == pytest.approx(b, abs=0.05)
    write([res], tmp_path)
    assert (tmp_path / "comparison.png").stat().st_size > 10_000
    assert (tmp_path / "comparison.svg").read_text().lstrip().startswith("<?xml")
    assert "sweep result" in (tmp_path / "comparison.md").read_text()
    line = headline(res)
    assert f"start {ex['start_speed']} m/s" in line and f"stop {ex['stop_speed']} m/s" in line


def test_truncated_bag_reports_and_keeps_what_it_could_read(tmp_path: Path) -> None:
    src = BAGS[1] / f"{BAGS[1].name}_0.mcap"
    cut = tmp_path / "cut.mcap"
    data = src.read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    res = analyse(str(cut), 1.0)
    assert res["problems"] and str(cut) in res["problems"][0]
    assert len(res["points"]) > 10  # the first half of the sweep
    full = analyse(str(BAGS[1]), 1.0)
    assert len(res["points"]) < len(full["points"])
    # ... and says the sweep is incomplete, by how much
    assert full["complete"] and not res["complete"]
    assert "no sweep result in the bag (the sweep did not finish)" in res["incomplete"]
    assert f"{len(res['points'])} steady points of the profile's 58" in res["incomplete"]


def test_compare_exits_1_on_an_incomplete_sweep_unless_partial_is_accepted(
    tmp_path: Path, capsys
) -> None:
    from rollwing_ros import compare

    src = BAGS[0] / f"{BAGS[0].name}_0.mcap"
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(src.read_bytes()[: src.stat().st_size // 2])
    assert compare.main([str(cut), "--out", str(tmp_path / "a")]) == 1
    err = capsys.readouterr().err
    assert "INCOMPLETE: no sweep result" in err and "Traceback" not in err
    assert "**incomplete**: no sweep result" in (tmp_path / "a" / "comparison.md").read_text()
    assert compare.main([str(cut), "--out", str(tmp_path / "b"), "--accept-partial"]) == 0
    assert compare.main([str(BAGS[0]), "--out", str(tmp_path / "c")]) == 0


def test_a_bag_of_no_messages_says_so_through_compare(tmp_path: Path, capsys) -> None:
    """An MCAP file with nothing after its magic (a recorder killed at once) is a bag with no
    steady points: reported, written, exit 1. (A file that is no MCAP at all, or empty, is a
    command-line mistake: tests/test_compare_errors.py.)"""
    from rollwing_ros import compare

    f = tmp_path / "x.mcap"
    f.write_bytes(b"\x89MCAP0\r\n")
    assert compare.main([str(f), "--out", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err
    assert "compare:" in err and "Traceback" not in err
    assert (tmp_path / "out" / "comparison.md").exists()


def test_missing_bag_is_a_clear_error(tmp_path: Path) -> None:
    res = analyse(str(tmp_path / "nope"), 1.0)
    assert res["points"] == [] and "no such bag" in res["problems"][0]
    empty = tmp_path / "empty"
    empty.mkdir()
    assert "no .mcap" in analyse(str(empty), 1.0)["problems"][0]


def _stamped(t: float, **fields):
    from types import SimpleNamespace

    stamp = SimpleNamespace(sec=int(t), nanosec=round((t - int(t)) * 1e9))
    return SimpleNamespace(header=SimpleNamespace(stamp=stamp), **fields)


def _safety(t: float, state: int = 0, reason: str = "", watchdog: int = 0, estops: int = 0):
    return _stamped(
        t, state=state, reason=reason, watchdog_events=watchdog, emergency_stops=estops, trips=0
    )


def test_an_interlock_event_during_the_sweep_makes_the_run_incomplete(tmp_path: Path) -> None:
    """The watchdog cutting a controller's command while the sweep runs makes its points
    suspect; what the interlock did before the sweep began or after it ended does not count."""
    from rollwing_ros.analysis.report import incompleteness, interlock_events
    from rollwing_ros.bag.reader import BagData

    def bag(*safety):
        return BagData(
            tmp_path,
            {
                "/sweep/status": [(0, _stamped(t, phase="dwell", point_count=1)) for t in (10, 50)],
                "/sweep/result": [(0, _stamped(60.0))],
                "/safety/status": [(0, m) for m in safety],
            },
        )

    quiet = bag(_safety(1.0, watchdog=2), _safety(30.0, watchdog=2), _safety(70, 1, "late", 3))
    assert interlock_events(quiet) == []
    lapse = "surfaces: no command from rollwing_gearing for 2.0 s"
    cut = bag(_safety(1.0), _safety(20.0, 1, lapse, 1), _safety(21.0, 0, "", 1))
    (why,) = interlock_events(cut)
    assert "1 watchdog event" in why and lapse in why
    assert why in incompleteness(cut, 1)
    stops = bag(_safety(5.0), _safety(40.0, 2, "trip: roll rate 61 rad/s", 0, 2))
    assert "2 emergency stops" in interlock_events(stops)[0]
    assert interlock_events(bag()) == []


def test_compare_says_the_same_of_a_bag_with_r30a_blocks(tmp_path: Path, capsys) -> None:
    """The synthetic sweep of tests/bag/r30a_bags.py with its R30A recorded per sample and as
    /r30a/block blocks (the same samples): compare's output is the same but for the bag's name
    and its message counts. (The sweep has no sweep status or result: partial is accepted.)"""
    import json

    from bag.r30a_bags import write_sweep

    from rollwing_ros import compare

    out = {}
    for form in ("samples", "blocks"):
        bag = write_sweep(tmp_path / form, form)
        args = [str(bag), "--out", str(tmp_path / f"out_{form}"), "--quiet", "--accept-partial"]
        assert compare.main(args) == 0
        (out[form],) = json.loads((tmp_path / f"out_{form}" / "comparison.json").read_text())
    a, b = out["samples"], out["blocks"]
    assert "/r30a" not in b["messages"] and b["messages"]["/r30a/block"] == 75
    assert len(b["points"]) == 5 and b["extracted"]["start_speed"] == 12.0
    for res in (a, b):
        del res["bag"], res["messages"]
    assert a == b
    assert capsys.readouterr().out.count(": 5 steady points") == 2


def test_compare_says_which_speeds_are_the_twins_the_papers_experiment_and_its_theory(
    tmp_path: Path,
) -> None:
    """The paper's theory band (EXPERIMENT[r]["friction_band"]) is not its experiment: the table
    and the figure say which is which, give the measured speeds their reading error (0.3 m/s,
    rollwing_ros/calibration/paper_speeds.yaml) and show the falling bands where printed
    (r = 0: 21.5-23.7 m/s) and r = -1's falling stop at 19.1 m/s (no falling band printed)."""
    import html
    import json
    import re

    import matplotlib

    from rollwing_ros import compare

    bags = [str(REF / "ref_r0_flexible"), str(REF / "ref_r-1_flexible")]
    with matplotlib.rc_context({"svg.fonttype": "none"}):  # (text as text, to read it back)
        assert compare.main([*bags, "--out", str(tmp_path), "--quiet"]) == 0
    md = (tmp_path / "comparison.md").read_text()
    heading = (
        "| speed (m/s) | twin (this bag's R30A) | twin (sweep result in this bag) | "
        "paper's experiment (printed, ±0.3 m/s) | paper's theory |"
    )
    assert md.count(heading) == 2
    assert (
        "| friction band, falling | 24.01–25.01 | 24.01–25.01 | 21.5–23.7 | 21.5–25.0 (with friction) |"
        in md
    )
    assert "| reversal, rising | 25.49 | 25.49 | — | 23.6 (no friction) |" in md
    assert "| stop (falling) | 5.01 | 5.01 | 19.1 | — |" in md
    assert "none printed: at rest from 19.1 down (the falling stop)" in md
    r0, _ = json.loads((tmp_path / "comparison.json").read_text())
    assert r0["paper"]["reading_error"] == 0.3 and r0["paper"]["experiment_band_falling"]
    svg = (tmp_path / "comparison.svg").read_text()
    legend = {html.unescape(t) for t in re.findall(r"<text[^>]*>([^<]*)</text>", svg)}
    assert {
        "ref_r0_flexible: twin (this bag), rising",
        "ref_r-1_flexible: model (steady, this bag's parameters), sliding friction",
        "paper's experiment (printed, ±0.3 m/s): start, rising",
        "paper's experiment (printed, ±0.3 m/s): stop, falling",
        "paper's experiment (printed, ±0.3 m/s): reversal band, rising (above p = 0)",
        "paper's experiment (printed, ±0.3 m/s): reversal band, falling (below p = 0)",
        "paper's theory (with friction): reversal band",
        "paper's theory (no friction): reversal",
    } <= legend
