"""Time marching of the aeroelastic state space, Eq. 16 (full order) and Eq. 17 (reduced order).

Both steppers share one interface. ``predict(eta_te, eta_le)`` returns the aerodynamic torsion
moment (nose down, about x_e) and the right wing's rolling moment at step t+1, on rho U^2 c^3, as
affine functions of the still unknown alpha^{t+1} and p_bar^{t+1}; the caller decides those (the
paper's zero-inertia equations here, the rig's rolling dynamics in the twin) and ``commit``s them.
``rescale`` keeps the physical circulation when the airspeed changes between steps.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from rollwing_ros.aero import loads
from rollwing_ros.aero.uvlm import VortexLattice, strip_sum_matrix

FloatArray = NDArray[np.floating[Any]]


@dataclass(frozen=True)
class AffineMoments:
    """moments(alpha, p_bar) = base + d_alpha alpha + d_p p_bar; index 0 torsion, 1 roll."""

    base: FloatArray
    d_alpha: FloatArray
    d_p: FloatArray

    def at(self, alpha: float, p_bar: float) -> FloatArray:
        """The two moments for given alpha^{t+1}, p_bar^{t+1}."""
        return self.base + self.d_alpha * alpha + self.d_p * p_bar


class AeroStepper(Protocol):
    """What a rig or a solver needs of an unsteady aerodynamic model."""

    def reset(self) -> None:
        """Back to rest: no circulation anywhere."""

    def predict(self, eta_te: float, eta_le: float) -> AffineMoments:
        """Moments at t+1 as affine functions of alpha^{t+1}, p_bar^{t+1}."""

    def commit(self, alpha: float, p_bar: float) -> None:
        """Advance one step with the chosen alpha^{t+1}, p_bar^{t+1} (after predict)."""

    def rescale(self, factor: float) -> None:
        """Multiply every circulation by ``factor`` (U_old/U_new when the airspeed changes)."""


class FullOrderStepper:
    """Eq. 16 with the wake eliminated exactly and only the needed projections of Gamma kept.

    The wing circulation enters the equations only through D2.g, D1.g, C2.g, C1.g and the strip
    sums Q_s g (which feed the wake), so those rows R are precomputed as R M^{-1} and
    R M^{-1} K_wake (see :class:`rollwing_ros.aero.uvlm.Marcher`); a step then costs one
    (4 + kn) x (kn n_wake) product. The result is identical to stepping the full Eq. 16.
    """

    def __init__(self, model: VortexLattice, elastic_axis: float):
        lat = model.lattice
        self.lattice = lat
        marcher = model.marcher()
        d2, d1 = loads.moment_vectors(lat, elastic_axis)
        c2, c1 = loads.roll_vectors(lat)
        rows = np.vstack([d2, c2, d1, c1, strip_sum_matrix(lat)])
        # P = R M^{-1}  <=>  M^T P^T = R^T
        p = sla.lu_solve(marcher.lu, rows.T, trans=1, check_finite=False).T
        self._p_wake = p @ model.k_wake
        self._p_input = p @ model.transfer
        self._first = np.arange(lat.kn) * lat.n_wake
        self.reset()

    def reset(self) -> None:
        lat = self.lattice
        self.h: FloatArray = np.zeros(lat.kn * lat.n_wake)
        self.d1g = 0.0
        self.c1g = 0.0
        self.strip: FloatArray = np.zeros(lat.kn)
        self._u: FloatArray | None = None
        self._y0: FloatArray | None = None

    def _convect(self) -> FloatArray:
        lat = self.lattice
        hh = self.h.reshape(lat.kn, lat.n_wake)
        u = np.empty_like(hh)
        u[:, 1:] = hh[:, :-1]
        u[:, 0] = self.strip
        u[:, -1] += lat.relaxation * hh[:, -1]
        return u.ravel()

    def predict(self, eta_te: float, eta_le: float) -> AffineMoments:
        u = self._convect()
        y0 = self._p_input[:, 2] * eta_te + self._p_input[:, 3] * eta_le - self._p_wake @ u
        self._u, self._y0 = u, y0
        base = np.array([y0[0] + self.d1g, y0[1] + self.c1g])
        return AffineMoments(base, self._p_input[:2, 0].copy(), self._p_input[:2, 1].copy())

    def commit(self, alpha: float, p_bar: float) -> None:
        if self._u is None or self._y0 is None:
            raise RuntimeError("commit() needs a predict() first")
        y = self._y0 + self._p_input[:, 0] * alpha + self._p_input[:, 1] * p_bar
        self.d1g, self.c1g = float(y[2]), float(y[3])
        self.strip = y[4:].copy()
        h = self._u
        h[self._first] -= self.strip
        self.h = h
        self._u = self._y0 = None

    def rescale(self, factor: float) -> None:
        self.h = self.h * factor
        self.strip = self.strip * factor
        self.d1g *= factor
        self.c1g *= factor


@dataclass(frozen=True)
class PaperStep:
    """Result of one step of the paper's zero-inertia equations."""

    alpha: float
    p_bar: float
    stuck: bool
    roll_moment: float


def solve_zero_inertia(
    m: AffineMoments, k_bar: float, friction: float, spring_locked: bool
) -> PaperStep:
    """alpha^{t+1}, p^{t+1} from Eq. 16's torsion and roll rows with the stick rule.

    Torsion: K_bar alpha + T(alpha, p) = 0 (alpha = 0 when locked). Roll: R(alpha, p) = M_d_bar
    sgn(p). First p = 0 is tried; if |R| <= M_d_bar the wing stays stuck (text after Eq. 25),
    otherwise the friction opposes the roll the aerodynamic moment drives.
    """
    alpha0 = 0.0 if spring_locked else -m.base[0] / (k_bar + m.d_alpha[0])
    r0 = m.base[1] + m.d_alpha[1] * alpha0
    if abs(r0) <= friction:
        return PaperStep(alpha0, 0.0, True, r0)
    f = friction * np.sign(r0)
    if spring_locked:
        p = (f - m.base[1]) / m.d_p[1]
        return PaperStep(0.0, float(p), False, f)
    a = np.array([[k_bar + m.d_alpha[0], m.d_p[0]], [m.d_alpha[1], m.d_p[1]]])
    alpha, p = np.linalg.solve(a, np.array([-m.base[0], f - m.base[1]]))
    return PaperStep(float(alpha), float(p), False, f)


def march_to_steady(
    stepper: AeroStepper,
    k_bar: float,
    eta_te: float,
    eta_le: float,
    friction: float = 0.0,
    spring_locked: bool = False,
    tol: float = 1e-10,
    max_steps: int = 20000,
    min_steps: int = 3000,
) -> tuple[PaperStep, int]:
    """March the paper's equations from rest (p = 0) until alpha and p stop changing.

    Returns the final step and the number of steps. Converged when both change by less than
    ``tol`` (absolute, rad and p c/U) over 50 steps, after at least ``min_steps``: the relaxed
    last wake element decays by only 0.992 a step and, being far, moves alpha and p slowly, so a
    change test alone stops too early (3000 steps take it down by 3e-11).
    """
    stepper.reset()
    hist: list[PaperStep] = []
    window = 50
    for k in range(1, max_steps + 1):
        m = stepper.predict(eta_te, eta_le)
        s = solve_zero_inertia(m, k_bar, friction, spring_locked)
        stepper.commit(s.alpha, s.p_bar)
        hist.append(s)
        if k > max(window, min_steps):
            old = hist[-window - 1]
            if abs(s.alpha - old.alpha) < tol and abs(s.p_bar - old.p_bar) < tol:
                return s, k
    return hist[-1], max_steps
