"""Vortex-lattice geometry of the rolling wing and of the 2-D airfoil (paper Fig. 1, text before Eq. 7).

All lengths are non-dimensional by the chord c. The wing is the *right* wing: it spans
y = root .. root + span from the roll (fuselage) axis; the left wing enters only through images.
Each strip has ``km`` wing elements and ``n_wake`` wake elements of equal streamwise length
dx = 1/km; a vortex sits at the quarter point of each element and, on the wing, a collocation
point at its three-quarter point.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

Images = Literal["antisymmetric", "symmetric", "none"]
HingeRule = Literal["overlap", "collocation"]
FloatArray = NDArray[np.floating[Any]]


#: Upper bound of a surface's effectiveness factor (1.0 is thin-airfoil theory).
MAX_EFFECTIVENESS = 2.0

#: Peak memory of a model per square of its unknowns N = kn (km + n_wake), bytes: the reduced-order
#: model's dense eigenproblem of all N unknowns (-A^{-1} B, its complex left and right
#: eigenvectors, A and B themselves, LAPACK's copy) is the largest step of building a twin.
#: Measured (peak RSS, rollwing_ros.aeroelastic.rom.ModalBasis.compute after
#: VortexLattice.assemble): 111 B/N^2 at N = 1200, 98 at N = 1800; Eq. 16's full model needs less.
BYTES_PER_UNKNOWN_SQUARED = 112
#: The most memory a lattice may ask for: 4 GiB, a sixth of the project's 2-core, 23 GB machine
#: (shared by the twin, the recorder, the sweep and a test or two). The paper's lattice (N = 1200)
#: needs 0.16 GB; the bound allows N up to 6190 (a dense eigenproblem of minutes).
MAX_LATTICE_BYTES = 4 * 2**30
#: The most unknowns a lattice may have (MAX_LATTICE_BYTES / BYTES_PER_UNKNOWN_SQUARED, rooted).
MAX_UNKNOWNS = int((MAX_LATTICE_BYTES / BYTES_PER_UNKNOWN_SQUARED) ** 0.5)


def memory_problem(km: int, kn: int, n_wake: int) -> str | None:
    """Why a lattice of this size may not be built (its model would need more than
    MAX_LATTICE_BYTES), or None. Counted from the sizes before anything is allocated."""
    n = kn * (km + n_wake)
    if n <= MAX_UNKNOWNS:
        return None
    need = BYTES_PER_UNKNOWN_SQUARED * float(n) ** 2
    return (
        f"km {km}, kn {kn}, n_wake {n_wake}: {n} unknowns (kn x (km + n_wake)) would need "
        f"about {need / 2**30:.3g} GiB, above the bound of {MAX_LATTICE_BYTES / 2**30:g} GiB "
        f"({MAX_UNKNOWNS} unknowns)"
    )


@dataclass(frozen=True)
class ControlSurface:
    """A full-depth hinged control surface.

    Attributes:
        chord_fraction: surface chord as a fraction of the wing chord c (0 < E < 1).
        span_start: inboard end, as a fraction of the wing span l measured from the root.
        span_end: outboard end, likewise.
        effectiveness: factor on the aerodynamic effect of the surface's rotation (the downwash
            it sets, column T_t or T_l of Eq. 10); 1.0 is the paper's model, thin-airfoil theory
            on the lattice. A real surface does less: the flow leaks through the hinge gap and
            the boundary layer thickens over the deflected surface, so its lift and moment per
            unit rotation fall below the potential-flow values. The standard correction is an
            empirical factor on the theoretical flap effectiveness (USAF Stability and Control
            DATCOM, Hoak et al. 1978, Sec. 6.1.1.1, the correction of the theoretical lift
            effectiveness of plain flaps; Abbott & von Doenhoff, Theory of Wing Sections, 1959,
            on the measured effectiveness of plain and sealed flaps), typically 0.7-0.9 for a
            plain flap with a gap. Calibration (rollwing_ros.calibration) identifies it from runs.
    """

    chord_fraction: float
    span_start: float = 0.0
    span_end: float = 1.0
    effectiveness: float = 1.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.chord_fraction) and 0.0 < self.chord_fraction < 1.0):
            raise ValueError(
                f"control-surface chord fraction must lie in (0, 1): hinge outside the chord "
                f"(got {self.chord_fraction})"
            )
        if not (0.0 <= self.span_start < self.span_end <= 1.0):
            raise ValueError(
                f"control-surface span must satisfy 0 <= start < end <= 1 "
                f"(got {self.span_start}, {self.span_end})"
            )
        if not (np.isfinite(self.effectiveness) and 0.0 < self.effectiveness <= MAX_EFFECTIVENESS):
            raise ValueError(
                f"control-surface effectiveness must lie in (0, {MAX_EFFECTIVENESS:g}] "
                f"(got {self.effectiveness})"
            )


@dataclass(frozen=True)
class Lattice:
    """Element layout of one wing (or airfoil) and its wake.

    Use :meth:`wing` or :meth:`airfoil` to build one; the arrays are derived in ``__post_init__``.

    Attributes:
        km: chordwise wing elements per strip.
        kn: spanwise strips (1 for the airfoil).
        n_wake: wake elements per strip (kmm - km in the paper's notation).
        relaxation: fraction of its strength the last wake element keeps per step.
        span: wing span l/c (ignored in 2-D).
        root: distance r_f/c of the wing root from the roll axis.
        two_d: use the 2-D point-vortex kernel instead of horseshoes.
        images: mirror images about the roll axis ("antisymmetric" for rolling, Eq. under 9).
        te: trailing-edge control surface, or None.
        le: leading-edge control surface, or None.
        hinge_rule: how an element cut by a hinge line is treated, see :meth:`surface_weights`.
    """

    km: int
    kn: int
    n_wake: int
    relaxation: float
    span: float
    root: float
    two_d: bool
    images: Images
    te: ControlSurface | None
    le: ControlSurface | None
    hinge_rule: HingeRule = "overlap"
    #: Factor on the downwash of incidence, the twist's and the roll rate's (1: the lattice's own
    #: lift slope, the paper's model; the paper's printed 3-D C_L,alpha 1.97 over this lattice's
    #: 1.464 is the candidate rollwing_ros.calibration.forms ``paper_3d``).
    lift_slope_factor: float = 1.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.lift_slope_factor) and 0.0 < self.lift_slope_factor <= 5.0):
            raise ValueError(f"lift_slope_factor must lie in (0, 5] (got {self.lift_slope_factor})")
        if not (isinstance(self.km, int | np.integer) and self.km >= 1):
            raise ValueError(f"km (chordwise elements) must be an integer >= 1 (got {self.km})")
        if not (isinstance(self.kn, int | np.integer) and self.kn >= 1):
            raise ValueError(f"kn (spanwise strips) must be an integer >= 1 (got {self.kn})")
        if not (isinstance(self.n_wake, int | np.integer) and self.n_wake >= 1):
            raise ValueError(f"n_wake must be an integer >= 1 (got {self.n_wake})")
        if not (np.isfinite(self.relaxation) and 0.0 <= self.relaxation < 1.0):
            raise ValueError(f"relaxation factor must lie in [0, 1) (got {self.relaxation})")
        if not self.two_d and not (np.isfinite(self.span) and self.span > 0.0):
            raise ValueError(f"span must be positive and finite (got {self.span})")
        if not (np.isfinite(self.root) and self.root >= 0.0):
            raise ValueError(f"root offset must be >= 0 and finite (got {self.root})")
        if self.images not in ("antisymmetric", "symmetric", "none"):
            raise ValueError(f"images must be antisymmetric, symmetric or none (got {self.images})")
        if self.hinge_rule not in ("overlap", "collocation"):
            raise ValueError(f"hinge_rule must be overlap or collocation (got {self.hinge_rule})")
        if self.two_d and self.kn != 1:
            raise ValueError("a 2-D airfoil lattice has exactly one strip (kn = 1)")
        problem = memory_problem(int(self.km), int(self.kn), int(self.n_wake))
        if problem is not None:
            raise ValueError(f"lattice: {problem}")

    # ------------------------------------------------------------------ constructors
    @classmethod
    def wing(
        cls,
        *,
        span: float,
        root: float,
        km: int = 40,
        kn: int = 10,
        n_wake: int = 80,
        relaxation: float = 0.992,
        images: Images = "antisymmetric",
        te: ControlSurface | None = None,
        le: ControlSurface | None = None,
        hinge_rule: HingeRule = "overlap",
        lift_slope_factor: float = 1.0,
    ) -> Lattice:
        """The right wing of span ``span`` (l/c) whose root is ``root`` (r_f/c) from the roll axis."""
        return cls(
            km,
            kn,
            n_wake,
            relaxation,
            span,
            root,
            False,
            images,
            te,
            le,
            hinge_rule,
            lift_slope_factor,
        )

    @classmethod
    def airfoil(
        cls,
        *,
        km: int = 40,
        n_wake: int = 160,
        relaxation: float = 0.992,
        te: ControlSurface | None = None,
        le: ControlSurface | None = None,
        hinge_rule: HingeRule = "overlap",
    ) -> Lattice:
        """A 2-D thin airfoil (the validation case of Table 1)."""
        return cls(km, 1, n_wake, relaxation, 1.0, 0.0, True, "none", te, le, hinge_rule)

    # ------------------------------------------------------------------ derived geometry
    @property
    def kmm(self) -> int:
        """Elements per strip on wing and wake together (the paper's k_mm)."""
        return self.km + self.n_wake

    @property
    def dx(self) -> float:
        """Streamwise element length dx/c; the time step is dt = dx/U, i.e. d(tau) = dx."""
        return 1.0 / self.km

    @property
    def dy(self) -> float:
        """Strip width, Delta y-bar = (l/c)/kn (Eq. 21)."""
        return self.span / self.kn

    @property
    def n_wing(self) -> int:
        """Wing unknowns (bound vortices)."""
        return self.km * self.kn

    @property
    def n_unknowns(self) -> int:
        """All aerodynamic unknowns, wing and wake (1200 for the paper's 3-D case)."""
        return self.kmm * self.kn

    @property
    def x_vortex(self) -> FloatArray:
        """Streamwise vortex positions of all kmm elements of a strip (quarter points)."""
        return (np.arange(self.kmm) + 0.25) * self.dx

    @property
    def x_colloc(self) -> FloatArray:
        """Collocation points of the km wing elements (three-quarter points)."""
        return (np.arange(self.km) + 0.75) * self.dx

    @property
    def y_edges(self) -> FloatArray:
        """Strip edges measured from the roll axis (kn + 1 values)."""
        return self.root + np.linspace(0.0, self.span, self.kn + 1)

    @property
    def y_mid(self) -> FloatArray:
        """Strip centres measured from the roll axis: the spanwise collocation stations."""
        e = self.y_edges
        return 0.5 * (e[:-1] + e[1:])

    @property
    def span_station(self) -> FloatArray:
        """Strip centres as a fraction of the span from the root (the paper's y in Figs. 5-6)."""
        return (self.y_mid - self.root) / self.span

    def surface_weights(self, surface: ControlSurface | None, leading: bool) -> FloatArray:
        """Share of each wing element's downwash that a unit surface rotation sets, shape (kn, km).

        A hinge line rarely falls on an element edge (17 % of c with km = 40 is 6.8 elements).
        Rule "overlap": the element cut by the hinge takes the fraction of its length that lies on
        the surface, so the integrated slope (and so the surface's trailing-edge displacement) is
        exact at any km. Rule "collocation": an element belongs to the surface when its
        collocation point does. :meth:`effective_chord` reports what each rule amounts to.
        Spanwise, a strip takes the fraction of its width inside the surface's extent.
        """
        w = np.zeros((self.kn, self.km))
        if surface is None:
            return w
        lo, hi = (0.0, surface.chord_fraction) if leading else (1.0 - surface.chord_fraction, 1.0)
        edges = np.arange(self.km + 1) * self.dx
        if self.hinge_rule == "overlap":
            overlap = np.clip(np.minimum(edges[1:], hi) - np.maximum(edges[:-1], lo), 0.0, None)
            chordwise = overlap / self.dx
        else:
            xc = self.x_colloc
            chordwise = ((xc >= lo) & (xc <= hi)).astype(float)
        if self.two_d:
            spanwise = np.ones(1)
        else:
            s = np.linspace(0.0, 1.0, self.kn + 1)
            spanwise = (
                np.clip(
                    np.minimum(s[1:], surface.span_end) - np.maximum(s[:-1], surface.span_start),
                    0.0,
                    None,
                )
                * self.kn
            )
        w[:] = spanwise[:, None] * chordwise[None, :]
        return w

    def effective_chord(self, surface: ControlSurface | None, leading: bool) -> float:
        """Chord fraction the discrete surface acts over (sum of chordwise weights times dx)."""
        if surface is None:
            return 0.0
        w = self.surface_weights(surface, leading)
        return float(w.max(axis=0).sum() * self.dx)
