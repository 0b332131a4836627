"""Start, stop and reversal-band speeds as a data file (YAML), such as the paper's experiment
(rollwing_ros/calibration/paper_speeds.yaml), as calibration runs.

Format (speeds in ``unit``, m/s)::

    unit: m/s
    uncertainty: 0.3          # standard deviation of every speed
    top_speed: 32.0           # where each sweep turns round
    low_speed: 3.0            # where the falling branch ends
    eta_te: {value: 5.0, unit: deg}
    runs:
      - name: r0_flexible
        gearing_ratio: 0      # eta_le = r eta_te
        spring_locked: false
        rising: {start: 10.3, band: [21.6, 24.0]}
        falling: {band: [21.5, 23.7], stop: 5.4}
        theory: {band: [21.5, 25.0]}   # a theory's band, shown beside (never fitted)
        where: text with Fig. 10

On the rising branch ``start`` is where the wing breaks free from rest and ``band`` the speeds
where it stops before reversal and starts again beyond it; on the falling branch ``band`` is
[where it starts again, where it stopped] and ``stop`` where it comes to rest for good.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path as FilePath
from typing import Any

import numpy as np

from rollwing_ros.aeroelastic.units import to_si
from rollwing_ros.calibration.measurements import (
    MeasuredEvent,
    MeasurementError,
    Run,
    leave_out_conflicts,
)
from rollwing_ros.calibration.stick_model import START, STOP, Path
from rollwing_ros.config.yamlfile import read_mapping
from rollwing_ros.sweep.summary import FALLING, RISING

PAPER_SPEEDS = FilePath(__file__).resolve().parent / "paper_speeds.yaml"
STEP = 0.05
_TOP_KEYS = {"unit", "uncertainty", "top_speed", "low_speed", "eta_te", "runs", "source"}
_RUN_KEYS = {"name", "gearing_ratio", "spring_locked", "rising", "falling", "theory", "where"}
#: The events a printed theory band stands beside: its low and its high edge.
THEORY_EDGES = {
    "rising band low (stop)": 0,
    "rising band high (start)": 1,
    "falling band high (stop)": 1,
    "falling band low (start)": 0,
}
_BRANCH_KEYS = {"rising": {"start", "band"}, "falling": {"band", "stop"}}


def _speed(v: Any, where: str, top: float) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise MeasurementError(f"{where}: a speed must be a number (got {v!r})")
    u = float(v)
    if not (math.isfinite(u) and 0.0 < u < top):
        raise MeasurementError(f"{where}: {u} m/s is not a physical speed of this sweep (0, {top})")
    return u


def _positive(raw: dict[str, Any], key: str, where: str) -> float:
    if key not in raw:
        raise MeasurementError(f"{where}: missing {key}")
    v = raw[key]
    if isinstance(v, bool) or not isinstance(v, int | float) or not (math.isfinite(v) and v > 0):
        raise MeasurementError(f"{where}: {key} must be a positive number (got {v!r})")
    return float(v)


#: How a falling stop printed above the rising start is read (the paper's r = -1 at 19.1 m/s):
#: ``band``, the top of a falling stuck band whose restart is not printed (the stick rule can reach
#: it); ``rest``, the wing at rest for good from there (no model that decides at rest by the
#: airspeed alone reaches it: left out of the fit, reported).
STOP_READINGS = ("band", "rest")


def read_speeds(path: str | FilePath, stop_above_start: str = "band") -> list[Run]:
    """The runs of a speeds file; MeasurementError names the file, the entry and the problem.
    ``stop_above_start``: one of STOP_READINGS."""
    if stop_above_start not in STOP_READINGS:
        raise MeasurementError(
            f"the reading of a stop above the start must be one of {', '.join(STOP_READINGS)}"
        )
    p = FilePath(path)
    raw = read_mapping(p, MeasurementError)
    unknown = set(raw) - _TOP_KEYS
    if unknown:
        raise MeasurementError(f"{p}: unknown keys {sorted(unknown)}")
    if raw.get("unit", "m/s") != "m/s":
        raise MeasurementError(f"{p}: unit must be m/s (got {raw.get('unit')!r})")
    sigma = _positive(raw, "uncertainty", str(p))
    top = _positive(raw, "top_speed", str(p))
    low = _positive(raw, "low_speed", str(p))
    if low >= top:
        raise MeasurementError(f"{p}: low_speed {low} must lie below top_speed {top}")
    try:
        eta_te = to_si(raw.get("eta_te", {"value": 5.0, "unit": "deg"}), ("deg", "rad"))
    except (KeyError, TypeError, ValueError) as err:
        raise MeasurementError(f"{p}: eta_te: {err}") from err
    runs_raw = raw.get("runs")
    if not isinstance(runs_raw, list) or not runs_raw:
        raise MeasurementError(f"{p}: runs must be a non-empty list")
    return [
        _run(p, i, r, sigma, top, low, eta_te, stop_above_start) for i, r in enumerate(runs_raw)
    ]


def _run(
    p: FilePath,
    i: int,
    r: Any,
    sigma: float,
    top: float,
    low: float,
    eta_te: float,
    stop_above_start: str = "band",
) -> Run:
    where = f"{p}: runs[{i}]"
    if not isinstance(r, dict):
        raise MeasurementError(f"{where}: expected a mapping")
    where = f"{p}: run {r.get('name', i)!r}"
    unknown = set(r) - _RUN_KEYS
    if unknown:
        raise MeasurementError(f"{where}: unknown keys {sorted(unknown)}")
    for key in ("name", "gearing_ratio", "spring_locked"):
        if key not in r:
            raise MeasurementError(f"{where}: missing {key}")
    ratio = r["gearing_ratio"]
    if isinstance(ratio, bool) or not isinstance(ratio, int | float) or not math.isfinite(ratio):
        raise MeasurementError(f"{where}: gearing_ratio must be a number (got {ratio!r})")
    if not isinstance(r["spring_locked"], bool):
        raise MeasurementError(f"{where}: spring_locked must be true or false")
    if "rising" not in r and "falling" not in r:
        raise MeasurementError(f"{where}: give the rising or the falling speeds (or both)")
    locked = bool(r["spring_locked"])
    path = Path.sweep(top, low, eta_te, float(ratio) * eta_te, locked, STEP)
    n_up = int(np.count_nonzero(np.diff(path.airspeed) > 0)) + 1
    run = Run(str(r["name"]), path)

    def event(kind: str, u: float, branch: int, label: str) -> None:
        pos = (u - 0.5) / STEP if branch == RISING else n_up + (top - STEP - u) / STEP
        run.events.append(MeasuredEvent(kind, u, u, pos, branch, label, sigma))

    for name in ("rising", "falling"):
        if name not in r:
            continue
        b = r[name]
        w = f"{where}: {name}"
        if not isinstance(b, dict) or not b:
            raise MeasurementError(f"{w}: expected a mapping with {sorted(_BRANCH_KEYS[name])}")
        unknown = set(b) - _BRANCH_KEYS[name]
        if unknown:
            raise MeasurementError(f"{w}: unknown keys {sorted(unknown)}")
        band = None
        if "band" in b:
            bb = b["band"]
            if not isinstance(bb, list) or len(bb) != 2:
                raise MeasurementError(f"{w}: band must be [low, high]")
            band = (_speed(bb[0], f"{w}: band", top), _speed(bb[1], f"{w}: band", top))
            if band[0] >= band[1]:
                raise MeasurementError(f"{w}: band {list(band)} must rise")
        if name == "rising":
            if "start" in b:
                u = _speed(b["start"], f"{w}: start", top)
                if band and u >= band[0]:
                    raise MeasurementError(
                        f"{w}: the start {u} must lie below the band {list(band)}"
                    )
                event(START, u, RISING, f"{run.name} rising start")
            if band:
                event(STOP, band[0], RISING, f"{run.name} rising band low (stop)")
                event(START, band[1], RISING, f"{run.name} rising band high (start)")
        else:
            if band:
                event(STOP, band[1], FALLING, f"{run.name} falling band high (stop)")
                event(START, band[0], FALLING, f"{run.name} falling band low (start)")
            if "stop" in b:
                u = _speed(b["stop"], f"{w}: stop", top)
                if band and u >= band[0]:
                    raise MeasurementError(
                        f"{w}: the stop {u} must lie below the band {list(band)}"
                    )
                if u <= low:
                    raise MeasurementError(
                        f"{w}: the stop {u} lies below the sweep's low speed {low}"
                    )
                event(STOP, u, FALLING, f"{run.name} falling stop")
    if "theory" in r:
        t = r["theory"]
        bb = t.get("band") if isinstance(t, dict) else None
        if (
            not isinstance(t, dict)
            or set(t) != {"band"}
            or not isinstance(bb, list)
            or len(bb) != 2
        ):
            raise MeasurementError(f"{where}: theory must be {{band: [low, high]}}")
        lo_hi = (_speed(bb[0], f"{where}: theory", top), _speed(bb[1], f"{where}: theory", top))
        run.theory = {label: lo_hi[k] for label, k in THEORY_EDGES.items()}
    if stop_above_start != "band" or not read_as_band_top(run):
        leave_out_conflicts(run)
    return run


def read_as_band_top(run: Run) -> bool:
    """A falling branch's last stop above the rising start, with no falling band printed, read
    as the top of a falling stuck band (its restart not printed): the paper's r = -1 "stopping
    flow velocity is at 19.1 m/s" for decreasing flow, above its start at 12 m/s."""
    falling = [e for e in run.events if e.branch == FALLING]
    starts = [e for e in run.events if e.branch == RISING and e.kind == START]
    if len(falling) != 1 or falling[0].kind != STOP or not starts:
        return False
    last = falling[0]
    if last.lo <= starts[0].hi:
        return False
    i = run.events.index(last)
    run.events[i] = replace(last, label=f"{run.name} falling band high (stop)")
    run.readings.append(
        f"{run.name}: the falling stop at {last.speed:.2f} m/s, above the rising start at "
        f"{starts[0].speed:.2f} m/s, is read as the top of a falling stuck band (where the wing "
        "stopped after reversal; its restart is not printed), not as the wing at rest for good "
        "(which no model deciding at rest by the airspeed reaches)"
    )
    return True
