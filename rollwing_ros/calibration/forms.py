"""Candidate model forms of the rig, judged by how well each predicts runs it has not seen
(rollwing_ros.calibration.crossval), not by how well it fits.

Each form names the parameters it fits (parameters.PARAMETERS), the ones it ties or fixes, and
the rig-configuration options that make the twin run it (``option``). Every form defaults to the
paper's model where it does not say otherwise; the default of ``python -m rollwing_ros.calibrate``
is DEFAULT_FORM, chosen by cross-validation (docs/reproduction/REPRODUCTION.md, the table of
forms, ``python -m rollwing_ros.reproduce``).

The forms and their sources:

- ``coulomb``: the paper's friction exactly, one Coulomb moment M_d for rest and rolling
  (Eqs. 3, 24-25: sliding = breakaway), quasi-static (the paper's wing has no inertia).
- ``breakaway_sliding``: a breakaway moment above the sliding one (static above kinetic
  friction, the twin's law since the start; rollwing_ros.rig.rig.DryFriction), the surfaces'
  factors within the physical 0.05-1 (losses only); ``twin`` the same law within the twin's
  ranges (factors up to 2), calibrate's default on bags.
- ``ramp`` and ``ramp_sliding``: the test procedure. The paper explains stop < start by "an
  inertial rolling moment when the flow velocity is decreasing and the wing is still rolling";
  that needs the wing's roll inertia (rollwing_ros.rig.inertia) and a tunnel that changes its speed
  at a finite rate, fitted as ``tunnel.ramp_rate`` (m/s^2, a property of the run, given to the
  sweep: not a twin parameter). StickModel._scan_dynamic.
- ``load`` and ``ramp_load``: friction proportional to the load on the spindle's bearings
  (Coulomb's law), the weight and the aerodynamic drag, which grows as q = rho U^2/2: both moments
  times (1 + kappa q), ``friction.load_factor`` kappa (1/Pa).
- ``stribeck`` and ``paper_3d_stribeck``: velocity-dependent friction (the Stribeck curve:
  Armstrong-Hélouvry, Dupont & Canudas de Wit, Automatica 30(7), 1994), the twin's
  ``friction.stribeck_speed`` p_S (rollwing_ros.rig.loop): rolling at rate p the friction is
  M_s + (M_b - M_s) exp(-(p/p_S)^2), so the wing stops where no steady roll is left, at a moment
  between the sliding and the breakaway one that rises with the roll damping (with U).
- ``le_above_one``: the leading-edge factor allowed above 1, up to the twin's MAX_EFFECTIVENESS:
  the measured starts move with r far more than thin-airfoil theory's leading edge lets them
  (start 7.5 / 10.3 / 12 m/s at r = +1 / 0 / -1), and a leading edge that does more than theory
  is what they ask for.
- ``paper_3d``: the paper's printed 3-D coefficients (text with Figs. 5-6: C_L,alpha 1.97,
  C_L,eta_te 0.73, C_L,eta_le 0.021) in place of ours: our lattice's coefficients of the same
  wing (1.464, 0.524, 0.01246, REPRODUCTION.md) scaled to the paper's, as factors on the
  incidence's (``lattice.lift_slope_factor``: twist and roll rate), the trailing edge's and the
  leading edge's downwash, held; the stiffness and friction fitted. ``between_3d``: the three
  factors fitted between ours (1) and the paper's, the two vortex-lattice answers for one wing
  (also their prior where the data do not determine them: the leading edge on r = 0).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from rollwing_ros.calibration.parameters import (
    BREAKAWAY,
    LE,
    LIFT_SLOPE,
    LOAD_FACTOR,
    RAMP_RATE,
    SLIDING,
    STIFFNESS,
    STRIBECK,
    TE,
)

#: The paper's printed 3-D coefficients of the numerical study's wing (text with Figs. 5 and 6;
#: rollwing_ros.validation.paper.WING3D holds the same numbers as reproduction targets).
PAPER_3D = {"CL_alpha": 1.97, "CL_eta_te": 0.73, "CL_eta_le": 0.021}

#: Our lattice's 3-D coefficients of the numerical study's wing (km = 40, kn = 10, the
#: reproduction's wing3d entries; python -m rollwing_ros.reproduce recomputes them).
OURS_3D = {"CL_alpha": 1.464, "CL_eta_te": 0.524, "CL_eta_le": 0.01246}

#: The physical range of an effectiveness factor (losses only) and the twin's limit.
PHYSICAL_EFFECTIVENESS = (0.05, 1.0)
MAX_EFFECTIVENESS = 2.0


@dataclass(frozen=True)
class ModelForm:
    """One candidate: what it fits, ties, fixes and bounds, and how the twin runs it."""

    name: str
    description: str
    fit: tuple[str, ...]
    ties: dict[str, str] = field(default_factory=dict)
    fixed: dict[str, float] = field(default_factory=dict)
    bounds: dict[str, tuple[float, float]] = field(default_factory=dict)
    #: Where the data do not determine a parameter, the range the posterior draws it from, in
    #: place of parameters.FitParameter.prior.
    priors: dict[str, tuple[float, float]] = field(default_factory=dict)
    #: How the twin runs it (rig configuration / node parameters), for the report.
    option: str = "the default configuration"
    #: Whether the twin's main job runs it as it is (its sweeps wait at each point until the wing
    #: is steady): not the ramp forms, whose ramp is the test procedure's, fitted at rates above
    #: the twin tunnel's limit (tunnel.max_rate, 1 m/s^2 in experimental_rig.yaml).
    twin_runs: bool = True

    @property
    def n_parameters(self) -> int:
        """Parameters the form can fit (before any is found inseparable)."""
        return len([n for n in self.fit if n not in self.ties])

    def start(self, base: dict[str, float]) -> dict[str, float]:
        """``base`` with the form's fixed values and its extra parameters at their defaults."""
        out = dict(base)
        out.setdefault(LOAD_FACTOR, 0.0)
        out.setdefault(RAMP_RATE, 0.0)
        out.setdefault(LIFT_SLOPE, 1.0)
        out.setdefault(STRIBECK, 0.0)
        out.update(self.fixed)
        for tied, source in self.ties.items():
            out[tied] = out[source]
        return out


_BASE = (STIFFNESS, BREAKAWAY, SLIDING, TE, LE)
_PHYS = {LE: PHYSICAL_EFFECTIVENESS, TE: PHYSICAL_EFFECTIVENESS}
_W3 = PAPER_3D
_PAPER_3D = {
    LIFT_SLOPE: _W3["CL_alpha"] / OURS_3D["CL_alpha"],
    TE: _W3["CL_eta_te"] / OURS_3D["CL_eta_te"],
    LE: _W3["CL_eta_le"] / OURS_3D["CL_eta_le"],
}
#: Between the two answers of a vortex lattice for the same wing, ours and the paper's.
_BETWEEN = {n: (1.0, v) for n, v in _PAPER_3D.items()}

FORMS: dict[str, ModelForm] = {
    f.name: f
    for f in (
        ModelForm(
            "coulomb",
            "one Coulomb moment (sliding = breakaway), quasi-static: the paper's model",
            (STIFFNESS, BREAKAWAY, TE, LE),
            ties={SLIDING: BREAKAWAY},
            bounds=_PHYS,
            option="friction.sliding_moment = friction.breakaway_moment",
        ),
        ModelForm(
            "breakaway_sliding",
            "breakaway above sliding friction, quasi-static (the twin's law)",
            _BASE,
            bounds=_PHYS,
        ),
        ModelForm(
            "twin",
            "the twin's law and ranges: breakaway above sliding, factors 0.05-2 (bags' default)",
            _BASE,
            bounds={TE: (0.05, MAX_EFFECTIVENESS), LE: (0.05, MAX_EFFECTIVENESS)},
        ),
        ModelForm(
            "ramp",
            "one Coulomb moment, the wing's roll inertia and the tunnel's ramp rate",
            (STIFFNESS, BREAKAWAY, TE, LE, RAMP_RATE),
            ties={SLIDING: BREAKAWAY},
            bounds=_PHYS,
            option="sliding = breakaway; the sweep ramps at tunnel.ramp_rate",
            twin_runs=False,
        ),
        ModelForm(
            "ramp_sliding",
            "breakaway above sliding friction, roll inertia and the tunnel's ramp rate",
            (*_BASE, RAMP_RATE),
            bounds=_PHYS,
            option="the sweep ramps at tunnel.ramp_rate",
            twin_runs=False,
        ),
        ModelForm(
            "load",
            "breakaway and sliding friction times (1 + kappa q): a drag-loaded bearing",
            (*_BASE, LOAD_FACTOR),
            bounds=_PHYS,
            option="friction.load_factor",
        ),
        ModelForm(
            "ramp_load",
            "one Coulomb moment times (1 + kappa q), roll inertia and the tunnel's ramp rate",
            (STIFFNESS, BREAKAWAY, TE, LE, RAMP_RATE, LOAD_FACTOR),
            ties={SLIDING: BREAKAWAY},
            bounds=_PHYS,
            option="sliding = breakaway, friction.load_factor; the sweep ramps at tunnel.ramp_rate",
            twin_runs=False,
        ),
        ModelForm(
            "le_above_one",
            "breakaway above sliding friction, the leading-edge factor allowed above 1",
            _BASE,
            bounds={TE: PHYSICAL_EFFECTIVENESS, LE: (0.05, MAX_EFFECTIVENESS)},
            option="effectiveness.leading_edge > 1",
        ),
        ModelForm(
            "ramp_le_above_one",
            "one Coulomb moment, ramp rate, the leading-edge factor allowed above 1",
            (STIFFNESS, BREAKAWAY, TE, LE, RAMP_RATE),
            ties={SLIDING: BREAKAWAY},
            bounds={TE: PHYSICAL_EFFECTIVENESS, LE: (0.05, MAX_EFFECTIVENESS)},
            option="sliding = breakaway, effectiveness.leading_edge > 1; the sweep's ramp rate",
            twin_runs=False,
        ),
        ModelForm(
            "paper_3d",
            "the paper's printed 3-D coefficients in place of ours; breakaway above sliding",
            (STIFFNESS, BREAKAWAY, SLIDING),
            fixed=_PAPER_3D,
            option="lattice.lift_slope_factor and the effectiveness factors at the paper's ratios",
        ),
        ModelForm(
            "stribeck",
            "breakaway, sliding and a Stribeck speed: friction falling with the roll rate",
            (*_BASE, STRIBECK),
            bounds=_PHYS,
            option="friction.stribeck_speed",
        ),
        ModelForm(
            "between_3d",
            "the incidence's and both surfaces' factors between our lattice's (1) and the "
            "paper's printed 3-D coefficients, fitted; breakaway above sliding",
            (*_BASE, LIFT_SLOPE),
            bounds=_BETWEEN,
            priors=_BETWEEN,
            option="lattice.lift_slope_factor and the effectiveness factors as fitted",
        ),
        ModelForm(
            "paper_3d_stribeck",
            "the paper's 3-D coefficients, breakaway, sliding and a Stribeck speed",
            (STIFFNESS, BREAKAWAY, SLIDING, STRIBECK),
            fixed=_PAPER_3D,
            option="the paper's 3-D factors, friction.stribeck_speed",
        ),
        ModelForm(
            "paper_3d_ramp",
            "the paper's 3-D coefficients, one Coulomb moment, roll inertia and ramp rate",
            (STIFFNESS, BREAKAWAY, RAMP_RATE),
            ties={SLIDING: BREAKAWAY},
            fixed=_PAPER_3D,
            option="the paper's 3-D factors, sliding = breakaway; the sweep's ramp rate",
            twin_runs=False,
        ),
        ModelForm(
            "paper_3d_load",
            "the paper's 3-D coefficients, breakaway above sliding friction times (1 + kappa q)",
            (STIFFNESS, BREAKAWAY, SLIDING, LOAD_FACTOR),
            fixed=_PAPER_3D,
            option="the paper's 3-D factors, friction.load_factor",
        ),
    )
}

#: The form calibrate uses on a speeds file unless told: the one cross-validation on the paper's
#: experiment chooses among the forms the twin runs as it is (the best mean of the
#: leave-one-run-out and r = 0-only RMS, the fewest parameters among those within 0.05 m/s of
#: it: REPRODUCTION.md, python -m rollwing_ros.reproduce, which also names the best of all).
DEFAULT_FORM = "paper_3d"
#: The form calibrate uses when bags are given: the law the twin runs by default, within the
#: twin's own ranges (a bag is the twin's, or a rig's recorded as the twin records), whose every
#: parameter (both surfaces' factors too) a run with roll rates determines.
BAG_FORM = "twin"
AUTO = "auto"


def form(name: str, bags: bool = False) -> ModelForm:
    """The form of that name (``auto``: BAG_FORM with bags, else DEFAULT_FORM); ValueError
    naming the choices."""
    if name == AUTO:
        name = BAG_FORM if bags else DEFAULT_FORM
    if name not in FORMS:
        raise ValueError(f"--form: unknown model form {name!r}; choose from {', '.join(FORMS)}")
    return FORMS[name]
