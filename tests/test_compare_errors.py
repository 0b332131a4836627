"""compare on a path that is no bag (issue 24, item 4a): one line on stderr naming the path, exit
2, and nothing written, neither in --out nor beside the path (before, a missing bag exited 1 and
left empty comparison.png/.svg/.md/.json where it was asked to look). No ROS graph needed."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from rollwing_ros import compare
from rollwing_ros.bag.salvage import MAGIC

REF = Path(__file__).resolve().parent.parent / "bags" / "reference" / "ref_r0_flexible"


def no_bags(tmp: Path) -> dict[str, tuple[Path, str]]:
    """Paths that are no bag, each with what its line must say."""
    (tmp / "empty_dir").mkdir()
    (tmp / "empty.mcap").write_bytes(b"")
    (tmp / "foreign.mcap").write_bytes(b"garbage" * 100)
    (tmp / "notes.txt").write_text("not a bag\n")
    return {
        "missing path": (tmp / "missing", "no such bag"),
        "directory without .mcap": (tmp / "empty_dir", "no .mcap file"),
        "empty file": (tmp / "empty.mcap", "not an MCAP bag (an empty file)"),
        "foreign file": (tmp / "foreign.mcap", "not an MCAP bag (no MCAP magic)"),
        "text file": (tmp / "notes.txt", "not an MCAP bag (no MCAP magic)"),
    }


CASES = ("missing path", "directory without .mcap", "empty file", "foreign file", "text file")


def written(tmp: Path) -> list[str]:
    """Every comparison file under ``tmp``."""
    return sorted(str(p) for p in tmp.rglob("comparison.*"))


@pytest.mark.parametrize("case", CASES)
def test_a_path_that_is_no_bag_is_one_line_exit_2_and_nothing_written(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path, says = no_bags(tmp_path)[case]
    assert compare.main([str(path), "--quiet"]) == 2  # (default --out: beside the path)
    assert compare.main([str(path), "--out", str(tmp_path / "out")]) == 2
    out, err = capsys.readouterr()
    lines = err.splitlines()
    assert len(lines) == 2 and lines[0] == lines[1], err
    assert lines[0].startswith("compare: ") and str(path) in lines[0] and says in lines[0]
    assert "Traceback" not in out + err
    assert written(tmp_path) == [] and not (tmp_path / "out").exists()


def test_every_path_is_checked_before_any_bag_is_read(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A good bag before a missing one: still exit 2 and nothing written, the missing one named
    (a long analysis is not run only to fail on the last argument)."""
    missing = tmp_path / "missing"
    assert compare.main([str(REF), str(missing), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{missing}: no such bag" in err
    assert str(REF) not in err
    assert not (tmp_path / "out").exists()


def test_an_output_that_cannot_be_written_is_one_line_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """--out naming a file: one line naming it, exit 2. (The bag: an MCAP file with nothing
    after its magic, read at once.)"""
    bag = tmp_path / "bag.mcap"
    bag.write_bytes(MAGIC)
    blocked = tmp_path / "file"
    blocked.write_text("")
    assert compare.main([str(bag), "--out", str(blocked), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"compare: cannot write to {blocked}") and err.count("\n") == 1


def test_the_command_says_it_in_one_line(tmp_path: Path) -> None:
    """The process as a user runs it: exit 2 at once (before the analysis is imported), one
    stderr line naming the path, no traceback."""
    missing = tmp_path / "nope"
    proc = subprocess.run(
        [sys.executable, "-m", "rollwing_ros.compare", str(missing)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr == f"compare: {missing}: no such bag\n"
    assert written(tmp_path) == []
