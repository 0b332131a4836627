"""Compare recorded tunnel tests with theory and the paper:
``python -m rollwing_ros.compare BAG [BAG ...] [--out DIR]``.

From each bag's R30A channel and tunnel state (not from the sweep controller's own result) it
extracts the steady points: one per airspeed setpoint, the mean roll rate over the last
``--window`` seconds before the setpoint changed, rising or falling by the setpoint's direction.
It then computes start, stop, friction-band and reversal speeds (rollwing_ros.sweep.analysis),
sets them beside the sweep result recorded in the bag and the paper's printed speeds, and draws
roll rate against U in the manner of Figs. 10-17 with the model's steady curves with and without
friction. Writes comparison.png, comparison.md and comparison.json in --out (default: the first
bag's directory). A truncated or corrupted bag is reported, and what could be read is used.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from rollwing_ros.aeroelastic.config import RigConfig, load_config
from rollwing_ros.aeroelastic.steady import SteadyAeroelastic
from rollwing_ros.bag.reader import BagData, BagError, read_bag
from rollwing_ros.rig.rig import calibrated_friction
from rollwing_ros.rig.twin_config import twin_from_dict
from rollwing_ros.sweep.analysis import FALLING, RISING, SteadyPoint, SweepSummary, summarise
from rollwing_ros.validation import paper
from rollwing_ros.validation.rolling_cases import RigCurves

TOPICS = ("/r30a", "/tunnel/state", "/sweep/result", "/gearing/schedule", "/wing/state")


def _t(msg: Any) -> float:
    return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec


def steady_points(
    data: BagData, window: float = 1.0, stuck_threshold: float = 0.05
) -> list[SteadyPoint]:
    """One steady point per setpoint plateau, from the R30A channel and the tunnel state.

    Roll rates are returned in the paper's sign (the R30A publishes REP 103, right wing down).
    """
    tunnel = [m for _, m in data.topic("/tunnel/state")]
    r30a = [m for _, m in data.topic("/r30a")]
    if not tunnel or not r30a:
        return []
    t_tun = np.array([_t(m) for m in tunnel])
    setp = np.array([m.airspeed_setpoint for m in tunnel])
    speed = np.array([m.airspeed for m in tunnel])
    t_r = np.array([_t(m) for m in r30a])
    rate = -np.array([m.roll_rate for m in r30a])
    order = np.argsort(t_r)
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
        sel = (t_r > t_end - window) & (t_r <= t_end)
        if np.count_nonzero(sel) < 4:
            continue
        u_sel = (t_tun > t_end - window) & (t_tun <= t_end)
        mean = float(np.mean(rate[sel]))
        points.append(
            SteadyPoint(
                float(np.mean(speed[u_sel])),
                mean,
                float(np.std(rate[sel])),
                branch,
                abs(mean) < stuck_threshold,
                t_end,
            )
        )
    return points


def _summary_dict(s: SweepSummary) -> dict[str, Any]:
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


@cache
def rig_model() -> tuple[RigConfig, SteadyAeroelastic]:
    """The experimental rig and its steady model, assembled once for every bag and curve."""
    cfg = load_config("experimental_rig")
    return cfg, SteadyAeroelastic(cfg.build_lattice(), cfg.elastic_axis)


def surfaces_at(
    data: BagData, points: list[SteadyPoint], window: float
) -> list[tuple[float, float]]:
    """Mean surface rotations (from /wing/state) over each point's averaging window."""
    wing = [m for _, m in data.topic("/wing/state")]
    if not wing:
        return []
    t = np.array([_t(m) for m in wing])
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


def gearing_check(data: BagData, points: list[SteadyPoint], window: float) -> dict[str, Any] | None:
    """For a run under the gearing node: the twin's roll rate at each steady point against the model
    at the same airspeed and surface rotations, with the twin's sliding friction (Eq. 16 steady)."""
    sched = data.topic("/gearing/schedule")
    if not sched:
        return None
    sc = sched[-1][1]
    cfg, model = rig_model()
    curves = RigCurves(cfg, model)
    fr = calibrated_friction(curves.model, cfg, twin_from_dict(cfg.extra.get("twin")))
    rows = []
    for p, (te, le) in zip(points, surfaces_at(data, points, window), strict=True):
        if p.stuck or not math.isfinite(te):
            continue
        lam = cfg.lam(p.airspeed)
        s = curves.model.solve(
            lam, te, le, fr.sliding / (2.0 * cfg.dynamic_pressure_scale(p.airspeed))
        )
        p_model = float(s.p_bar[0]) * p.airspeed / cfg.chord
        rows.append(
            {
                "airspeed": p.airspeed,
                "eta_te": te,
                "eta_le": le,
                "twin": p.roll_rate,
                "model": p_model,
                "deviation": (p.roll_rate - p_model) / abs(p_model) if p_model else math.nan,
            }
        )
    devs = [abs(r["deviation"]) for r in rows if math.isfinite(r["deviation"])]
    return {
        "mode": sc.mode,
        "eta_te_max": sc.eta_te_max,
        "eta_le_max": sc.eta_le_max,
        "switching_speeds": list(sc.switching_speeds),
        "points": rows,
        "max_deviation": max(devs) if devs else None,
        "schedule": {"airspeed": list(sc.airspeed), "roll_rate": list(sc.roll_rate)},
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
        **_summary_dict(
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


def analyse(path: str, window: float) -> dict[str, Any]:
    """Everything compare says about one bag (never raises for a damaged bag)."""
    try:
        data = read_bag(path, TOPICS)
    except BagError as err:
        return {"bag": path, "problems": [str(err)], "points": []}
    pts = steady_points(data, window)
    rec = recorded_result(data)
    out: dict[str, Any] = {
        "bag": path,
        "problems": [f"{p.path}: {p.problem}" for p in data.problems],
        "messages": {k: len(v) for k, v in data.messages.items()},
        "recorded_result": rec,
        "extracted": _summary_dict(summarise(pts)),
        "points": [
            {
                "airspeed": p.airspeed,
                "roll_rate": p.roll_rate,
                "std": p.roll_rate_std,
                "branch": "rising" if p.branch == RISING else "falling",
                "stuck": p.stuck,
            }
            for p in pts
        ],
    }
    gear = gearing_check(data, pts, window)
    if gear is not None:
        out["gearing"] = gear
    if rec is not None and gear is None:
        key = str(int(rec["gearing_ratio"])) if float(rec["gearing_ratio"]).is_integer() else None
        if key in paper.EXPERIMENT and not rec["spring_locked"]:
            out["paper"] = paper.EXPERIMENT[key]
    return out


def model_curves(result: dict[str, Any], u: np.ndarray) -> dict[str, np.ndarray]:
    """The paper's steady model (Eq. 16) for the bag's setting, without and with friction.

    'sliding' and 'breakaway' use the twin's calibrated friction moments (both wings), on the
    paper's one-wing roll equation as M_d = moment / 2.
    """
    cfg, model = rig_model()
    rr = result["recorded_result"]
    cfg = cfg.with_(
        eta_te=rr["eta_te"], gearing_ratio=rr["gearing_ratio"], spring_locked=rr["spring_locked"]
    )
    twin = twin_from_dict(cfg.extra.get("twin"))
    curves = RigCurves(cfg, model)
    fr = calibrated_friction(curves.model, cfg.with_(spring_locked=False), twin)
    r = rr["gearing_ratio"]
    locked = rr["spring_locked"]
    return {
        "no friction": curves.roll_rate(u, r, 0.0, locked),
        "sliding friction": curves.roll_rate(u, r, fr.sliding / 2.0, locked),
        "breakaway friction": curves.roll_rate(u, r, fr.breakaway / 2.0, locked),
    }


def fixed_curves(gear: dict[str, Any], u: np.ndarray) -> dict[str, np.ndarray]:
    """Fixed gearings r = -2..3 with the schedule's limits (model, no friction)."""
    from rollwing_ros.aeroelastic import gearing as g

    cfg, model = rig_model()
    s = g.sensitivities(model, cfg, u)
    return {
        f"{r:g}": g.fixed_gearing(s, r, gear["eta_te_max"], gear["eta_le_max"], cfg.chord).roll_rate
        for r in (-2.0, -1.0, 0.0, 1.0, 2.0, 3.0)
    }


def draw(results: list[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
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
    plt.close(fig)


def markdown(results: list[dict[str, Any]]) -> str:
    lines = ["# Tunnel tests: twin over ROS 2 against its sweep result and the paper", ""]
    for res in results:
        lines += [f"## {res['bag']}", ""]
        for prob in res["problems"]:
            lines.append(f"- **problem**: {prob}")
        if not res["points"]:
            lines += ["No steady points could be extracted.", ""]
            continue
        ex, rec, pp = res["extracted"], res.get("recorded_result") or {}, res.get("paper") or {}
        lines += [
            "| speed (m/s) | from the bag's R30A | sweep result | paper |",
            "|---|---|---|---|",
        ]
        rows = (
            ("start (rising)", "start_speed", "start_speed"),
            ("stop (falling)", "stop_speed", "stop_speed"),
            ("reversal, rising", "reversal_speed_rising", "reversal_speed_no_friction"),
            ("reversal, falling", "reversal_speed_falling", "reversal_speed_no_friction"),
            ("friction band, rising", "friction_band_rising", "friction_band"),
            ("friction band, falling", "friction_band_falling", "friction_band"),
        )
        for label, key, pkey in rows:
            lines.append(f"| {label} | {ex.get(key)} | {rec.get(key)} | {pp.get(pkey)} |")
        gear = res.get("gearing")
        if gear:
            lines += [
                "",
                f"Adaptive gearing '{gear['mode']}', r flips at {gear['switching_speeds']} m/s; "
                f"largest deviation of the twin from the model at its rolling points: "
                f"{100 * gear['max_deviation']:.2f} %"
                if gear["max_deviation"] is not None
                else "",
                "",
                "| U (m/s) | eta_te (deg) | eta_le (deg) | twin p (rad/s) | model p (rad/s) | deviation |",
                "|---|---|---|---|---|---|",
            ]
            lines += [
                f"| {q['airspeed']:.2f} | {math.degrees(q['eta_te']):.2f} | {math.degrees(q['eta_le']):.2f} | "
                f"{q['twin']:.3f} | {q['model']:.3f} | {100 * q['deviation']:+.2f} % |"
                for q in gear["points"]
            ]
        lines += ["", f"{len(res['points'])} steady points; messages read: {res['messages']}", ""]
    return "\n".join(lines) + "\n"


def write(results: list[dict[str, Any]], out: Path) -> None:
    """comparison.json, comparison.md and comparison.png in ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "comparison.json").write_text(json.dumps(results, indent=2, default=str) + "\n")
    (out / "comparison.md").write_text(markdown(results))
    draw(results, out / "comparison.png")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m rollwing_ros.compare",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("bags", nargs="+")
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument(
        "--window", type=float, default=1.0, help="averaging window before each setpoint change, s"
    )
    args = ap.parse_args(argv)
    results = [analyse(b, args.window) for b in args.bags]
    out = args.out or (
        Path(args.bags[0]) if Path(args.bags[0]).is_dir() else Path(args.bags[0]).parent
    )
    write(results, out)
    for res in results:
        for prob in res["problems"]:
            print(f"compare: {prob}", file=sys.stderr)
        print(f"{res['bag']}: {len(res['points'])} steady points; extracted {res.get('extracted')}")
    print(f"wrote {out / 'comparison.png'}, {out / 'comparison.md'}, {out / 'comparison.json'}")
    return 0 if any(r["points"] for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
