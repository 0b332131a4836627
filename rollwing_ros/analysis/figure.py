"""Roll rate against U, in the manner of Figs. 10-17: the twin's steady points over the model's
curves, with the paper's printed speeds when given, each labelled with what it is: the twin (this
bag), the model (steady, this bag's parameters), the paper's experiment (measured speeds, with
their reading error) and the paper's theory (its reversal, with and without friction)."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from rollwing_ros.analysis.model_curves import MODEL, fixed_curves, model_curves
from rollwing_ros.analysis.preload import load_plotting

TWIN = "twin (this bag)"
THEORY = "paper's theory"
#: Markers of a measured speed on p = 0, pointing the way the tunnel's speed went: the wing
#: starts rolling (rising) or comes to rest (falling).
START_MARK, STOP_MARK = ">", "<"
#: Where the experiment's reversal bands sit, in points above (rising) or below (falling) p = 0.
BAND_OFFSET = {"rising": 4.0, "falling": -4.0}
BAND_STYLE = {"rising": "-", "falling": (0, (2, 1))}


def speed_marks(
    ax: Any, speeds: Iterable[float], xerr: float | None, offset: float = 0.0, **style: Any
) -> None:
    """``speeds`` (m/s) as marks on p = 0, ``offset`` points above it (below if negative), each
    with a horizontal error bar of +-``xerr`` m/s (none if None); ``style``: the errorbar's."""
    from matplotlib.transforms import offset_copy

    xs = list(speeds)
    at = offset_copy(ax.transData, fig=ax.figure, y=offset, units="points")
    ax.errorbar(
        xs,
        [0.0] * len(xs),
        xerr=xerr,
        transform=at,
        capsize=2 if xerr else 0,
        elinewidth=0.8,
        **style,
    )


def experiment_name(sigma: float | None) -> str:
    """What the paper's measured speeds are called, with their reading error (1 sigma, m/s)."""
    return "paper's experiment (printed" + ("" if sigma is None else f", ±{sigma:g} m/s") + ")"


def experiment_label(what: str, sigma: float | None) -> str:
    """The legend's words for a speed the paper's experiment measured."""
    return f"{experiment_name(sigma)}: {what}"


def paper_marks(ax: Any, printed: dict[str, Any], color: Any) -> None:
    """One run's printed numbers: the experiment's start, stop and reversal bands as measurement
    marks on p = 0 with their reading error (``printed["reading_error"]``, 1 sigma, m/s, when
    given); the theory's reversal band with friction shaded and its reversal without friction
    as a dashed line."""
    sigma = printed.get("reading_error")
    theory_band = printed.get("friction_band")
    if theory_band:
        ax.axvspan(*theory_band, color=color, alpha=0.08, lw=0)
    if printed.get("reversal_speed_no_friction") is not None:
        ax.axvline(printed["reversal_speed_no_friction"], color=color, ls="--", lw=0.7, alpha=0.7)
    for branch in ("rising", "falling"):
        band = printed.get(f"experiment_band_{branch}")
        if band:
            speed_marks(
                ax,
                band,
                sigma,
                BAND_OFFSET[branch],
                color=color,
                lw=3,
                alpha=0.55,
                ls=BAND_STYLE[branch],
            )
    for key, mark in (("start_speed", START_MARK), ("stop_speed", STOP_MARK)):
        if printed.get(key) is not None:
            speed_marks(ax, [printed[key]], sigma, fmt=mark, color=color, ms=6, mec="k", mew=0.6)


def paper_legend(ax: Any, printed: list[dict[str, Any]]) -> None:
    """Legend entries (in black, once) for the kinds of printed numbers ``printed`` holds."""
    if not printed:
        return
    sigmas = {p.get("reading_error") for p in printed}
    sigma = sigmas.pop() if len(sigmas) == 1 else None
    ax.plot([], [], START_MARK, color="k", label=experiment_label("start, rising", sigma))
    ax.plot([], [], STOP_MARK, color="k", label=experiment_label("stop, falling", sigma))
    for branch, where in (("rising", "above"), ("falling", "below")):
        if any(p.get(f"experiment_band_{branch}") for p in printed):
            ax.plot(
                [],
                [],
                color="k",
                lw=3,
                alpha=0.55,
                ls=BAND_STYLE[branch],
                label=experiment_label(f"reversal band, {branch} ({where} p = 0)", sigma),
            )
    ax.fill_between(
        [], [], [], color="k", alpha=0.15, lw=0, label=f"{THEORY} (with friction): reversal band"
    )
    ax.plot([], [], "k--", lw=0.7, label=f"{THEORY} (no friction): reversal")


def below(ax: Any, y: float = -0.12, ncol: int = 2) -> None:
    """The legend under the axes (``y``: its top, axes fraction), as it names too much to sit
    over the curves; save with ``bbox_inches="tight"`` to keep it. None if nothing is labelled."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=6, ncol=ncol, loc="upper center", bbox_to_anchor=(0.5, y), frameon=False)


def draw(results: list[dict[str, Any]], path: Path) -> None:
    """The figure at ``path`` (PNG) and beside it as SVG (same name, ``.svg``)."""
    load_plotting()
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 6.4))
    u = np.linspace(0.5, 32.0, 316)
    printed_all = []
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
            label=f"{label}: {TWIN}, rising",
        )[0]
        color = line.get_color()
        ax.plot(
            [p["airspeed"] for p in falling],
            [p["roll_rate"] for p in falling],
            "^",
            ms=4,
            color=color,
            label=f"{label}: {TWIN}, falling",
        )
        gear = res.get("gearing")
        if gear:
            sch = gear["schedule"]
            ax.plot(
                sch["airspeed"],
                sch["roll_rate"],
                "-",
                color=color,
                lw=1.5,
                label=f"{label}: {MODEL}, gearing schedule, no friction",
            )
            ax.plot(
                [q["airspeed"] for q in gear["points"]],
                [q["model"] for q in gear["points"]],
                "x",
                color="k",
                label=f"{label}: {MODEL} at the twin's points, sliding friction",
            )
            for r, pf in fixed_curves(gear, u).items():
                ax.plot(u, pf, ":", lw=0.8, label=f"model (steady, no friction), fixed r = {r}")
        elif rr:
            m = model_curves(res, u)
            ax.plot(
                u,
                m["no friction"],
                "--",
                color=color,
                lw=0.8,
                label=f"{label}: {MODEL}, no friction",
            )
            ax.plot(
                u,
                m["sliding friction"],
                "-",
                color=color,
                lw=0.8,
                label=f"{label}: {MODEL}, sliding friction",
            )
        printed = res.get("paper")
        if printed:
            paper_marks(ax, printed, color)
            printed_all.append(printed)
    paper_legend(ax, printed_all)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("U (m/s)")
    ax.set_ylabel("roll rate p (rad/s, paper sign)")
    ax.set_title(
        f"Roll rate vs U: {TWIN} over ROS 2, {MODEL}"
        + (f",\npaper's experiment (printed speeds on p = 0) and {THEORY}" if printed_all else ""),
        fontsize=9,
    )
    below(ax)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110, bbox_inches="tight")
    fig.savefig(path.with_suffix(".svg"), bbox_inches="tight")
    plt.close(fig)
