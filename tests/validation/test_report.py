"""Comparison entries and the report's tables: deviations over 5 % come with a cause or are
marked unexplained."""

from __future__ import annotations

import pytest

from rollwing_ros.validation.entry import entry
from rollwing_ros.validation.report import deviations, entry_table, iter_entries


def test_an_entry_carries_difference_and_deviation() -> None:
    e = entry(6.2832, 6.271, reference=2 * 3.14159265)
    assert e["difference"] == pytest.approx(0.0122)
    assert e["deviation"] == pytest.approx(0.0122 / 6.271)
    assert "deviation" not in entry(0.01, 0.0)  # the paper prints 0: no relative deviation


def test_entries_are_found_with_their_paths() -> None:
    tree = {"t1": {"cl": entry(1.0, 1.0), "cm": {"te": entry(-0.64, -0.65)}}, "other": 3}
    assert [p for p, _ in iter_entries(tree)] == ["t1.cl", "t1.cm.te"]
    assert len(entry_table(tree, "t1")) == 2 + 2


def test_deviations_over_five_percent_need_a_cause() -> None:
    tree = {"a": entry(1.2, 1.0), "b": entry(1.01, 1.0), "c": entry(2.0, 1.0)}
    lines = deviations(tree, {"a": lambda _r: "the paper's unit mix"})
    text = "\n".join(lines)
    assert "`a`" in text and "(1)" in text and "the paper's unit mix" in text
    assert "`b`" not in text  # within 5 %
    assert "`c`" in text and "**unexplained**" in text
