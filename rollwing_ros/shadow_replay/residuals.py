"""Residuals of a shadow against the bag it follows: shadow minus bag, everywhere.

* **Time histories.** The R30A roll rate (the channel's ``roll_rate``, rad/s, REP 103 as
  published) sample by sample: both twins sample at k / sample_rate of sim time, so samples pair
  by stamp (nearest within half a period). The airspeed (m/s) at the shadow's state stamps, the
  bag's interpolated there (linear; exact where the stamps coincide, as they do in lock-step).
* **Noise level.** The bag's own R30A roll-rate noise: the median, over the bag's steady points,
  of the standard deviation of the roll rate within each point's averaging window. Two runs of the
  same twin with independent noise differ sample by sample by about sqrt(2) times that.
* **Steady points.** rollwing_ros.analysis.steady_points.steady_points on the bag and on the
  shadow (the mean roll rate, paper sign, over the last ``window`` s of each setpoint plateau,
  Figs. 10-17), paired by plateau (same branch, end stamps within :data:`PAIR_TOLERANCE`).
* **Speeds.** Start, stop, friction-band and reversal speeds of both
  (rollwing_ros.sweep.summary.summarise), side by side with their differences.
* **The truth.** The same steady points from /wing/state's true roll rate: when the R30A's
  points depart and these agree, the difference is the sensor's (its rate tracker can take the
  other branch of the RVDT's characteristic where the wing stops and starts again, which depends
  on the noise), not the physics'.
* **Lock-step.** Each setpoint change point of the bag's /tunnel/state beside the shadow's with
  the same value: their stamps coincide when the commands were applied at the recorded steps.

**Departure** (exit 1): a steady point of the bag with no partner in the shadow, a point stuck in
one and rolling in the other, or a steady-point roll-rate residual beyond :data:`DEPART_SIGMAS`
times the noise level (at least :data:`SIGMA_FLOOR`). The mean of a 1 s window of the
conditioner's output carries a small part of the per-sample noise, so the same twin with the
same parameters stays far below this; a twin whose physics differs (a 15 % softer spring moves
the reversal speed by some 8 %, Eq. 13 with lambda = q c^3 / K_alpha) is far above it near
reversal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rollwing_ros.analysis.steady_points import steady_points, summary_dict
from rollwing_ros.bag.columns import ArrayBag, Stream
from rollwing_ros.sweep.summary import RISING, SteadyPoint, summarise

#: A steady-point residual beyond this many noise levels is a departure.
DEPART_SIGMAS = 3.0
#: The least noise level (rad/s) a departure is judged against (a noise-free twin).
SIGMA_FLOOR = 1e-4
#: Steady points pair when their plateaus end within this many s of each other.
PAIR_TOLERANCE = 0.5
NS = 1_000_000_000


def finite(v: Any) -> float | None:
    """A float, or None for NaN/inf/None (JSON has no NaN)."""
    if v is None:
        return None
    f = float(v)
    return f if math.isfinite(f) else None


def stats(r: NDArray[np.floating[Any]]) -> dict[str, Any]:
    """RMS, max |r|, mean and count of a residual series (None when empty)."""
    if r.shape[0] == 0:
        return {"n": 0, "rms": None, "max_abs": None, "mean": None}
    return {
        "n": int(r.shape[0]),
        "rms": finite(np.sqrt(np.mean(r * r))),
        "max_abs": finite(np.max(np.abs(r))),
        "mean": finite(np.mean(r)),
    }


def pair_by_stamp(
    a_ns: NDArray[np.int64], b_ns: NDArray[np.int64], tolerance_ns: int
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Indices (ia, ib) pairing each stamp of ``a`` with the nearest of ``b`` (both sorted)
    within ``tolerance_ns``."""
    if a_ns.shape[0] == 0 or b_ns.shape[0] == 0:
        z = np.zeros(0, dtype=np.intp)
        return z, z
    j = np.searchsorted(b_ns, a_ns)
    lo = np.clip(j - 1, 0, b_ns.shape[0] - 1)
    hi = np.clip(j, 0, b_ns.shape[0] - 1)
    pick = np.where(np.abs(b_ns[hi] - a_ns) <= np.abs(b_ns[lo] - a_ns), hi, lo)
    ok = np.abs(b_ns[pick] - a_ns) <= tolerance_ns
    return np.nonzero(ok)[0], pick[ok]


@dataclass
class Series:
    """A residual time history: stamps (ns), both values and the residual (shadow - bag)."""

    stamp_ns: NDArray[np.int64]
    bag: NDArray[np.floating[Any]]
    shadow: NDArray[np.floating[Any]]

    @property
    def residual(self) -> NDArray[np.floating[Any]]:
        return self.shadow - self.bag


def roll_rate_series(bag: Stream, shadow: Stream, period: float) -> Series:
    """The R30A roll rate of both, sample by sample (pairs within half a sample period)."""
    ia, ib = pair_by_stamp(bag.stamp_ns, shadow.stamp_ns, int(0.5 * period * NS))
    return Series(bag.stamp_ns[ia], bag["roll_rate"][ia], shadow["roll_rate"][ib])


def airspeed_series(bag: Stream, shadow: Stream) -> Series:
    """The airspeed at the shadow's state stamps within the bag's span, the bag's interpolated."""
    if len(bag) == 0 or len(shadow) == 0:
        z = np.zeros(0)
        return Series(np.zeros(0, dtype=np.int64), z, z)
    t0 = int(bag.stamp_ns[0])
    sel = (shadow.stamp_ns >= t0) & (shadow.stamp_ns <= bag.stamp_ns[-1])
    ts = shadow.stamp_ns[sel]
    x = (bag.stamp_ns - t0).astype(float)
    b = np.interp((ts - t0).astype(float), x, bag["airspeed"])
    return Series(ts, b, shadow["airspeed"][sel])


#: What steady_points reads of each stream.
POINT_FIELDS = {"/r30a": ("roll_rate",), "/tunnel/state": ("airspeed", "airspeed_setpoint")}


def near_plateau_ends(tunnel: Stream, r30a: Stream, window: float) -> Stream:
    """The R30A samples steady_points can use: those within ``window`` s (and 1 ms) before the
    end of a setpoint plateau (the last tunnel state before the setpoint changes, and the last
    one). A superset of every point's averaging window, so the points are the same; a tenth of
    a million-sample stream."""
    if len(tunnel) == 0 or len(r30a) == 0:
        return r30a
    setp = tunnel["airspeed_setpoint"]
    change = np.nonzero(np.diff(setp) != 0.0)[0]
    ends = tunnel.stamp_ns[np.unique(np.append(change, len(tunnel) - 1))]
    margin = NS // 1000
    lo = np.searchsorted(r30a.stamp_ns, ends - int(window * NS) - margin, side="right")
    hi = np.searchsorted(r30a.stamp_ns, ends + margin, side="right")
    mark = np.zeros(len(r30a) + 1, dtype=np.int64)
    np.add.at(mark, lo, 1)
    np.add.at(mark, hi, -1)
    keep = np.cumsum(mark[:-1]) > 0
    return Stream(
        r30a.stamp_ns[keep], r30a.log_ns[keep], {k: v[keep] for k, v in r30a.fields.items()}
    )


def steady(streams: dict[str, Stream], window: float, stuck_threshold: float) -> list[SteadyPoint]:
    """rollwing_ros.analysis.steady_points.steady_points of a bag's or a shadow's streams."""
    tunnel, r30a = streams.get("/tunnel/state"), streams.get("/r30a")
    if tunnel is None or r30a is None:
        return []
    view = ArrayBag(
        {"/tunnel/state": tunnel, "/r30a": near_plateau_ends(tunnel, r30a, window)}, POINT_FIELDS
    )
    return steady_points(view, window, stuck_threshold)  # type: ignore[arg-type]


def steady_truth(
    streams: dict[str, Stream], window: float, stuck_threshold: float
) -> list[SteadyPoint]:
    """The same steady points from the true roll rate (/wing/state, REP 103 as the R30A), where
    the sensor's noise and its rate tracker's choices play no part."""
    tunnel, wing = streams.get("/tunnel/state"), streams.get("/wing/state")
    if tunnel is None or wing is None or len(wing) == 0:
        return []
    truth = Stream(wing.stamp_ns, wing.log_ns, {"roll_rate": wing["roll_rate"]})
    return steady({"/tunnel/state": tunnel, "/r30a": truth}, window, stuck_threshold)


def truth_check(
    bag: list[SteadyPoint], shadow: list[SteadyPoint], sigma: float | None
) -> dict[str, Any]:
    """The true roll rate's steady points of both, side by side: do they agree (within the
    departure limit)?"""
    pairs = pair_points(bag, shadow)
    res = [abs(q.roll_rate - p.roll_rate) for p, q in pairs if q is not None]
    limit = DEPART_SIGMAS * max(sigma if sigma is not None else 0.0, SIGMA_FLOOR)
    worst = max(res) if res else None
    return {
        "points": len(bag),
        "paired": len(res),
        "max_abs_residual": finite(worst),
        "agrees": bool(res) and len(res) == len(bag) and (worst or 0.0) <= limit,
    }


def noise_level(points: list[SteadyPoint]) -> float | None:
    """The median within-window roll-rate std of the bag's steady points (None: no points)."""
    stds = [p.roll_rate_std for p in points if math.isfinite(p.roll_rate_std)]
    return float(np.median(stds)) if stds else None


def pair_points(
    bag: list[SteadyPoint], shadow: list[SteadyPoint]
) -> list[tuple[SteadyPoint, SteadyPoint | None]]:
    """Each bag point with the shadow's point of the same branch whose plateau ends nearest,
    within PAIR_TOLERANCE (each shadow point used once)."""
    used: set[int] = set()
    out: list[tuple[SteadyPoint, SteadyPoint | None]] = []
    for p in bag:
        best, best_d = None, PAIR_TOLERANCE
        for j, q in enumerate(shadow):
            d = abs(q.stamp - p.stamp)
            if j not in used and q.branch == p.branch and d <= best_d:
                best, best_d = j, d
        if best is not None:
            used.add(best)
        out.append((p, shadow[best] if best is not None else None))
    return out


def point_rows(
    pairs: list[tuple[SteadyPoint, SteadyPoint | None]], sigma: float | None, origin: float
) -> list[dict[str, Any]]:
    """One row per bag steady point: both points and the residuals (shadow - bag)."""
    rows = []
    for p, q in pairs:
        res = None if q is None else q.roll_rate - p.roll_rate
        rows.append(
            {
                "time": finite(p.stamp - origin),
                "branch": "rising" if p.branch == RISING else "falling",
                "airspeed_bag": finite(p.airspeed),
                "airspeed_shadow": finite(q.airspeed) if q else None,
                "roll_rate_bag": finite(p.roll_rate),
                "roll_rate_shadow": finite(q.roll_rate) if q else None,
                "roll_rate_std_bag": finite(p.roll_rate_std),
                "residual": finite(res),
                "residual_sigmas": (
                    finite(res / max(sigma, SIGMA_FLOOR))
                    if res is not None and sigma is not None
                    else None
                ),
                "airspeed_residual": finite(q.airspeed - p.airspeed) if q else None,
                "stuck_bag": p.stuck,
                "stuck_shadow": q.stuck if q else None,
            }
        )
    return rows


def speeds(bag: list[SteadyPoint], shadow: list[SteadyPoint]) -> dict[str, Any]:
    """Start, stop, band and reversal speeds of both, and shadow - bag."""
    a, b = summary_dict(summarise(bag)), summary_dict(summarise(shadow))

    def diff(x: Any, y: Any) -> Any:
        if isinstance(x, list):
            return [diff(u, v) for u, v in zip(x, y, strict=True)]
        return None if x is None or y is None else round(y - x, 4)

    return {"bag": a, "shadow": b, "difference": {k: diff(a[k], b[k]) for k in a}}


def lock_step(bag: Stream, shadow: Stream) -> dict[str, Any]:
    """The bag's setpoint change points beside the shadow's (same value, nearest stamp)."""
    from rollwing_ros.shadow_replay.commands import change_points

    b_ns, b_v = change_points(bag.stamp_ns, bag["airspeed_setpoint"])
    s_ns, s_v = change_points(shadow.stamp_ns, shadow["airspeed_setpoint"])
    offsets = []
    for t, v in zip(b_ns.tolist(), b_v[:, 0].tolist(), strict=True):
        same = s_ns[s_v[:, 0] == v] if s_ns.shape[0] else s_ns
        if same.shape[0]:
            offsets.append(int(same[np.argmin(np.abs(same - t))]) - t)
    matched = [o for o in offsets if abs(o) <= PAIR_TOLERANCE * NS]
    return {
        "setpoint_changes_bag": int(b_ns.shape[0]),
        "setpoint_changes_shadow": int(s_ns.shape[0]),
        "matched": len(matched),
        "max_offset_s": finite(max((abs(o) for o in matched), default=0) / NS) if matched else None,
    }


def verdict(
    rows: list[dict[str, Any]], sigma: float | None, truth: dict[str, Any] | None = None
) -> dict[str, Any]:
    """Whether the shadow departs from the bag (module docstring), and why; ``truth``
    (:func:`truth_check`) tells a departure of the R30A alone from one of the physics."""
    why = []
    unpaired = sum(1 for r in rows if r["roll_rate_shadow"] is None)
    if unpaired:
        why.append(f"{unpaired} steady points of the bag have no partner in the shadow")
    flips = sum(
        1 for r in rows if r["stuck_shadow"] is not None and r["stuck_shadow"] != r["stuck_bag"]
    )
    if flips:
        why.append(f"{flips} steady points stuck in one and rolling in the other")
    limit = DEPART_SIGMAS * max(sigma if sigma is not None else 0.0, SIGMA_FLOOR)
    far = [r for r in rows if r["residual"] is not None and abs(r["residual"]) > limit]
    if far:
        worst = max(far, key=lambda r: abs(r["residual"]))
        why.append(
            f"{len(far)} steady points beyond {DEPART_SIGMAS:g} noise levels ({limit:.3g} rad/s); "
            f"worst {worst['residual']:+.4f} rad/s at U = {worst['airspeed_bag']:.2f} m/s"
        )
    if not rows:
        why.append("no steady points to compare")
    elif why and truth is not None and truth["agrees"]:
        why.append(
            "the true roll rate (/wing/state) agrees at every steady point: the difference is "
            "the R30A's (its rate tracker may take the other branch where the wing stops and "
            "starts again, and its noise is not the recording's)"
        )
    return {
        "departs": bool(why) and bool(rows),
        "criterion": (
            f"a bag steady point unpaired, stuck in one and rolling in the other, or its "
            f"roll-rate residual beyond {DEPART_SIGMAS:g} x the bag's noise level "
            f"(at least {SIGMA_FLOOR:g} rad/s)"
        ),
        "limit": finite(limit),
        "reasons": why,
    }
