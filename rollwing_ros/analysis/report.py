"""Everything compare says about a bag, as a dict (JSON), a markdown table and files."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from rollwing_ros.analysis.figure import draw
from rollwing_ros.analysis.model_curves import gearing_check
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

    ``printed``: the paper's experimental speeds by gearing ratio ("-1", "0", "1"), set beside a
    flexible run of that ratio (rollwing_ros.validation.paper.EXPERIMENT).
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


def headline(res: dict[str, Any]) -> str:
    """One bag's result in a line or two: how closely a gearing run follows the model; the start,
    stop and friction-band speeds beside the paper's."""
    ex = res["extracted"]
    p = res.get("paper") or {}
    lines = []
    if "gearing" in res:
        dev = res["gearing"]["max_deviation"]
        lines.append(
            f"adaptive gearing: the twin follows the model within {100 * dev:.2f} % at its "
            "rolling points"
        )
    lines.append(
        f"start {ex['start_speed']} m/s (paper {p.get('start_speed')}), stop {ex['stop_speed']} m/s "
        f"(paper {p.get('stop_speed')}), friction band rising {ex['friction_band_rising']}, "
        f"falling {ex['friction_band_falling']} (paper theory {p.get('friction_band')})"
    )
    return "\n".join(lines)


def markdown(results: list[dict[str, Any]]) -> str:
    lines = ["# Tunnel tests: twin over ROS 2 against its sweep result and the paper", ""]
    for res in results:
        lines += [f"## {res['bag']}", ""]
        for prob in res["problems"]:
            lines.append(f"- **problem**: {prob}")
        for why in res.get("incomplete", []):
            lines.append(f"- **incomplete**: {why}")
        if not res["points"]:
            lines += ["No steady points could be extracted.", ""]
            continue
        ex, rec, pp = res["extracted"], res.get("recorded_result") or {}, res.get("paper") or {}
        lines += [
            "| speed (m/s) | from the bag's R30A | sweep result | paper |",
            "|---|---|---|---|",
        ]
        rows = (
            ("start (rising)", "start_speed", "start_speed"),
            ("stop (falling)", "stop_speed", "stop_speed"),
            ("reversal, rising", "reversal_speed_rising", "reversal_speed_no_friction"),
            ("reversal, falling", "reversal_speed_falling", "reversal_speed_no_friction"),
            ("friction band, rising", "friction_band_rising", "friction_band"),
            ("friction band, falling", "friction_band_falling", "friction_band"),
        )
        for label, key, pkey in rows:
            lines.append(f"| {label} | {ex.get(key)} | {rec.get(key)} | {pp.get(pkey)} |")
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
                "| U (m/s) | eta_te (deg) | eta_le (deg) | twin p (rad/s) | model p (rad/s) | deviation |",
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
