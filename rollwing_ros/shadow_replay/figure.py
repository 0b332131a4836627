"""The shadow's figure: roll rate against time (bag and shadow) with the residual below, and the
steady points of both against airspeed in the manner of Figs. 10-17 (matplotlib, Agg)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from rollwing_ros.shadow_replay.residuals import Series

#: At most this many points per line of the time histories (evenly strided; the residual is
#: drawn as the band between its least and greatest value in each stride, so no spike is lost).
MAX_LINE_POINTS = 4000


def _stride(n: int) -> int:
    return max(1, -(-n // MAX_LINE_POINTS))


def _envelope(r: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Least and greatest value of each run of ``k`` samples."""
    n = r.shape[0] // k * k
    if n == 0:
        return r.copy(), r.copy()
    blocks = r[:n].reshape(-1, k)
    lo, hi = blocks.min(axis=1), blocks.max(axis=1)
    if n < r.shape[0]:
        lo, hi = np.append(lo, r[n:].min()), np.append(hi, r[n:].max())
    return lo, hi


def draw(roll: Series, origin_ns: int, rows: list[dict[str, Any]], title: str, path: Path) -> None:
    """The figure at ``path`` (PNG) and beside it as SVG (same name, ``.svg``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2, ax3) = plt.subplots(
        3, 1, figsize=(8.0, 9.5), gridspec_kw={"height_ratios": [2.0, 1.2, 2.2]}
    )
    k = _stride(roll.stamp_ns.shape[0])
    t = (roll.stamp_ns[::k] - origin_ns) * 1e-9
    ax1.plot(t, roll.bag[::k], "-", lw=0.7, color="0.35", label="bag (R30A)")
    ax1.plot(t, roll.shadow[::k], "-", lw=0.7, color="tab:orange", alpha=0.8, label="shadow")
    ax1.set_ylabel("R30A roll rate (rad/s, REP 103)")
    ax1.set_title(title, fontsize=10)
    ax1.legend(fontsize=8, loc="best")
    ax1.grid(alpha=0.3)
    lo, hi = _envelope(roll.residual, k)
    ax2.fill_between(t[: lo.shape[0]], lo[: t.shape[0]], hi[: t.shape[0]], color="tab:red", lw=0.4)
    ax2.axhline(0.0, color="k", lw=0.6)
    ax2.set_xlabel("sim time (s)")
    ax2.set_ylabel("shadow - bag (rad/s)")
    ax2.grid(alpha=0.3)
    for branch, marker in (("rising", "o"), ("falling", "^")):
        sel = [r for r in rows if r["branch"] == branch]
        ax3.plot(
            [r["airspeed_bag"] for r in sel],
            [r["roll_rate_bag"] for r in sel],
            marker,
            mfc="none",
            color="0.25",
            label=f"bag, {branch}",
        )
        pairs = [r for r in sel if r["roll_rate_shadow"] is not None]
        ax3.plot(
            [r["airspeed_shadow"] for r in pairs],
            [r["roll_rate_shadow"] for r in pairs],
            marker,
            ms=4,
            color="tab:orange",
            label=f"shadow, {branch}",
        )
    ax3.axhline(0.0, color="k", lw=0.6)
    ax3.set_xlabel("U (m/s)")
    ax3.set_ylabel("steady roll rate p (rad/s, paper sign)")
    ax3.legend(fontsize=8, ncol=2)
    ax3.grid(alpha=0.3)
    if not rows:
        ax3.text(0.5, 0.5, "no steady points", transform=ax3.transAxes, ha="center")
    if t.shape[0] == 0:
        ax1.text(0.5, 0.5, "no paired R30A samples", transform=ax1.transAxes, ha="center")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    fig.savefig(path.with_suffix(".svg"))
    plt.close(fig)
