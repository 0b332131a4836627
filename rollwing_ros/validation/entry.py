"""One comparison entry: a computed value beside the paper's, with the deviation."""

from __future__ import annotations

from typing import Any


def entry(
    computed: float, paper: float | None, reference: float | None = None, **extra: Any
) -> dict:
    """A JSON-ready comparison record.

    ``deviation`` is (computed - paper)/|paper| (absent when the paper prints 0 or nothing);
    ``difference`` is computed - paper. ``reference`` holds an exact theory value where one exists.
    """
    rec: dict[str, Any] = {"computed": float(computed)}
    if paper is not None:
        rec["paper"] = float(paper)
        rec["difference"] = float(computed - paper)
        if paper != 0.0:
            rec["deviation"] = float((computed - paper) / abs(paper))
    if reference is not None:
        rec["reference"] = float(reference)
    rec.update(extra)
    return rec
