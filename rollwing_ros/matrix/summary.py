"""One summary of a campaign: a table of start, stop, friction-band and reversal speeds per run,
and figures in the manner of the paper's Figs. 16 and 17 (roll helix angle p l / U against U for
r = -1, 0, 1, flexible in one figure and rigid in the other: the twin's steady points over the
model's curves, with the paper's experimental speeds where it prints them).

Each run's numbers are its own compare (comparison.json of its bag: the steady points the bag
holds, rollwing_ros.analysis); nothing is re-measured here. The model curves are the paper's
steady model with the twin's friction (rollwing_ros.analysis.model_curves, Eq. 16 with the stick
rule). Writes campaign.json (no NaN), campaign.md, and fig16_flexible / fig17_rigid (.png, .svg).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from rollwing_ros.analysis.model_curves import model_curves, rig_model

SPEEDS = (
    "start_speed",
    "stop_speed",
    "friction_band_rising",
    "friction_band_falling",
    "reversal_speed_rising",
    "reversal_speed_falling",
)
FIGURES = (
    (False, "fig16_flexible", "flexible spring (cf. the paper's Fig. 16)"),
    (True, "fig17_rigid", "rigid spring (cf. the paper's Fig. 17)"),
)


def clean(x: Any) -> Any:
    """JSON without NaN: non-finite floats become None, containers are cleaned through."""
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {k: clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [clean(v) for v in x]
    return x


def row(res: dict[str, Any]) -> dict[str, Any]:
    """One run's line of the table."""
    comp = res.get("comparison") or {}
    rr = comp.get("recorded_result") or {}
    ex = comp.get("extracted") or {}
    complete = bool(comp.get("complete", True))  # (older compares do not say)
    status = "ok" if res["ok"] else (res["cause"] or "failed")
    if res["ok"] and not complete:
        status = "incomplete: " + "; ".join(comp.get("incomplete", []))
    return clean(
        {
            "name": res["name"],
            "gearing_ratio": rr.get("gearing_ratio"),
            "spring_locked": rr.get("spring_locked"),
            "eta_te_deg": math.degrees(rr["eta_te"]) if "eta_te" in rr else None,
            **{k: ex.get(k) for k in SPEEDS},
            "points": len(comp.get("points", [])),
            "paper": comp.get("paper"),
            "wall_s": res["wall_s"],
            "started": res.get("started"),
            "ended": res.get("ended"),
            "status": status,
            "bag": res["bag"],
            "host": res.get("host", ""),
        }
    )


def summary(name: str, results: list[dict[str, Any]], wall: float, workers: int) -> dict[str, Any]:
    rows = [row(r) for r in results]
    return {
        "campaign": name,
        "runs": rows,
        "failed": [r["name"] for r in results if not r["ok"]],
        "wall_s": wall,
        "workers": workers,
    }


def _speed(v: Any) -> str:
    if v is None:
        return "—"
    if isinstance(v, list):
        return "–".join(_speed(x) for x in v) if any(x is not None for x in v) else "—"
    return f"{v:.1f}"


def markdown(s: dict[str, Any]) -> str:
    lines = [
        f"# Campaign {s['campaign']}: {len(s['runs'])} runs in {s['wall_s']:.0f} s "
        f"({s['workers']} at a time)",
        "",
        "Speeds in m/s from each run's own bag (compare); the paper's experimental speeds in "
        "brackets where the text prints them (flexible spring only).",
        "",
        "| run | r | spring | start | stop | band rising | band falling | reversal rising | "
        "reversal falling | points | wall s | status |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in s["runs"]:
        p = r.get("paper") or {}
        spring = {True: "rigid", False: "flexible"}.get(r["spring_locked"], "?")
        start = _speed(r["start_speed"]) + (f" [{p['start_speed']}]" if p else "")
        stop = _speed(r["stop_speed"]) + (f" [{p['stop_speed']}]" if p else "")
        band = _speed(r["friction_band_rising"])
        if p.get("experiment_band_rising"):
            band += f" [{_speed(p['experiment_band_rising'])}]"
        lines.append(
            f"| {r['name']} | {r['gearing_ratio'] if r['gearing_ratio'] is not None else '?'} | "
            f"{spring} | {start} | {stop} | {band} | {_speed(r['friction_band_falling'])} | "
            f"{_speed(r['reversal_speed_rising'])} | {_speed(r['reversal_speed_falling'])} | "
            f"{r['points']} | {r['wall_s']:.1f} | {r['status']} |"
        )
    if s["failed"]:
        lines += ["", f"Failed: {', '.join(s['failed'])} (their causes in the table)."]
    return "\n".join(lines) + "\n"


def draw(results: list[dict[str, Any]], locked: bool, title: str, path: Path) -> bool:
    """The figure of the runs with the spring ``locked`` (or free); False if there are none."""
    group = [
        r["comparison"]
        for r in results
        if r.get("comparison")
        and r["comparison"].get("points")
        and (r["comparison"].get("recorded_result") or {}).get("spring_locked") == locked
    ]
    if not group:
        return False
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cfg, _ = rig_model()
    span = cfg.span
    u = np.linspace(0.5, 32.0, 316)
    fig, ax = plt.subplots(figsize=(7.5, 5.0))
    group.sort(key=lambda c: c["recorded_result"]["gearing_ratio"])
    for comp in group:
        rr = comp["recorded_result"]
        label = f"r = {rr['gearing_ratio']:g}"
        pts = comp["points"]
        rising = [p for p in pts if p["branch"] == "rising" and p["airspeed"] > 0]
        falling = [p for p in pts if p["branch"] == "falling" and p["airspeed"] > 0]
        line = ax.plot(
            [p["airspeed"] for p in rising],
            [p["roll_rate"] * span / p["airspeed"] for p in rising],
            "o",
            mfc="none",
            ms=4,
            label=f"{label}: twin, rising",
        )[0]
        color = line.get_color()
        ax.plot(
            [p["airspeed"] for p in falling],
            [p["roll_rate"] * span / p["airspeed"] for p in falling],
            "^",
            ms=4,
            color=color,
            label=f"{label}: twin, falling",
        )
        m = model_curves(comp, u)
        ax.plot(u, m["no friction"] * span / u, "--", color=color, lw=0.8)
        ax.plot(u, m["sliding friction"] * span / u, "-", color=color, lw=0.8)
        printed = comp.get("paper")
        if printed:
            ax.plot([printed["start_speed"]], [0.0], "|", color=color, ms=14, mew=2)
            ax.plot([printed["stop_speed"]], [0.0], "x", color=color, ms=9, mew=2)
            band = printed.get("experiment_band_rising")
            if band:
                ax.plot(band, [0.0, 0.0], "-", color=color, lw=5, alpha=0.35)
    ax.plot([], [], "k--", lw=0.8, label="model, no friction")
    ax.plot([], [], "k-", lw=0.8, label="model, sliding friction")
    if not locked:
        ax.plot([], [], "k|", ms=10, mew=2, label="paper: start")
        ax.plot([], [], "kx", ms=7, mew=2, label="paper: stop")
        ax.plot([], [], "k-", lw=5, alpha=0.35, label="paper: reversal, rising")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("U (m/s)")
    ax.set_ylabel("roll helix angle p l / U (rad, paper sign)")
    ax.set_title(f"Rolling rate vs flow velocity, {title}", fontsize=10)
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    fig.savefig(path.with_suffix(".svg"))
    plt.close(fig)
    return True


def write(
    name: str, results: list[dict[str, Any]], out: Path, wall: float, workers: int
) -> dict[str, Path]:
    """campaign.json, campaign.md and the figures in ``out``; the paths written."""
    out.mkdir(parents=True, exist_ok=True)
    s = summary(name, results, wall, workers)
    paths = {"json": out / "campaign.json", "md": out / "campaign.md"}
    paths["json"].write_text(json.dumps(s, indent=2, allow_nan=False) + "\n")
    paths["md"].write_text(markdown(s))
    for locked, stem, title in FIGURES:
        p = out / f"{stem}.png"
        if draw(results, locked, title, p):
            paths[stem] = p
    return paths
