"""One summary of a campaign: a table of start, stop, friction-band and reversal speeds per run,
and figures in the manner of the paper's Figs. 16 and 17 (roll helix angle p l / U against U for
r = -1, 0, 1, flexible in one figure and rigid in the other: the twin's steady points over the
model's curves, with the paper's experimental speeds where it prints them, the falling bands and
r = -1's falling stop among them, and its theory's reversal).

Each run's numbers are its own compare (comparison.json of its bag: the steady points the bag
holds, rollwing_ros.analysis); nothing is re-measured here. The model curves are the paper's
steady model with the twin's friction (rollwing_ros.analysis.model_curves, Eq. 16 with the stick
rule). The paper's experimental speeds are read to +-0.3 m/s (1 sigma, the ``uncertainty`` of
rollwing_ros/calibration/paper_speeds.yaml). Tables and legends say which is which: the twin (its
bag), the model (steady, the run's parameters), the paper's experiment (printed) and its theory.
Writes campaign.json (no NaN), campaign.md, and fig16_flexible / fig17_rigid (.png, .svg).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from rollwing_ros.analysis.figure import below, paper_legend, paper_marks
from rollwing_ros.analysis.model_curves import model_curves, rig_model
from rollwing_ros.analysis.report import (
    SPEED_ROWS,
    experiment_heading,
    experiment_text,
    speed_text,
    theory_text,
)
from rollwing_ros.calibration.speeds import PAPER_SPEEDS
from rollwing_ros.config.yamlfile import read_mapping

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


MODEL = "model (steady, the run's parameters)"
TWIN_RUN = "twin (the run's bag)"


def reading_error() -> float:
    """The reading error (1 sigma, m/s) of the paper's experimental speeds (the speeds file's)."""
    return float(read_mapping(PAPER_SPEEDS, ValueError)["uncertainty"])


def printed(comp: dict[str, Any]) -> dict[str, Any] | None:
    """The paper's printed speeds set beside a run (its compare's), with their reading error."""
    p = comp.get("paper")
    return None if not p else {"reading_error": reading_error(), **p}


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
            "paper": printed(comp),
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


def _twin(r: dict[str, Any], key: str) -> str:
    return speed_text(r[key])


def paper_table(runs: list[dict[str, Any]]) -> list[str]:
    """Each run the paper prints speeds for: the twin's speeds beside its experiment's and its
    theory's, a line per speed."""
    beside = [r for r in runs if r.get("paper")]
    if not beside:
        return []
    lines = [
        "",
        "## Beside the paper",
        "",
        "The paper prints speeds for the flexible spring at r = -1, 0 and 1 (text with Figs. 10, "
        f"12 and 14): its experiment's measured speeds, read to ±{reading_error():g} m/s (1 σ, "
        "assumed: rollwing_ros/calibration/paper_speeds.yaml), and its theory's reversal, with "
        "friction and without.",
        "",
        f"| run | r | speed (m/s) | {TWIN_RUN} | {experiment_heading(beside[0]['paper'])} | "
        "paper's theory |",
        "|---|---|---|---|---|---|",
    ]
    for r in beside:
        p = r["paper"]
        for label, key, ekey, tkey in SPEED_ROWS:
            lines.append(
                f"| {r['name']} | {r['gearing_ratio']:g} | {label} | {_twin(r, key)} | "
                f"{experiment_text(p, ekey)} | {theory_text(p, tkey)} |"
            )
    return lines


def markdown(s: dict[str, Any]) -> str:
    lines = [
        f"# Campaign {s['campaign']}: {len(s['runs'])} runs in {s['wall_s']:.0f} s "
        f"({s['workers']} at a time)",
        "",
        "Speeds in m/s of the twin, each from its run's own bag (compare); the paper's beside "
        "them below.",
        "",
        "| run | r | spring | twin: start | twin: stop | twin: band rising | twin: band falling | "
        "twin: reversal rising | twin: reversal falling | points | wall s | status |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in s["runs"]:
        spring = {True: "rigid", False: "flexible"}.get(r["spring_locked"], "?")
        lines.append(
            f"| {r['name']} | {r['gearing_ratio'] if r['gearing_ratio'] is not None else '?'} | "
            f"{spring} | {_twin(r, 'start_speed')} | {_twin(r, 'stop_speed')} | "
            f"{_twin(r, 'friction_band_rising')} | {_twin(r, 'friction_band_falling')} | "
            f"{_twin(r, 'reversal_speed_rising')} | {_twin(r, 'reversal_speed_falling')} | "
            f"{r['points']} | {r['wall_s']:.1f} | {r['status']} |"
        )
    if s["failed"]:
        lines += ["", f"Failed: {', '.join(s['failed'])} (their causes in the table)."]
    lines += paper_table(s["runs"])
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
    fig, ax = plt.subplots(figsize=(7.5, 6.2))
    group.sort(key=lambda c: c["recorded_result"]["gearing_ratio"])
    shown: list[dict[str, Any]] = []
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
            label=f"{label}: {TWIN_RUN}, rising",
        )[0]
        color = line.get_color()
        ax.plot(
            [p["airspeed"] for p in falling],
            [p["roll_rate"] * span / p["airspeed"] for p in falling],
            "^",
            ms=4,
            color=color,
            label=f"{label}: {TWIN_RUN}, falling",
        )
        m = model_curves(comp, u)
        ax.plot(u, m["no friction"] * span / u, "--", color=color, lw=0.8)
        ax.plot(u, m["sliding friction"] * span / u, "-", color=color, lw=0.8)
        paper = printed(comp)
        if paper:
            paper_marks(ax, paper, color)
            shown.append(paper)
    ax.plot([], [], "k--", lw=0.8, label=f"{MODEL}, no friction")
    ax.plot([], [], "k-", lw=0.8, label=f"{MODEL}, sliding friction")
    paper_legend(ax, shown)
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("U (m/s)")
    ax.set_ylabel("roll helix angle p l / U (rad, paper sign)")
    ax.set_title(f"Rolling rate vs flow velocity, {title}", fontsize=10)
    below(ax)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110, bbox_inches="tight")
    fig.savefig(path.with_suffix(".svg"), bbox_inches="tight")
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
