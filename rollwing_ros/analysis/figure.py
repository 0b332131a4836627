"""Roll rate against U, in the manner of Figs. 10-17: the twin's steady points over the model's
curves, with the paper's printed speeds when given, each labelled with what it is: the twin (this
bag), the model (steady, this bag's parameters), the paper's experiment (measured speeds, with
their reading error) and the paper's theory (its reversal, with and without friction).

The twin's own start, stop and friction bands (compare's speeds from this bag's R30A) are marked
on the curves (dotted lines, hatched bands) and stated with their values in a strip above them,
one row each, so that no label covers another or a point; the title states the test conditions
(profile, surfaces, wing, ramp, rig: rollwing_ros.analysis.conditions) and the legend sits under
the axes, outside the data."""

from __future__ import annotations

import textwrap
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from rollwing_ros.analysis.conditions import conditions_text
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


#: The twin's speeds the figure marks and states: (words, compare's key, marker in the strip;
#: None: a band, drawn as a bar).
TWIN_SPEEDS: tuple[tuple[str, str, str | None], ...] = (
    ("start", "start_speed", START_MARK),
    ("stop", "stop_speed", STOP_MARK),
    ("friction band, rising", "friction_band_rising", None),
    ("friction band, falling", "friction_band_falling", None),
)
#: Hatches of the twin's friction bands on the roll-rate axes (rising, falling: crossing where
#: both overlap).
BAND_HATCH = {"friction_band_rising": "////", "friction_band_falling": "\\\\\\\\"}
#: Height of one row of the strip of the twin's speeds, inches (a 7-point label and a margin).
ROW_HEIGHT = 0.2
#: Height of the roll-rate axes, inches; and the figure's width.
MAIN_HEIGHT, WIDTH = 5.4, 7.5
#: Characters per line of the title's conditions.
TITLE_WIDTH = 105


def speed_value(v: Any) -> str:
    """A twin's speed as the figure states it: ``10.50 m/s``, a band ``24.99–25.99 m/s``."""
    if isinstance(v, list | tuple):
        return f"{v[0]:.2f}–{v[1]:.2f} m/s"
    return f"{v:.2f} m/s"


def twin_rows(results: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per twin speed the bags measured (a speed or band of None left out): its label
    ("twin start 10.50 m/s", the run's name before it when several bags are drawn), value,
    marker and the run's index."""
    drawn = [res for res in results if res["points"]]
    rows = []
    for i, res in enumerate(drawn):
        ex = res.get("extracted") or {}
        who = f"{run_name(res)}: " if len(drawn) > 1 else ""
        for words, key, mark in TWIN_SPEEDS:
            v = ex.get(key)
            if v is None or (isinstance(v, list | tuple) and any(x is None for x in v)):
                continue
            rows.append(
                {
                    "key": key,
                    "run": i,
                    "label": f"{who}twin {words} {speed_value(v)}",
                    "value": v,
                    "mark": mark,
                }
            )
    return rows


def run_name(res: dict[str, Any]) -> str:
    """The run's name: the profile the sweep ran, else the bag's name."""
    rr = res.get("recorded_result") or {}
    cond = res.get("conditions") or {}
    return str(rr.get("profile") or cond.get("profile") or Path(res["bag"]).name)


def title(results: list[dict[str, Any]], with_paper: bool) -> str:
    """What the figure shows, then each run's test conditions (wrapped)."""
    head = f"Roll rate vs U: {TWIN} over ROS 2, {MODEL}" + (
        f",\npaper's experiment (printed speeds on p = 0) and {THEORY}" if with_paper else ""
    )
    lines = [head]
    for res in results:
        if not res["points"]:
            continue
        cond = res.get("conditions")
        what = conditions_text(cond) if cond else "test conditions not recorded"
        lines.append(textwrap.fill(f"{run_name(res)}: {what}", TITLE_WIDTH))
    return "\n".join(lines)


def twin_marks(ax: Any, strip: Any, rows: list[dict[str, Any]], colors: list[Any]) -> None:
    """The twin's speeds on the roll-rate axes (start and stop dotted, bands hatched) and in the
    strip above, one row each with its label beside it: right of the mark in the left part of
    the axes, left of it in the right part, so that it stays inside."""
    lo, hi = ax.get_xlim()
    for row_i, row in enumerate(rows):
        color = colors[row["run"]]
        v = row["value"]
        if row["mark"] is None:
            hatch = BAND_HATCH[row["key"]]
            ax.axvspan(*v, facecolor="none", edgecolor=color, hatch=hatch, lw=0, alpha=0.45)
            strip.plot(v, [row_i, row_i], "-|", color=color, lw=3, ms=6, solid_capstyle="butt")
            left, right = v
        else:
            ax.axvline(v, color=color, ls=":", lw=0.9)
            strip.plot([v], [row_i], row["mark"], color=color, ms=6, mec="k", mew=0.6)
            left = right = v
        on_right = right < lo + 0.6 * (hi - lo)
        strip.annotate(
            row["label"],
            (right if on_right else left, row_i),
            xytext=(6 if on_right else -6, 0),
            textcoords="offset points",
            ha="left" if on_right else "right",
            va="center",
            fontsize=7,
            color="k",
        )


def figure(results: list[dict[str, Any]]) -> Any:
    """The comparison figure (a matplotlib Figure; :func:`draw` saves it)."""
    load_plotting()
    import matplotlib.pyplot as plt

    rows = twin_rows(results)
    strip_h = ROW_HEIGHT * (len(rows) + 0.6) if rows else 0.0
    fig = plt.figure(figsize=(WIDTH, MAIN_HEIGHT + strip_h + 1.0))
    if rows:
        grid = fig.add_gridspec(2, 1, height_ratios=[strip_h, MAIN_HEIGHT])
        ax = fig.add_subplot(grid[1])
        strip = fig.add_subplot(grid[0], sharex=ax)
    else:
        ax, strip = fig.add_subplot(), None
    u = np.linspace(0.5, 32.0, 316)
    printed_all, colors = [], []
    for res in results:
        if not res["points"]:
            continue
        rr = res.get("recorded_result") or {}
        label = run_name(res)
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
        colors.append(color)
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
        mine = [r for r in rows if r["run"] == len(colors) - 1]
        if any(r["mark"] is not None for r in mine):
            ax.plot(
                [], [], ":", color=color, lw=0.9, label=f"{label}: {TWIN}, start and stop (above)"
            )
        if any(r["mark"] is None for r in mine):
            ax.fill_between(
                [],
                [],
                [],
                facecolor="none",
                edgecolor=color,
                hatch="////",
                lw=0,
                label=f"{label}: {TWIN}, friction bands (above): rising //, falling \\\\",
            )
        printed = res.get("paper")
        if printed:
            paper_marks(ax, printed, color)
            printed_all.append(printed)
    paper_legend(ax, printed_all)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("U (m/s)")
    ax.set_ylabel("roll rate p (rad/s, paper sign)")
    ax.grid(alpha=0.3)
    top = ax
    if strip is not None:
        ax.set_xlim(ax.get_xlim())  # (the strip's marks must not widen it)
        twin_marks(ax, strip, rows, colors)
        strip.set_ylim(len(rows) - 0.4, -0.6)
        strip.set_yticks([])
        strip.tick_params(labelbottom=False, bottom=False)
        strip.grid(axis="x", alpha=0.3)
        strip.set_ylabel("twin", fontsize=7, rotation=0, ha="right", va="center")
        top = strip
    top.set_title(title(results, bool(printed_all)), fontsize=8)
    below(ax)
    fig.tight_layout(h_pad=0.4)
    return fig


def draw(results: list[dict[str, Any]], path: Path) -> None:
    """The figure at ``path`` (PNG) and beside it as SVG (same name, ``.svg``)."""
    import matplotlib.pyplot as plt

    fig = figure(results)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    fig.savefig(path.with_suffix(".svg"), bbox_inches="tight")
    plt.close(fig)
