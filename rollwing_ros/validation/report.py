"""REPRODUCTION.md: every paper number beside the computed value, and the causes of deviations."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

#: Deviations larger than this (relative) must come with a cause in the report.
EXPLAIN_ABOVE = 0.05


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


def deviations(
    results: dict[str, Any], notes: dict[str, Callable[[dict[str, Any]], str]]
) -> list[str]:
    """The deviation table: every entry over EXPLAIN_ABOVE, with its most likely cause."""
    lines = [
        "| quantity | paper | computed | deviation | cause |",
        "|---|---|---|---|---|",
    ]
    causes: dict[str, str] = {}
    for path, e in iter_entries(results):
        dev = e.get("deviation")
        if dev is None or abs(dev) <= EXPLAIN_ABOVE:
            continue
        fn = next((fn for key, fn in notes.items() if path.startswith(key)), None)
        if fn is None:
            label = "**unexplained**"
        else:
            text = fn(results)
            if text not in causes:
                causes[text] = f"({len(causes) + 1})"
            label = causes[text]
        lines.append(
            f"| `{path}` | {_fmt(e['paper'])} | {_fmt(e['computed'])} | {100 * dev:+.1f} % | {label} |"
        )
    lines += ["", "Most likely causes, with the evidence:", ""]
    lines += [f"{label} {text}" + "\n" for text, label in causes.items()]
    return lines
