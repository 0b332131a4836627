"""Issue 26, item 9: ``rollwing-bag info`` verifies every chunk by default (decompressed, size and
CRC checked), so that a corrupted chunk is reported and the exit code is 1, with the counts of the
intact chunks; ``--summary-only`` is the old fast path and says it verified nothing. The bag is
the old-definition reference bag kept as a fixture (tests/fixtures/old_definitions), the
expected counts come from the mcap library's own reader (tests/bag/mcap_intact.py). The
damaged-chunk test fails on the old code (plain info read the summary alone: all 106,416
messages, exit 0). Speed: scripts/bench/bench_bag_info.py."""

from __future__ import annotations

import json
import random
import shutil
from collections import Counter
from pathlib import Path

import pytest
from bag.mcap_intact import intact_messages
from mcap.reader import make_reader

from rollwing_ros.bag.__main__ import main as bag_tool

FIXTURE = Path(__file__).resolve().parents[1] / "fixtures" / "old_definitions" / "ref_r0_flexible"
MCAP = FIXTURE / "ref_r0_flexible_0.mcap"


def _damaged(tmp_path: Path, where: float, seed: int = 1) -> Path:
    """A copy of the fixture with 4 KB of random bytes inside the chunk ``where`` of the way in."""
    bag = tmp_path / "damaged"
    shutil.copytree(FIXTURE, bag)
    f = bag / MCAP.name
    with open(f, "rb") as fh:
        chunks = make_reader(fh).get_summary().chunk_indexes
    at = chunks[int(where * (len(chunks) - 1))].chunk_start_offset + 300
    data = bytearray(f.read_bytes())
    data[at : at + 4096] = random.Random(seed).randbytes(4096)
    f.write_bytes(bytes(data))
    return bag


def test_an_intact_bag_is_verified_and_counted_as_the_mcap_reader_counts(capsys) -> None:
    with open(MCAP, "rb") as fh:
        expected = Counter(ch.topic for _, ch, _ in make_reader(fh).iter_messages())
    assert bag_tool(["info", str(FIXTURE), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["message_count"] == sum(expected.values()) == 106416
    assert {t: v["count"] for t, v in info["topics"].items()} == dict(expected)
    assert info["files"][0]["verified"] and info["problems"] == []
    assert bag_tool(["info", str(FIXTURE)]) == 0
    assert "every chunk verified" in capsys.readouterr().out


@pytest.mark.parametrize("where", [0.0, 0.5, 1.0])
def test_a_corrupted_chunk_is_reported_by_plain_info(tmp_path: Path, capsys, where: float) -> None:
    """Plain info (no flag): exit 1, a problem line naming the chunk and its CRC, the counts of
    the intact chunks as the mcap library reads them, the same as --scan's."""
    bag = _damaged(tmp_path, where)
    expected = Counter(t for t, _ in intact_messages(bag / MCAP.name, MCAP))
    assert 0 < sum(expected.values()) < 106416
    assert bag_tool(["info", str(bag), "--json"]) == 1
    info = json.loads(capsys.readouterr().out)
    assert info["message_count"] == sum(expected.values())
    assert {t: v["count"] for t, v in info["topics"].items() if v["count"]} == dict(expected)
    (problem,) = info["problems"]
    assert "chunk at offset" in problem and "messages not counted" in problem
    assert bag_tool(["info", str(bag)]) == 1
    table = capsys.readouterr().out
    assert f"Messages:          {sum(expected.values())}\n" in table
    assert "Problem:" in table and "CRC" in table
    assert bag_tool(["info", str(bag), "--scan", "--json"]) == 1
    assert json.loads(capsys.readouterr().out)["message_count"] == sum(expected.values())


def test_summary_only_is_the_old_fast_path_and_says_it_verified_nothing(
    tmp_path: Path, capsys
) -> None:
    bag = _damaged(tmp_path, 0.5)
    assert bag_tool(["info", str(bag), "--summary-only"]) == 0
    table = capsys.readouterr().out
    assert "Messages:          106416" in table
    assert "from its summary only (chunks not verified: --summary-only)" in table
    assert bag_tool(["info", str(bag), "--summary-only", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["files"][0]["verified"] is False


def test_scan_and_summary_only_together_are_a_usage_error(capsys) -> None:
    with pytest.raises(SystemExit) as exc:
        bag_tool(["info", str(FIXTURE), "--scan", "--summary-only"])
    assert exc.value.code == 2
    assert "not allowed with argument" in capsys.readouterr().err
