"""The test conditions of a recorded run, from what the bag itself holds: the profile's name and
its ramp (from the sweep's /sweep/status: the setpoint of every point, rising and falling), the
surface setting as the rig applied it (the sweep result's eta_te, gearing ratio and spring lock,
else /rig/description's) and the rig configuration (/rig/description). The figure's title and
the tables state them, so that a figure says which test it shows without its file name."""

from __future__ import annotations

import itertools
import math
from typing import Any

import yaml

from rollwing_ros.bag.reader import BagData
from rollwing_ros.sweep.summary import RISING

#: Setpoints closer than this (m/s) are the same step (the profile rounds speeds to 1e-6).
STEP_TOLERANCE = 1e-4


def ramp(setpoints: list[float]) -> dict[str, Any] | None:
    """One branch's setpoints (m/s, in order) as {start, stop, step, points}; ``step`` None where
    the steps differ (a listed profile). None for no setpoints."""
    if not setpoints:
        return None
    steps = [abs(b - a) for a, b in itertools.pairwise(setpoints)]
    step = steps[0] if steps and max(steps) - min(steps) < STEP_TOLERANCE else None
    return {"start": setpoints[0], "stop": setpoints[-1], "step": step, "points": len(setpoints)}


def sweep_ramps(data: BagData) -> dict[str, Any]:
    """The profile's name and its first rising and falling branch as the sweep ran them (one
    setpoint per point index, /sweep/status), with how many rising branches it ran (repeats),
    how many points it reached and how many the profile has (a sweep cut short ran fewer)."""
    points: dict[int, tuple[int, float]] = {}
    profile, count = None, 0
    for _, m in data.topic("/sweep/status"):
        profile = profile or m.profile or None
        count = max(count, int(m.point_count))
        if m.phase not in ("done", "failed") and m.airspeed_setpoint > 0.0:
            points[m.point_index] = (m.branch, float(m.airspeed_setpoint))
    branches: list[tuple[int, list[float]]] = []
    for i in sorted(points):
        branch, u = points[i]
        if not branches or branches[-1][0] != branch:
            branches.append((branch, []))
        branches[-1][1].append(u)
    up = next((us for b, us in branches if b == RISING), [])
    down = next((us for b, us in branches if b != RISING), [])
    return {
        "profile": profile,
        "up": ramp(up),
        "down": ramp(down),
        "repeats": sum(1 for b, _ in branches if b == RISING),
        "points_run": len(points),
        "profile_points": count,
    }


def rig_description(data: BagData) -> dict[str, Any]:
    """The last /rig/description as a mapping ({} if absent or unreadable)."""
    msgs = data.topic("/rig/description")
    if not msgs:
        return {}
    try:
        desc = yaml.safe_load(msgs[-1][1].data)
    except yaml.YAMLError:
        return {}
    return desc if isinstance(desc, dict) else {}


def finite(v: Any) -> float | None:
    """``v`` as a finite float, else None (NaN: varied, or not reported)."""
    try:
        x = float(v)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def conditions(data: BagData, recorded: dict[str, Any] | None) -> dict[str, Any]:
    """The run's test conditions (see the module docstring); a value the bag does not hold is
    None. ``eta_te_deg`` and ``gearing_ratio`` are None also where they varied (a gearing run)."""
    desc = rig_description(data)
    given = desc.get("parameters")
    params: dict[str, Any] = given if isinstance(given, dict) else {}
    rec = recorded or {}
    sweep = sweep_ramps(data)
    eta = finite(rec["eta_te"]) if "eta_te" in rec else finite(params.get("eta_te"))
    ratio = (
        finite(rec["gearing_ratio"])
        if "gearing_ratio" in rec
        else finite(params.get("gearing_ratio"))
    )
    locked = rec.get("spring_locked", params.get("spring_locked"))
    return {
        "profile": rec.get("profile") or sweep["profile"],
        "eta_te_deg": None if eta is None else math.degrees(eta),
        "gearing_ratio": ratio,
        "spring_locked": locked if isinstance(locked, bool) else None,
        "rig": desc.get("config"),
        "r30a_rate": finite(params.get("r30a.sample_rate")),
        "up": sweep["up"],
        "down": sweep["down"],
        "repeats": sweep["repeats"],
        "points_run": sweep["points_run"],
        "profile_points": sweep["profile_points"],
    }


def _speed(v: float) -> str:
    return f"{v:.2f}".rstrip("0").rstrip(".")


def ramp_text(branch: dict[str, Any] | None, what: str) -> str | None:
    """ "up 4–32 m/s in 1 m/s steps (29 points)", or None."""
    if not branch:
        return None
    step = "" if branch["step"] is None else f" in {_speed(branch['step'])} m/s steps"
    return (
        f"{what} {_speed(branch['start'])}–{_speed(branch['stop'])} m/s{step} "
        f"({branch['points']} points)"
    )


def conditions_text(c: dict[str, Any]) -> str:
    """The conditions in a line: surfaces, wing, ramp, rig. What the bag does not hold is left
    out; a setting that varied is said so."""
    parts = []
    if c.get("eta_te_deg") is not None:
        parts.append(f"eta_te = {c['eta_te_deg']:.1f} deg")
    else:
        parts.append("eta_te varied (set during the run)")
    if c.get("gearing_ratio") is not None:
        parts.append(f"r = {c['gearing_ratio']:g}")
    if c.get("spring_locked") is not None:
        parts.append("rigid (spring locked)" if c["spring_locked"] else "flexible")
    ramps = [t for t in (ramp_text(c.get("up"), "up"), ramp_text(c.get("down"), "down")) if t]
    if (c.get("repeats") or 0) > 1:
        ramps.append(f"x {c['repeats']}")
    run, of = c.get("points_run") or 0, c.get("profile_points") or 0
    if ramps and run < of:
        ramps.append(f"as far as it ran: {run} of the profile's {of} points")
    line = ", ".join(parts)
    if ramps:
        line += "; " + ", ".join(ramps)
    if c.get("rig"):
        line += f"; rig {c['rig']}"
    return line
