"""Everything compare says about a bag, as a dict (JSON), a markdown table and files."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from rollwing_ros.analysis.conditions import conditions, conditions_text
from rollwing_ros.analysis.figure import draw, experiment_name
from rollwing_ros.analysis.model_curves import MODEL, gearing_check
from rollwing_ros.analysis.steady_points import recorded_result, steady_points, summary_dict
from rollwing_ros.bag.r30a import R30A, R30A_BLOCK
from rollwing_ros.bag.reader import BagData, BagError, read_bag
from rollwing_ros.interfaces.stamps import header_seconds
from rollwing_ros.sweep.summary import RISING, summarise

#: What compare reads of a bag (the R30A channel in both its forms, samples and blocks).
TOPICS = (
    R30A,
    R30A_BLOCK,
    "/tunnel/state",
    "/sweep/result",
    "/sweep/status",
    "/gearing/schedule",
    "/wing/state",
    "/safety/status",
    "/rig/description",
)


def interlock_events(data: BagData) -> list[str]:
    """What the tunnel's interlock did while the sweep ran (/safety/status between the first
    /sweep/status and the sweep's end; its counts run from the twin's start): watchdog events,
    emergency stops and trips, with the last reason. A point taken after the watchdog cut a
    controller's command is not the profile's point."""
    sweep = [header_seconds(m) for _, m in data.topic("/sweep/status")]
    sweep += [header_seconds(m) for _, m in data.topic("/sweep/result")]
    if not sweep:
        return []
    t0, t1 = min(sweep), max(sweep)
    statuses = [m for _, m in data.topic("/safety/status")]
    before = [m for m in statuses if header_seconds(m) <= t0]
    during = [m for m in statuses if t0 < header_seconds(m) <= t1]
    if not during:
        return []
    first, last = (before[-1] if before else during[0]), during[-1]
    counts = []
    for field, what in (
        ("watchdog_events", "watchdog event"),
        ("emergency_stops", "emergency stop"),
        ("trips", "trip"),
    ):
        n = getattr(last, field) - getattr(first, field)
        if n > 0:
            counts.append(f"{n} {what}{'s' if n > 1 else ''}")
    if not counts:
        return []
    reasons = [m.reason for m in during if m.state != 0 and m.reason]
    why = f" (last: {reasons[-1]})" if reasons else ""
    return [f"the tunnel's interlock intervened during the sweep: {', '.join(counts)}{why}"]


def incompleteness(data: BagData, points: int) -> list[str]:
    """Why the recorded sweep is not whole (empty: it is): no sweep result, a failed sweep,
    fewer steady points than the profile has (its point count is in every /sweep/status), the
    interlock intervening (:func:`interlock_events`)."""
    out = interlock_events(data)
    statuses = [m for _, m in data.topic("/sweep/status")]
    failed = [m for m in statuses if m.phase == "failed"]
    if failed:
        out.append(f"the sweep failed: {getattr(failed[-1], 'reason', '') or 'no reason given'}")
    if not data.topic("/sweep/result"):
        out.append("no sweep result in the bag (the sweep did not finish)")
    expected = max((m.point_count for m in statuses), default=0)
    if not statuses:
        out.append("no sweep status in the bag: the profile's points are unknown")
    elif points < expected:
        out.append(f"{points} steady points of the profile's {expected}")
    return out


def analyse(
    path: str, window: float, printed: Mapping[str, dict[str, Any]] | None = None
) -> dict[str, Any]:
    """Everything compare says about one bag (never raises for a damaged bag).

    ``printed``: the paper's printed speeds by gearing ratio ("-1", "0", "1"), its experiment's
    and its theory's (rollwing_ros.validation.paper.EXPERIMENT), with the experiment's reading
    error (``reading_error``, 1 sigma, m/s) if known; set beside a flexible run of that ratio.
    """
    try:
        data = read_bag(path, TOPICS)
    except BagError as err:
        return {
            "bag": path,
            "problems": [str(err)],
            "points": [],
            "complete": False,
            "incomplete": [str(err)],
        }
    r30a_problems: list[str] = []
    pts = steady_points(data, window, problems=r30a_problems)
    rec = recorded_result(data)
    missing = incompleteness(data, len(pts))
    out: dict[str, Any] = {
        "bag": path,
        "complete": not missing,
        "incomplete": missing,
        "problems": [f"{p.path}: {p.problem}" for p in data.problems]
        + [f"{path}: {line}" for line in r30a_problems],
        "messages": {k: len(v) for k, v in data.messages.items()},
        "recorded_result": rec,
        "conditions": conditions(data, rec),
        "extracted": summary_dict(summarise(pts)),
        "points": [
            {
                "airspeed": p.airspeed,
                "roll_rate": p.roll_rate,
                "std": p.roll_rate_std,
                "branch": "rising" if p.branch == RISING else "falling",
                "stuck": p.stuck,
            }
            for p in pts
        ],
    }
    gear = gearing_check(data, pts, window)
    if gear is not None:
        out["gearing"] = gear
    if rec is not None and gear is None:
        key = str(int(rec["gearing_ratio"])) if float(rec["gearing_ratio"]).is_integer() else None
        if printed is not None and key is not None and key in printed and not rec["spring_locked"]:
            out["paper"] = printed[key]
    return out


#: The speeds compare sets side by side: (row, the twin's key, the paper's experimental key, the
#: paper's theoretical key); None where that side has no such speed.
SPEED_ROWS: tuple[tuple[str, str, str | None, str | None], ...] = (
    ("start (rising)", "start_speed", "start_speed", None),
    ("stop (falling)", "stop_speed", "stop_speed", None),
    ("friction band, rising", "friction_band_rising", "experiment_band_rising", "friction_band"),
    ("friction band, falling", "friction_band_falling", "experiment_band_falling", "friction_band"),
    ("reversal, rising", "reversal_speed_rising", None, "reversal_speed_no_friction"),
    ("reversal, falling", "reversal_speed_falling", None, "reversal_speed_no_friction"),
)
NONE = "—"


def speed_text(v: Any, digits: int = 1) -> str:
    """A speed (m/s) or a band [low, high] for a table; None (or a band of Nones) as a dash."""
    if v is None:
        return NONE
    if isinstance(v, list | tuple):
        if all(x is None for x in v):
            return NONE
        return "–".join(speed_text(x, digits) for x in v)
    return f"{v:.{digits}f}"


def experiment_text(printed: Mapping[str, Any], key: str | None) -> str:
    """What the paper's experiment printed for ``key``. Where it prints no falling band because
    the wing came to rest on the way down above where the rising band begins (r = -1: at rest
    from 19.1 m/s), that is said; a band it does not give is "not given"."""
    if not printed or key is None:
        return NONE
    if printed.get(key) is not None:
        return speed_text(printed[key])
    stop, rising = printed.get("stop_speed"), printed.get("experiment_band_rising")
    if key == "experiment_band_falling" and stop is not None and rising and stop > rising[0]:
        return f"none printed: at rest from {speed_text(stop)} down (the falling stop)"
    return "not given"


def theory_text(printed: Mapping[str, Any], key: str | None) -> str:
    """What the paper's theory gives for ``key``: its reversal band with friction, its reversal
    speed without."""
    if not printed or key is None or printed.get(key) is None:
        return NONE
    what = "with friction" if key == "friction_band" else "no friction"
    return f"{speed_text(printed[key])} ({what})"


def experiment_heading(printed: Mapping[str, Any]) -> str:
    """The heading of the paper's experimental speeds, with their reading error when given."""
    return experiment_name(printed.get("reading_error") if printed else None)


def headline(res: dict[str, Any]) -> str:
    """One bag's result in a line or two: how closely a gearing run follows the model; the twin's
    start, stop and friction-band speeds beside the paper's experiment and theory."""
    ex = res["extracted"]
    p = res.get("paper") or {}
    lines = []
    if "gearing" in res:
        dev = res["gearing"]["max_deviation"]
        lines.append(
            f"adaptive gearing: the twin follows the model within {100 * dev:.2f} % at its "
            "rolling points"
        )
    line = (
        f"twin (this bag): start {ex['start_speed']} m/s, stop {ex['stop_speed']} m/s, friction "
        f"band rising {ex['friction_band_rising']}, falling {ex['friction_band_falling']}"
    )
    if p:
        line += (
            f"; {experiment_heading(p)}: start {experiment_text(p, 'start_speed')}, stop "
            f"{experiment_text(p, 'stop_speed')}, band rising "
            f"{experiment_text(p, 'experiment_band_rising')}, falling "
            f"{experiment_text(p, 'experiment_band_falling')}; paper's theory: band "
            f"{theory_text(p, 'friction_band')}"
        )
    lines.append(line)
    return "\n".join(lines)


def speed_table(res: dict[str, Any]) -> list[str]:
    """The twin's speeds (this bag's R30A, and the sweep result recorded in it) beside the paper's
    experiment and theory, as markdown lines."""
    ex, rec, pp = res["extracted"], res.get("recorded_result") or {}, res.get("paper") or {}
    lines = [
        "| speed (m/s) | twin (this bag's R30A) | twin (sweep result in this bag) | "
        f"{experiment_heading(pp)} | paper's theory |",
        "|---|---|---|---|---|",
    ]
    for label, key, ekey, tkey in SPEED_ROWS:
        lines.append(
            f"| {label} | {speed_text(ex.get(key), 2)} | {speed_text(rec.get(key), 2)} | "
            f"{experiment_text(pp, ekey)} | {theory_text(pp, tkey)} |"
        )
    if not pp:
        lines += [
            "",
            "The paper prints no speeds for this setting (only for flexible r = -1, 0, 1).",
        ]
    return lines


def markdown(results: list[dict[str, Any]]) -> str:
    lines = ["# Tunnel tests: the twin over ROS 2 beside its sweep result and the paper", ""]
    for res in results:
        lines += [f"## {res['bag']}", ""]
        for prob in res["problems"]:
            lines.append(f"- **problem**: {prob}")
        for why in res.get("incomplete", []):
            lines.append(f"- **incomplete**: {why}")
        cond = res.get("conditions")
        if cond:
            lines += [
                f"Test conditions: {cond['profile'] or 'profile unknown'}: {conditions_text(cond)}",
                "",
            ]
        if not res["points"]:
            lines += ["No steady points could be extracted.", ""]
            continue
        lines += speed_table(res)
        gear = res.get("gearing")
        if gear:
            lines += [
                "",
                f"Adaptive gearing '{gear['mode']}', r flips at {gear['switching_speeds']} m/s; "
                f"largest deviation of the twin from the model at its rolling points: "
                f"{100 * gear['max_deviation']:.2f} %"
                if gear["max_deviation"] is not None
                else "",
                "",
                "| U (m/s) | eta_te (deg) | eta_le (deg) | twin (this bag) p (rad/s) | "
                f"{MODEL}, sliding friction, p (rad/s) | deviation |",
                "|---|---|---|---|---|---|",
            ]
            lines += [
                f"| {q['airspeed']:.2f} | {math.degrees(q['eta_te']):.2f} | {math.degrees(q['eta_le']):.2f} | "
                f"{q['twin']:.3f} | {q['model']:.3f} | {100 * q['deviation']:+.2f} % |"
                for q in gear["points"]
            ]
        lines += ["", f"{len(res['points'])} steady points; messages read: {res['messages']}", ""]
    return "\n".join(lines) + "\n"


def write(results: list[dict[str, Any]], out: Path) -> None:
    """comparison.json, comparison.md, comparison.png and comparison.svg in ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "comparison.json").write_text(json.dumps(results, indent=2, default=str) + "\n")
    (out / "comparison.md").write_text(markdown(results))
    draw(results, out / "comparison.png")
