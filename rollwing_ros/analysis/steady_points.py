"""Steady points of a recorded sweep, from the bag's R30A channel and tunnel state (not from the
sweep controller's own result), and the sweep result the bag recorded. The R30A channel is read
in whichever form the bag holds it, per-sample /r30a, blocks on /r30a/block or both
(rollwing_ros.bag.r30a)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from rollwing_ros.bag.r30a import r30a_roll_rates
from rollwing_ros.bag.reader import BagData
from rollwing_ros.interfaces.stamps import header_seconds
from rollwing_ros.sweep.summary import FALLING, RISING, SteadyPoint, SweepSummary


def steady_points(
    data: BagData,
    window: float = 1.0,
    stuck_threshold: float = 0.05,
    problems: list[str] | None = None,
) -> list[SteadyPoint]:
    """One steady point per setpoint plateau, from the R30A channel (its samples on /r30a and
    /r30a/block alike) and the tunnel state.

    Roll rates are returned in the paper's sign (the R30A publishes REP 103, right wing down).
    A block that cannot be placed in time is left out and said in ``problems`` if given.
    """
    tunnel = [m for _, m in data.topic("/tunnel/state")]
    t_r, roll_rate = r30a_roll_rates(data, problems)
    if not tunnel or t_r.size == 0:
        return []
    return plateau_points(
        np.array([header_seconds(m) for m in tunnel]),
        np.array([m.airspeed_setpoint for m in tunnel]),
        np.array([m.airspeed for m in tunnel]),
        t_r,
        -roll_rate,
        window,
        stuck_threshold,
    )


def plateau_points(
    t_tun: np.ndarray,
    setp: np.ndarray,
    speed: np.ndarray,
    t_r: np.ndarray,
    rate: np.ndarray,
    window: float = 1.0,
    stuck_threshold: float = 0.05,
) -> list[SteadyPoint]:
    """:func:`steady_points` on columns: tunnel state stamps, setpoints and airspeeds; R30A
    stamps and roll rates in the paper's sign."""
    if t_tun.size == 0 or t_r.size == 0:
        return []
    order = np.argsort(t_r, kind="stable")
    t_r, rate = t_r[order], rate[order]
    # Plateaus of the setpoint: [first index, last index]; the branch is the direction of the step
    # into the plateau (the first one rises).
    change = np.nonzero(np.diff(setp) != 0.0)[0]
    starts = [0, *(change + 1)]
    ends = [*change, len(setp) - 1]
    points = []
    prev = 0.0
    for i0, i1 in zip(starts, ends, strict=True):
        s = float(setp[i1])
        branch = RISING if s > prev else FALLING
        prev = s
        t_end = float(t_tun[i1])
        if s <= 0.0 or t_end - float(t_tun[i0]) < window:
            continue
        lo, hi = np.searchsorted(t_r, [t_end - window, t_end], side="right")
        if hi - lo < 4:
            continue
        u_sel = (t_tun > t_end - window) & (t_tun <= t_end)
        sel = rate[lo:hi]
        mean = float(np.mean(sel))
        points.append(
            SteadyPoint(
                float(np.mean(speed[u_sel])),
                mean,
                float(np.std(sel)),
                branch,
                abs(mean) < stuck_threshold,
                t_end,
            )
        )
    return points


def surfaces_at(
    data: BagData, points: list[SteadyPoint], window: float
) -> list[tuple[float, float]]:
    """Mean surface rotations (from /wing/state) over each point's averaging window."""
    wing = [m for _, m in data.topic("/wing/state")]
    if not wing:
        return []
    t = np.array([header_seconds(m) for m in wing])
    te = np.array([m.eta_te for m in wing])
    le = np.array([m.eta_le for m in wing])
    out = []
    for p in points:
        sel = (t > p.stamp - window) & (t <= p.stamp)
        out.append(
            (float(np.mean(te[sel])), float(np.mean(le[sel])))
            if np.any(sel)
            else (math.nan, math.nan)
        )
    return out


def summary_dict(s: SweepSummary) -> dict[str, Any]:
    def f(v: float) -> float | None:
        return None if not math.isfinite(v) else round(float(v), 4)

    return {
        "start_speed": f(s.start_speed),
        "stop_speed": f(s.stop_speed),
        "friction_band_rising": [f(v) for v in s.band_rising],
        "friction_band_falling": [f(v) for v in s.band_falling],
        "reversal_speed_rising": f(s.reversal_rising),
        "reversal_speed_falling": f(s.reversal_falling),
    }


def recorded_result(data: BagData) -> dict[str, Any] | None:
    res = data.topic("/sweep/result")
    if not res:
        return None
    r = res[-1][1]
    return {
        "profile": r.profile,
        "eta_te": r.eta_te,
        "gearing_ratio": r.gearing_ratio,
        "spring_locked": r.spring_locked,
        **summary_dict(
            SweepSummary(
                r.start_speed,
                r.stop_speed,
                tuple(r.friction_band_rising),
                tuple(r.friction_band_falling),
                r.reversal_speed_rising,
                r.reversal_speed_falling,
            )
        ),
    }
