"""Roll rate against U, in the manner of Figs. 10-17: the twin's steady points over the model's
curves, with the paper's printed speeds when given."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from rollwing_ros.analysis.model_curves import fixed_curves, model_curves
from rollwing_ros.analysis.preload import load_plotting


def draw(results: list[dict[str, Any]], path: Path) -> None:
    """The figure at ``path`` (PNG) and beside it as SVG (same name, ``.svg``)."""
    load_plotting()
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    u = np.linspace(0.5, 32.0, 316)
    for res in results:
        if not res["points"]:
            continue
        rr = res.get("recorded_result") or {}
        label = rr.get("profile", Path(res["bag"]).name)
        rising = [p for p in res["points"] if p["branch"] == "rising"]
        falling = [p for p in res["points"] if p["branch"] == "falling"]
        line = ax.plot(
            [p["airspeed"] for p in rising],
            [p["roll_rate"] for p in rising],
            "o",
            mfc="none",
            label=f"{label}: twin, rising",
        )[0]
        ax.plot(
            [p["airspeed"] for p in falling],
            [p["roll_rate"] for p in falling],
            "^",
            color=line.get_color(),
            label=f"{label}: twin, falling",
        )
        gear = res.get("gearing")
        if gear:
            sch = gear["schedule"]
            ax.plot(
                sch["airspeed"],
                sch["roll_rate"],
                "-",
                color=line.get_color(),
                lw=1.5,
                label=f"{label}: model schedule, no friction",
            )
            ax.plot(
                [q["airspeed"] for q in gear["points"]],
                [q["model"] for q in gear["points"]],
                "x",
                color="k",
                label=f"{label}: model at the twin's points, sliding friction",
            )
            for r, pf in fixed_curves(gear, u).items():
                ax.plot(u, pf, ":", lw=0.8, label=f"model, fixed r = {r}")
        elif rr:
            m = model_curves(res, u)
            ax.plot(
                u,
                m["no friction"],
                "--",
                color=line.get_color(),
                lw=0.8,
                label=f"{label}: model, no friction",
            )
            ax.plot(
                u,
                m["sliding friction"],
                "-",
                color=line.get_color(),
                lw=0.8,
                label=f"{label}: model, sliding friction",
            )
        printed = res.get("paper")
        if printed:
            for v, ls in (
                (printed["start_speed"], ":"),
                (printed["stop_speed"], "-."),
                (printed["reversal_speed_no_friction"], "--"),
            ):
                ax.axvline(v, color=line.get_color(), ls=ls, lw=0.7, alpha=0.6)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("U (m/s)")
    ax.set_ylabel("roll rate p (rad/s, paper sign)")
    ax.set_title(
        "Roll rate vs U: twin over ROS 2 and model\n(paper: start dotted, stop dash-dot, reversal dashed)",
        fontsize=10,
    )
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    fig.savefig(path.with_suffix(".svg"))
    plt.close(fig)
