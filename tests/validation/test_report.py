"""Comparison entries and the report's tables: deviations over 5 % come with a cause or are
marked unexplained."""

from __future__ import annotations

import pytest

from rollwing_ros.validation.entry import entry
from rollwing_ros.validation.report import Account, Cause, deviations, entry_table, iter_entries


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
    lines = deviations(tree, {"a": lambda _r, _e: Cause("the paper's unit mix")})
    text = "\n".join(lines)
    assert "`a`" in text and "(1)" in text and "the paper's unit mix" in text
    assert "`b`" not in text  # within 5 %
    assert "`c`" in text and "**unexplained**" in text


def test_a_note_sees_the_entries_routed_to_it_once() -> None:
    tree = {"t": {"x": entry(1.2, 1.0), "y": entry(0.5, 1.0), "z": entry(1.01, 1.0)}}
    seen = []

    def note(_r: dict, entries: dict) -> Cause:
        seen.append(sorted(entries))
        return Cause(f"{len(entries)} deviations")

    text = "\n".join(deviations(tree, {"t.": note}))
    assert seen == [["t.x", "t.y"]]  # t.z is within 5 %
    assert "(1) 2 deviations" in text


def test_a_refuted_path_is_unexplained_and_the_note_says_why() -> None:
    tree = {"a": entry(1.2, 1.0), "b": entry(2.0, 1.0)}

    def note(_r: dict, entries: dict) -> Cause:
        acc = Account(tuple(entries))
        for p, e in entries.items():
            acc.claim(e["deviation"] < 0.5, f"{p} is small.", f"{p} is {e['deviation']:.2f}.", [p])
        return acc.cause()

    lines = deviations(tree, {"": note})
    row = {ln.split("`")[1]: ln for ln in lines if ln.startswith("| `")}
    assert row["a"].endswith("| (1) |")
    assert "**unexplained** ((1) does not hold)" in row["b"]
    assert "(1) a is small. Does not hold: b is 1.00." in "\n".join(lines)
