"""The model a recorded run is held against: the paper's steady model (Eq. 16 with the stick rule)
for the bag's setting, and for gearing runs the model at the twin's own surface rotations."""

from __future__ import annotations

import math
from functools import cache
from typing import Any

import numpy as np

from rollwing_ros.aeroelastic import gearing as g
from rollwing_ros.aeroelastic.config import RigConfig, load_config
from rollwing_ros.aeroelastic.roll_curves import RigCurves
from rollwing_ros.aeroelastic.steady import SteadyAeroelastic
from rollwing_ros.analysis.steady_points import surfaces_at
from rollwing_ros.bag.reader import BagData
from rollwing_ros.rig.rig import calibrated_friction
from rollwing_ros.rig.twin_config import twin_from_dict
from rollwing_ros.sweep.summary import SteadyPoint

#: What the model curves are, as tables and figures name them.
MODEL = "model (steady, this bag's parameters)"


@cache
def rig_model() -> tuple[RigConfig, SteadyAeroelastic]:
    """The experimental rig and its steady model, assembled once for every bag and curve."""
    cfg = load_config("experimental_rig")
    return cfg, SteadyAeroelastic(cfg.build_lattice(), cfg.elastic_axis)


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
    cfg, model = rig_model()
    s = g.sensitivities(model, cfg, u)
    return {
        f"{r:g}": g.fixed_gearing(s, r, gear["eta_te_max"], gear["eta_le_max"], cfg.chord).roll_rate
        for r in (-2.0, -1.0, 0.0, 1.0, 2.0, 3.0)
    }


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
