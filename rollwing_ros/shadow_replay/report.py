"""What a shadow replay says: shadow.json and shadow.md, and the headline line.

The JSON has no NaN anywhere (:func:`clean` turns NaN and infinities into null and numpy scalars
into plain numbers; it is written with ``allow_nan=False``).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np


def clean(obj: Any) -> Any:
    """``obj`` with NaN/inf as None, numpy scalars and arrays as Python numbers and lists."""
    if isinstance(obj, dict):
        return {str(k): clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return clean(obj.tolist())
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, float | np.floating):
        f = float(obj)
        return f if math.isfinite(f) else None
    return obj


def _f(v: Any, spec: str = ".4f") -> str:
    return "-" if v is None else format(v, spec)


def _speed(v: Any) -> str:
    """A speed or a band of speeds (m/s), "-" where the sweep does not show it."""
    if isinstance(v, list):
        return "[" + ", ".join(_speed(x) for x in v) + "]"
    return "-" if v is None else f"{v:g}"


def headline(result: dict[str, Any]) -> str:
    """One line: roll-rate residual against the noise, the steady points, the speeds."""
    th = result["time_history"]["roll_rate"]
    sp = result["steady_points"]
    noise = result["noise"]["roll_rate_std"]
    spd = result["speeds"]
    words = []
    for key, label in (
        ("start_speed", "start"),
        ("stop_speed", "stop"),
        ("reversal_speed_rising", "reversal"),
    ):
        words.append(f"{label} {_speed(spd['bag'][key])}/{_speed(spd['shadow'][key])}")
    verdict = "DEPARTS" if result["verdict"]["departs"] else "follows the bag"
    assumed = " (parameters ASSUMED)" if result["parameters"]["assumed"] else ""
    ratio = result["timing"].get("ratio")
    return (
        f"shadow{assumed}: roll-rate residual RMS {_f(th['rms'])} rad/s = "
        f"{_f(th['rms_over_noise'], '.2f')} x noise ({_f(noise)} rad/s); steady points "
        f"{sp['paired']}/{sp['bag']}: max |dp| {_f(sp['max_abs_residual'])} rad/s "
        f"({_f(sp['max_abs_residual_sigmas'], '.2f')} sigma); speeds bag/shadow (m/s) "
        f"{', '.join(words)}; {verdict}; {_f(ratio, '.1f')}x real time"
    )


def markdown(result: dict[str, Any]) -> str:
    """The tables."""
    p, c = result["parameters"], result["commands"]
    th, sp, spd = result["time_history"], result["steady_points"], result["speeds"]
    lines = [
        f"# Shadow replay of {result['bag']}",
        "",
        headline(result),
        "",
        f"- twin: configuration `{p['config']}`, seed {p['seed']}, origin {p['origin']} s"
        + (" (estimated)" if p["origin_estimated"] else ""),
        "- parameters: "
        + (
            "**assumed** (the bag has no /rig/description): the default configuration"
            if p["assumed"]
            else "from the bag's /rig/description"
        )
        + (
            "; set on top: " + ", ".join(f"{k} ({v})" for k, v in sorted(p["from"].items()))
            if p["from"]
            else ""
        ),
        f"- verdict: **{'departs' if result['verdict']['departs'] else 'follows the bag'}** "
        f"({result['verdict']['criterion']})",
    ]
    lines += [f"  - {why}" for why in result["verdict"]["reasons"]]
    lines += [f"- note: {n}" for n in result["notes"]]
    lines += [f"- problem reading the bag: {n}" for n in result["problems"]]
    lines += [
        "",
        "## Commands",
        "",
        "| kind | in the bag | at a change point | at their stamp | unstamped | applied | rejected |",
        "|---|---|---|---|---|---|---|",
    ]
    for kind in ("tunnel", "surfaces"):
        k = c[kind]
        lines.append(
            f"| {kind} | {k['total']} | {k['at_change_point']} | {k['fell_back']} | "
            f"{k['unstamped']} | {k['applied']} | {k['rejected']} |"
        )
    if c["events"]:
        lines += ["", "Events replayed: " + ", ".join(f"{k} {v}" for k, v in c["events"].items())]
    ls = result["lock_step"]
    lines += [
        "",
        f"Lock-step: {ls['matched']} of the bag's {ls['setpoint_changes_bag']} setpoint changes "
        f"found in the shadow, at most {_f(ls['max_offset_s'], '.6f')} s apart.",
        "",
        "## Time histories (shadow - bag)",
        "",
        "| quantity | n | RMS | max abs | mean |",
        "|---|---|---|---|---|",
    ]
    for label, key in (("R30A roll rate (rad/s)", "roll_rate"), ("airspeed (m/s)", "airspeed")):
        s = th[key]
        lines.append(
            f"| {label} | {s['n']} | {_f(s['rms'], '.5f')} | {_f(s['max_abs'], '.5f')} | "
            f"{_f(s['mean'], '.5f')} |"
        )
    lines += [
        "",
        f"Noise level (median roll-rate std of the bag's {result['noise']['points']} steady "
        f"points): {_f(result['noise']['roll_rate_std'], '.5f')} rad/s; RMS residual "
        f"{_f(th['roll_rate']['rms_over_noise'], '.2f')} x that.",
        "",
        "## Speeds (m/s)",
        "",
        "| speed | bag | shadow | shadow - bag |",
        "|---|---|---|---|",
    ]
    for key in spd["bag"]:
        lines.append(
            f"| {key.replace('_', ' ')} | {_speed(spd['bag'][key])} | "
            f"{_speed(spd['shadow'][key])} | {_speed(spd['difference'][key])} |"
        )
    tr = result.get("true_roll_rate") or {}
    if tr:
        lines += [
            "",
            f"True roll rate (/wing/state): {tr['paired']} of {tr['points']} steady points "
            f"paired, largest difference {_f(tr['max_abs_residual'], '.5f')} rad/s: "
            + ("agrees." if tr["agrees"] else "differs."),
        ]
    lines += [
        "",
        f"## Steady points ({sp['paired']} of the bag's {sp['bag']} paired; the shadow has "
        f"{sp['shadow']})",
        "",
        "| t (s) | branch | U bag | U shadow | p bag | p shadow | dp | dp / noise | stuck |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in sp["points"]:
        stuck = "yes" if r["stuck_bag"] else "no"
        if r["stuck_shadow"] is not None and r["stuck_shadow"] != r["stuck_bag"]:
            stuck += " / shadow " + ("yes" if r["stuck_shadow"] else "no")
        lines.append(
            f"| {_f(r['time'], '.2f')} | {r['branch']} | {_f(r['airspeed_bag'], '.3f')} | "
            f"{_f(r['airspeed_shadow'], '.3f')} | {_f(r['roll_rate_bag'])} | "
            f"{_f(r['roll_rate_shadow'])} | {_f(r['residual'], '+.5f')} | "
            f"{_f(r['residual_sigmas'], '+.2f')} | {stuck} |"
        )
    return "\n".join(lines) + "\n"


def write_reports(result: dict[str, Any], out: Path) -> dict[str, Path]:
    """shadow.json (cleaned: no NaN) and shadow.md in ``out``; ``result`` is cleaned in place."""
    cleaned = clean(result)
    result.clear()
    result.update(cleaned)
    (out / "shadow.json").write_text(json.dumps(cleaned, indent=2, allow_nan=False) + "\n")
    (out / "shadow.md").write_text(markdown(cleaned))
    return {"json": out / "shadow.json", "md": out / "shadow.md"}
