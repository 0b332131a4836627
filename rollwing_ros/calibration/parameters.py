"""The parameters calibration can identify, by their sim-node parameter names
(rollwing_ros.ros.nodes.rig_params), with units, bounds and where each one's default comes from."""

from __future__ import annotations

from dataclasses import dataclass

from rollwing_ros.aeroelastic.config import RigConfig
from rollwing_ros.rig.rig import DryFriction


@dataclass(frozen=True)
class FitParameter:
    """One identifiable parameter: bounds are factors on its starting value (absolute for the
    elastic axis and the effectiveness factors)."""

    name: str
    unit: str
    description: str
    lo: float
    hi: float
    relative: bool


STIFFNESS = "torsional_stiffness"
BREAKAWAY = "friction.breakaway_moment"
SLIDING = "friction.sliding_moment"
TE = "effectiveness.trailing_edge"
LE = "effectiveness.leading_edge"
ELASTIC_AXIS = "elastic_axis"

PARAMETERS: dict[str, FitParameter] = {
    p.name: p
    for p in (
        FitParameter(STIFFNESS, "N m/rad", "torsional stiffness K_alpha", 0.2, 5.0, True),
        FitParameter(
            BREAKAWAY, "N m", "breakaway friction (both wings, from rest)", 0.02, 20.0, True
        ),
        FitParameter(SLIDING, "N m", "sliding friction (both wings, rolling)", 0.02, 20.0, True),
        FitParameter(TE, "", "trailing-edge effectiveness factor", 0.05, 2.0, False),
        FitParameter(LE, "", "leading-edge effectiveness factor", 0.05, 2.0, False),
        FitParameter(ELASTIC_AXIS, "x/c", "elastic axis x_e/c", 0.02, 0.98, False),
    )
}

#: What ``calibrate`` fits unless told otherwise (the elastic axis only on request).
DEFAULT_FIT = (STIFFNESS, BREAKAWAY, SLIDING, TE, LE)

#: When the data determine only a combination, the parameter held at its default first: the
#: effectiveness factors (whose default is the paper's model; the trailing edge's first, so that
#: the friction moments stay in the units of the trailing edge's moment, as the paper calibrates
#: them at r = 0), then the elastic axis, the friction and last the stiffness.
HOLD_ORDER = (TE, LE, ELASTIC_AXIS, SLIDING, BREAKAWAY, STIFFNESS)


def parse_fit(names: str) -> tuple[str, ...]:
    """``--fit`` as a tuple of names; ValueError naming an unknown one."""
    out = tuple(n.strip() for n in names.split(",") if n.strip())
    unknown = [n for n in out if n not in PARAMETERS]
    if unknown or not out:
        raise ValueError(
            f"--fit: unknown parameter(s) {', '.join(unknown) or '(none given)'}; "
            f"choose from {', '.join(PARAMETERS)}"
        )
    return out


def starting_values(cfg: RigConfig, friction: DryFriction) -> dict[str, float]:
    """Every parameter's value in a rig configuration (the friction as the twin resolves it)."""
    return {
        STIFFNESS: cfg.torsional_stiffness,
        BREAKAWAY: friction.breakaway,
        SLIDING: friction.sliding,
        TE: 1.0 if cfg.te is None else cfg.te.effectiveness,
        LE: 1.0 if cfg.le is None else cfg.le.effectiveness,
        ELASTIC_AXIS: cfg.elastic_axis,
    }
