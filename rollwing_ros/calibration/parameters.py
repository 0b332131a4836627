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
    #: The size the fit scales an absolute parameter by (relative ones: their start value).
    typical: float = 1.0
    #: A parameter of the sim node (rollwing_ros.ros.nodes.rig_params) that goes into the params
    #: file; False for a property of the test (the tunnel's ramp rate) or of the model form only.
    node: bool = True
    #: The prior range when the data do not determine it (None: the bounds); the posterior draws
    #: such a parameter from it (calibration.posterior).
    prior: tuple[float, float] | None = None


STIFFNESS = "torsional_stiffness"
BREAKAWAY = "friction.breakaway_moment"
SLIDING = "friction.sliding_moment"
TE = "effectiveness.trailing_edge"
LE = "effectiveness.leading_edge"
ELASTIC_AXIS = "elastic_axis"
LOAD_FACTOR = "friction.load_factor"
RAMP_RATE = "tunnel.ramp_rate"
LIFT_SLOPE = "lattice.lift_slope_factor"
STRIBECK = "friction.stribeck_speed"
VISCOUS = "friction.viscous"

#: What is known of a control surface's effectiveness without a measurement of it: the
#: plain-flap correction of the theoretical value, "typically 0.7-0.9 for a plain flap with a
#: gap" (DATCOM 6.1.1.1; Abbott & von Doenhoff; rollwing_ros.aero.lattice.ControlSurface), up to
#: thin-airfoil theory itself.
FLAP_PRIOR = (0.7, 1.0)

PARAMETERS: dict[str, FitParameter] = {
    p.name: p
    for p in (
        FitParameter(STIFFNESS, "N m/rad", "torsional stiffness K_alpha", 0.2, 5.0, True),
        FitParameter(
            BREAKAWAY, "N m", "breakaway friction (both wings, from rest)", 0.02, 20.0, True
        ),
        FitParameter(SLIDING, "N m", "sliding friction (both wings, rolling)", 0.02, 20.0, True),
        FitParameter(
            TE, "", "trailing-edge effectiveness factor", 0.05, 2.0, False, prior=FLAP_PRIOR
        ),
        FitParameter(
            LE, "", "leading-edge effectiveness factor", 0.05, 2.0, False, prior=FLAP_PRIOR
        ),
        FitParameter(ELASTIC_AXIS, "x/c", "elastic axis x_e/c", 0.02, 0.98, False),
        FitParameter(
            LOAD_FACTOR,
            "1/Pa",
            "friction per dynamic pressure: both moments times (1 + kappa q), a drag-loaded bearing",
            0.0,
            0.1,
            False,
            typical=0.01,
        ),
        FitParameter(
            STRIBECK,
            "rad/s",
            "Stribeck speed: rolling, the friction falls from breakaway to sliding over it",
            0.0,
            100.0,
            False,
            typical=2.0,
        ),
        FitParameter(
            VISCOUS,
            "N m s/rad",
            "viscous friction of the spindle, rolling",
            0.0,
            0.1,
            False,
            typical=1e-4,
        ),
        FitParameter(
            RAMP_RATE,
            "m/s^2",
            "how fast the tunnel changed its speed between points (0: quasi-static)",
            0.0,
            60.0,
            False,
            typical=5.0,
            node=False,
        ),
        FitParameter(
            LIFT_SLOPE,
            "",
            "factor on the lift of incidence, twist and roll rate (paper's 3-D C_L,alpha / ours)",
            0.05,
            5.0,
            False,
        ),
    )
}

#: What ``calibrate`` fits unless told otherwise (the elastic axis only on request).
DEFAULT_FIT = (STIFFNESS, BREAKAWAY, SLIDING, TE, LE)

#: When the data determine only a combination, the parameter held at its default first: a model
#: form's additions (calibration.forms: held at their default, the paper's model), then the
#: effectiveness factors (whose default is the paper's model; the trailing edge's first, so that
#: the friction moments stay in the units of the trailing edge's moment, as the paper calibrates
#: them at r = 0), then the elastic axis, the friction and last the stiffness.
HOLD_ORDER = (
    RAMP_RATE,
    LOAD_FACTOR,
    VISCOUS,
    STRIBECK,
    LIFT_SLOPE,
    TE,
    LE,
    ELASTIC_AXIS,
    SLIDING,
    BREAKAWAY,
    STIFFNESS,
)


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
        LIFT_SLOPE: cfg.lattice.lift_slope_factor,
    }
