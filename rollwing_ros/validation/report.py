"""REPRODUCTION.md: every paper number beside the computed value, and the causes of deviations."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

#: Deviations larger than this (relative) must come with a cause in the report.
EXPLAIN_ABOVE = 0.05


@dataclass(frozen=True)
class Cause:
    """A note's account of the deviations routed to it: its text, and the paths it does not
    explain (a claim of the text that the computed results contradict)."""

    text: str
    refuted: frozenset[str] = frozenset()


#: A deviation note: (all results, the entries over EXPLAIN_ABOVE routed to it by path) -> Cause.
Note = Callable[[dict[str, Any], dict[str, dict[str, Any]]], Cause]


@dataclass
class Account:
    """A Cause built sentence by sentence. ``claim`` adds a sentence when the computed fact behind
    it holds; when it does not, the text says so and the paths it concerns are left unexplained."""

    paths: tuple[str, ...]
    parts: list[str] = field(default_factory=list)
    refuted: set[str] = field(default_factory=set)

    def say(self, text: str) -> None:
        self.parts.append(text)

    def claim(
        self, holds: bool, text: str, failure: str, paths: Iterable[str] | None = None
    ) -> bool:
        if holds:
            self.say(text)
        else:
            self.refute(failure, paths)
        return holds

    def refute(self, failure: str, paths: Iterable[str] | None = None) -> None:
        """Say that a claim does not hold (``failure``, a sentence) for ``paths`` (default all)."""
        self.say(f"Does not hold: {failure}")
        self.refuted.update(self.paths if paths is None else paths)

    def cause(self) -> Cause:
        return Cause(" ".join(self.parts), frozenset(self.refuted))


def percent(x: float, signed: bool = True, digits: int = 1) -> str:
    """A relative value as a percentage: ``percent(0.0567)`` is '+5.7 %'."""
    return f"{100 * x:{'+' if signed else ''}.{digits}f} %"


def iter_entries(tree: Any, path: str = "") -> Iterator[tuple[str, dict[str, Any]]]:
    """Every comparison entry (a dict with 'computed' and 'paper') in a results tree, with its key path."""
    if isinstance(tree, dict):
        if "computed" in tree and "paper" in tree:
            yield path, tree
            return
        for k, v in tree.items():
            yield from iter_entries(v, f"{path}.{k}" if path else str(k))


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, list):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    return str(v)


def entry_table(results: dict[str, Any], prefix: str) -> list[str]:
    """A Markdown table of the entries under ``prefix``."""
    lines = [
        "| quantity | paper | computed | deviation | exact theory | where |",
        "|---|---|---|---|---|---|",
    ]
    for path, e in iter_entries(results.get(prefix, {}), prefix):
        dev = e.get("deviation")
        dev_s = f"{100 * dev:+.1f} %" if dev is not None else f"{_fmt(e['difference'])} (abs)"
        where = ", ".join(f"{k} {_fmt(e[k])}" for k in ("x", "paper_x", "y", "paper_y") if k in e)
        lines.append(
            f"| `{path}` | {_fmt(e['paper'])} | {_fmt(e['computed'])} | {dev_s} | "
            f"{_fmt(e.get('reference', ''))} | {where} |"
        )
    return lines


def deviations(results: dict[str, Any], notes: Mapping[str, Note]) -> list[str]:
    """The deviation table: every entry over EXPLAIN_ABOVE, with its most likely cause.

    Each entry goes to the first note whose key its path starts with; each note is called once with
    all the entries routed to it. An entry with no note, or one whose note says its explanation
    does not hold for it, is marked unexplained.
    """
    rows = [
        (path, e)
        for path, e in iter_entries(results)
        if e.get("deviation") is not None and abs(e["deviation"]) > EXPLAIN_ABOVE
    ]
    route = {
        path: next((fn for key, fn in notes.items() if path.startswith(key)), None)
        for path, _ in rows
    }
    groups: dict[Note, dict[str, dict[str, Any]]] = {}
    for path, e in rows:
        fn = route[path]
        if fn is not None:
            groups.setdefault(fn, {})[path] = e
    accounts = {fn: fn(results, entries) for fn, entries in groups.items()}
    lines = [
        "| quantity | paper | computed | deviation | cause |",
        "|---|---|---|---|---|",
    ]
    causes: dict[str, str] = {}
    for path, e in rows:
        fn = route[path]
        if fn is None:
            label = "**unexplained**"
        else:
            c = accounts[fn]
            num = causes.setdefault(c.text, f"({len(causes) + 1})")
            label = f"**unexplained** ({num} does not hold)" if path in c.refuted else num
        lines.append(
            f"| `{path}` | {_fmt(e['paper'])} | {_fmt(e['computed'])} | "
            f"{100 * e['deviation']:+.1f} % | {label} |"
        )
    lines += ["", "Most likely causes, with the evidence:", ""]
    lines += [f"{label} {text}" + "\n" for text, label in causes.items()]
    return lines
